r"""Linear theory of the LFD (paper eqs. (1)-(6); docs/model.md, section 9).

Small-amplitude linearization of the n-chamber model of docs/model.md about rest: every chamber at
:math:`p_0, T_0`, compression :math:`z = 0`. With :math:`m_i = p_0 V_i/(R T_0)` and the
perturbations :math:`\delta p_i, \delta T_i` the chamber equations (7)-(13) become

.. math::
    \dot{\delta p}_i &= \frac{\kappa p_0 A_i}{V_i}\dot z + \frac{\kappa R T_0}{V_i}\dot m_i
        - \frac{(\kappa-1) h A_{W,i}}{V_i}\,\delta T_i \\
    \dot{\delta T}_i &= \frac{p_0 A_i \dot z + R T_0 \dot m_i - h A_{W,i}\,\delta T_i}{m_i c_v}, \qquad
    \dot m_i = \sum_j G_{ij} (\delta p_j - \delta p_i)

(the upstream temperature of eq. (11) only enters at second order, since :math:`\dot m = 0` at rest), and
the force (17) :math:`\delta F = \sum_i A_{T,i}\delta p_i + \sum_i (p_0 - p_a) A'_{T,i} z + F_{el}`.
The valve conductances :math:`G` are the slopes :math:`d\dot m/d\Delta p` at :math:`\Delta p = 0`
(:func:`valve_conductance`). Wall heat flows against :math:`T_a`; the linearization takes the wall
at :math:`T_0`. If :math:`T_a \ne T_0` the rest state is no equilibrium (the gas drifts to
:math:`T_a` with the thermal time constant); that drift, a forcing independent of :math:`z`, and its
products with the perturbations are left out.

All values SI; stiffness [N/m], frequency [Hz].

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 9.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy import linalg
from scipy.sparse.csgraph import connected_components

from ..io.arguments import require_model
from ..physics.elements import LinearElement, linearize
from ..physics.heat import CONSTANT
from ..physics.valves import DescribingFunctionRangeError, Valve

if TYPE_CHECKING:
    import numpy.typing as npt

    from ..model import LFD

__all__ = [
    "c0",
    "c_inf",
    "Zener",
    "zener",
    "valve_conductance",
    "chamber_groups",
    "StateSpace",
    "state_space",
    "complex_stiffness",
    "relaxation_frequencies",
    "first_harmonic_conductance",
    "equivalent_conductances",
    "equivalent_conductance",
    "equivalent_tuning_frequency",
    "linear_summary",
    "DescribingFunctionRangeError",
]


# -- rest state -----------------------------------------------------------------------------------
def valve_conductance(valve: Valve, model) -> float:
    r"""Linearized conductance :math:`G = d\dot m/d\Delta p` at :math:`\Delta p = 0` [kg/(s Pa)].

    The valve's kind computes it (:meth:`~airspring.physics.valves.Valve.small_signal_conductance`; from its
    kernel law by default, :func:`~airspring.physics.valves.law_conductance`): a linear valve its
    :math:`G`; an orifice the slope of the laminar branch of eq. (14),
    :math:`\alpha A_b \sqrt{2/(R T_0)}\,\psi(\pi_{lam})/(1-\pi_{lam})` (a continuously variable
    valve at its area at t = 0); a pressure-limiting valve the same with its open area at
    :math:`\Delta p = 0`. ``model`` gives :math:`p_0`, :math:`T_0` and the gas.
    """
    return float(valve.small_signal_conductance(model.gas, model.initial_pressure, model.initial_temperature))


def chamber_groups(model) -> np.ndarray:
    """Group label of each chamber: chambers joined by valves (directly or through others) share one.

    A chamber joined to nothing is a group of its own (a closed chamber). The topology counts,
    not the conductance: a valve closed at rest (no leak) still joins its chambers once it opens.

    Examples
    --------
    >>> from airspring import LFD
    >>> from airspring.physics.geometry import AreaTable, Chamber
    >>> from airspring.physics.valves import LinearValve
    >>> c = [Chamber(n, 1e-3, AreaTable.constant(0.01), AreaTable.constant(0.01)) for n in "abc"]
    >>> chamber_groups(LFD(c, [LinearValve(("a", "b"), conductance=1e-8)])).tolist()   # "c" is closed
    [0, 0, 1]
    """
    n = model.n_chambers
    parent = list(range(n))  # union-find: a few chambers, so no graph library's set-up per call

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i

    for v in model.valves:
        a, b = root(v.between[0]), root(v.between[1])
        if a != b:
            parent[max(a, b)] = min(a, b)
    labels: dict[int, int] = {}
    return np.array([labels.setdefault(root(i), len(labels)) for i in range(n)], dtype=np.int32)


def _rest(model, z: float):
    """Rest state at z: pressures [Pa] (isothermal settling, mass kept per valve-connected group),
    volumes [m^3], displacement and bearing areas [m^2], dA_T/dz [m], conductances [kg/(s Pa)]."""
    ch, n = model.chambers, model.n_chambers
    g = np.array([valve_conductance(v, model) for v in model.valves])
    adj = np.zeros((n, n))
    for v, gk in zip(model.valves, g):
        adj[v.between] = gk > 0
    grp = connected_components(adj, directed=False)[1]
    v0 = np.array([c.volume for c in ch])
    vz = np.array([float(c.volume_at(z)) for c in ch])
    if np.any(vz <= 0):
        raise ValueError(f"z = {z} m: a chamber volume is not positive there")
    p = np.array([model.initial_pressure * v0[grp == k].sum() / vz[grp == k].sum() for k in grp])
    a = np.array([float(c.displacement_area(z)) for c in ch])
    at = np.array([float(c.bearing_area(z)) for c in ch])
    slope = np.array([c.bearing_area.slope(z) for c in ch])
    return p, vz, a, at, slope, g


def c0(model: LFD, z: float = 0.0) -> float:
    r"""Soft (valves open, :math:`f \ll f_0`) adiabatic gas stiffness [N/m], eq. (1), per group of chambers.

    .. math:: c_0 = \sum_g \frac{\kappa p_0 A_{T,g} A_g}{V_g} + (p_0 - p_a)\frac{dA_T}{dz}, \quad
              A_{T,g} = \sum_{i\in g} A_{T,i},\ A_g = \sum_{i\in g} A_i,\ V_g = \sum_{i\in g} V_i \quad (2)-(4)

    :math:`g` runs over the groups of chambers joined by valves (:func:`chamber_groups`): the open
    valves equalize the pressure within a group, and a chamber joined to nothing stays closed
    (its own :math:`\kappa p_0 A_{T,i} A_i/V_i`). One group (every chamber joined) gives eq. (1).
    Gas force only (bellows elements excluded). At :math:`z \ne 0` areas and volumes are taken
    at ``z`` [m] and each chamber's :math:`p_i` after isothermal settling (:func:`c_inf`); a
    group then has :math:`A_{T,g} A_g / \sum_{i\in g} V_i/(\kappa p_i)`.

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    z : float
        Compression [m] at which areas, volumes and pressures are taken (default 0).

    Returns
    -------
    float
        :math:`c_0` [N/m].

    Examples
    --------
    >>> import airspring as asp
    >>> round(asp.c0(asp.load_config("examples/lfd_2chamber.toml")) * 1e-3, 2)   # N/mm
    26.88
    """
    require_model(model)
    p, vz, a, at, slope, _ = _rest(model, z)
    grp = chamber_groups(model)
    kap = model.gas.kappa
    gas = sum(
        at[grp == k].sum() * a[grp == k].sum() / np.sum(vz[grp == k] / (kap * p[grp == k])) for k in np.unique(grp)
    )
    return float(gas + np.sum((p - model.ambient_pressure) * slope))


def c_inf(model: LFD, z: float = 0.0) -> float:
    r"""Stiff (valves closed, :math:`f \gg f_0`) adiabatic gas stiffness [N/m], eq. (5).

    .. math:: c_\infty = \kappa p_0 \sum_i \frac{A_{T,i} A_i}{V_i} + (p_0 - p_a)\frac{dA_T}{dz}

    Gas force only. At :math:`z \ne 0`, chamber pressures after isothermal settling within each
    group of chambers joined by valves (each chamber's own :math:`p_i` in place of :math:`p_0`).

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    z : float
        Compression [m] (default 0), as in :func:`c0`.

    Returns
    -------
    float
        :math:`c_\infty` [N/m]; with ``z``, the stiffness about that compression.

    Examples
    --------
    >>> import airspring as asp
    >>> round(asp.c_inf(asp.load_config("examples/lfd_2chamber.toml")) * 1e-3, 2)   # N/mm
    456.96
    """
    require_model(model)
    p, vz, a, at, slope, _ = _rest(model, z)
    return float(model.gas.kappa * np.sum(p * at * a / vz) + np.sum((p - model.ambient_pressure) * slope))


# -- Zener ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Zener:
    r"""Two chambers joined by one valve: a standard linear solid (docs/model.md, section 9; eq. (6)).

    .. math:: K(\omega) = c_0 + (c_\infty - c_0)\frac{i\omega\tau}{1 + i\omega\tau}

    Attributes
    ----------
    c0, c_inf : float
        Soft and stiff stiffness [N/m] (eqs. (1), (5)).
    tau : float
        Relaxation time [s] (``inf`` for a closed valve).
    f0 : float
        Tuning frequency :math:`1/(2\pi\tau)` [Hz], where the dissipated energy is largest.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> z = asp.zener(asp.load_config("examples/lfd_2chamber.toml"))
    >>> round(z.f0 * 2 * np.pi * z.tau, 9)                  # f0 = 1/(2 pi tau)
    1.0
    >>> k = z.stiffness(np.array([0.0, 1e6]))                # K(f) [N/m]: c0 at rest, c_inf at high frequency
    >>> round(float(k[0].real / z.c0), 9), round(float(k[1].real / z.c_inf), 6)
    (1.0, 1.0)
    """

    c0: float
    c_inf: float
    tau: float
    f0: float

    def stiffness(self, f):
        """Complex stiffness :math:`K(2\\pi f)` [N/m] at frequency ``f`` [Hz]."""
        f = np.asarray(f, float)
        if math.isinf(self.tau):
            return np.full(f.shape, complex(self.c_inf)) if f.ndim else complex(self.c_inf)
        iwt = 2j * np.pi * f * self.tau
        return self.c0 + (self.c_inf - self.c0) * iwt / (1.0 + iwt)

    def dynamic_stiffness(self, f):
        """:math:`|K|` [N/m] (eq. (18) for a linear response)."""
        return np.abs(self.stiffness(f))

    def dissipated_energy(self, f, amplitude):
        r""":math:`W_d = \pi \hat z^2\,\mathrm{Im}\,K` [J] per cycle; ``amplitude`` :math:`\hat z` [m]."""
        return np.pi * np.asarray(amplitude, float) ** 2 * np.imag(self.stiffness(f))

    def loss_angle(self, f):
        r"""Loss angle :math:`\delta = \arg K` [rad]."""
        return np.angle(self.stiffness(f))

    def wd_max(self, amplitude):
        r""":math:`W_{d,max} = \frac{\pi}{2}(c_\infty - c_0)\hat z^2` [J], eq. (6), reached at :math:`f_0`."""
        return 0.5 * np.pi * (self.c_inf - self.c0) * np.asarray(amplitude, float) ** 2

    @property
    def f_loss_max(self) -> float:
        r"""Frequency of the largest loss angle, :math:`f_0\sqrt{c_0/c_\infty}` [Hz]."""
        return self.f0 * math.sqrt(self.c0 / self.c_inf)

    @property
    def tan_delta_max(self) -> float:
        r""":math:`\tan\delta_{max} = (c_\infty - c_0)/(2\sqrt{c_0 c_\infty})` [-]."""
        return (self.c_inf - self.c0) / (2.0 * math.sqrt(self.c0 * self.c_inf))


def _two_chamber(model):
    if model.n_chambers != 2 or not model.valves:
        raise ValueError(
            f"model {model.name!r}: the Zener formulas need two chambers joined by a valve; "
            f"it has {model.n_chambers} chambers and {len(model.valves)} valves "
            "(use state_space/complex_stiffness)"
        )


def zener(model: LFD, conductance: float | None = None) -> Zener:
    r"""The Zener element of a two-chamber model, adiabatic chambers (eq. (6), docs/model.md, section 9).

    .. math:: \tau = \frac{V_1 V_2}{\kappa R T_0 G (V_1 + V_2)}, \qquad f_0 = \frac{1}{2\pi\tau}

    Parameters
    ----------
    model : LFD
        Two chambers; valves in parallel between them add their conductances
        (:func:`valve_conductance`). Wall heat transfer and bellows elements are ignored
        (:func:`complex_stiffness` includes them).
    conductance : float, optional
        Override of :math:`G` [kg/(s Pa)], e.g. :func:`equivalent_conductance`.

    Returns
    -------
    Zener
        Its :math:`c_0`, :math:`c_\infty` [N/m], :math:`\tau` [s] and :math:`f_0` [Hz].

    Examples
    --------
    >>> import airspring as asp
    >>> z = asp.zener(asp.load_config("examples/lfd_2chamber.toml"))
    >>> round(z.tau * 1e3, 2), round(z.f0, 2), round(float(z.wd_max(1e-3)), 3)     # ms, Hz, J at 1 mm
    (10.33, 15.41, 0.676)
    """
    require_model(model)
    _two_chamber(model)
    g = sum(valve_conductance(v, model) for v in model.valves) if conductance is None else conductance
    v1, v2 = (c.volume for c in model.chambers)
    beta = model.gas.kappa * model.gas.gas_constant * model.initial_temperature * g
    tau = v1 * v2 / (beta * (v1 + v2)) if beta > 0 else math.inf
    return Zener(c0(model), c_inf(model), tau, 1.0 / (2.0 * np.pi * tau))


# -- state space ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StateSpace:
    r"""A linear state-space model :math:`\dot x = A x + B u`, :math:`F = C x + D u + E\dot u`.

    Unpacks as ``A, B, C, D``; the output is the force [N].

    Attributes
    ----------
    A, B, C, D : ndarray
        The state-space matrices (SI: states in kg, J, N, ...; the input in m or m/s).
    states : tuple of str
        The states' names.
    input : {"displacement", "velocity"}
        :math:`u = z` [m] or :math:`u = \dot z` [m/s].
    E : float
        Feedthrough of the input's rate [N s/m] (the viscous dampers with a displacement input, 0
        otherwise).

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> A, B, C, D = asp.state_space(model)                 # unpacks as its four matrices
    >>> round(float(D[0, 0]) / asp.c_inf(model), 9)         # D: the instantaneous stiffness c_inf [N/m]
    1.0
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple
    input: str
    E: float = 0.0

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D))

    def transfer(self, frequency):
        r""":math:`H(i\omega) = C (i\omega I - A)^{-1} B + D` at ``frequency`` [Hz] (array)."""
        s = 2j * np.pi * np.atleast_1d(np.asarray(frequency, float))
        n = self.A.shape[0]
        h = np.full(s.shape, complex(self.D[0, 0])) + s * self.E
        if n:
            mats = s[:, None, None] * np.eye(n) - self.A
            x = np.linalg.solve(mats, np.broadcast_to(self.B.astype(complex), (len(s), n, 1)))
            h = h + (self.C @ x)[:, 0, 0]
        return h


def _system(model, z=0.0, elements=True, conductances=None, admittances=None):
    """Physical linearization dx/dt = M x + b zdot, F = c x + d z; x = (dp_i, dT_i, heat-law states, q_k); also scales.

    The heat flow into chamber i is :math:`-Y_i \\delta T_i` with ``admittances`` :math:`Y_i` [W/K] where given
    (complex: one frequency); otherwise each chamber's law as the kernels run it: the constant law's
    :math:`h A_{W,i}`, the conduction law's realization and the walls that store heat as states
    (:func:`_heat_blocks`).
    """
    gas, t0 = model.gas, model.initial_temperature
    kap, r = gas.kappa, gas.gas_constant
    p, vz, a, at, slope, g = _rest(model, z)
    if conductances is not None:
        g = np.asarray(conductances, float)
    n = len(p)
    lap = np.zeros((n, n))
    for v, gk in zip(model.valves, g):
        i, j = v.between
        lap[i, i] += gk
        lap[j, j] += gk
        lap[i, j] -= gk
        lap[j, i] -= gk
    mcv = p * vz / (r * t0) * gas.cv
    blocks = [] if admittances is not None else _heat_blocks(model, p, vz)
    nh = sum(len(bl[1]) for bl in blocks)
    if admittances is not None:
        haw = np.asarray(admittances)
    else:
        haw = np.array(
            [
                model.heat_law(i).coefficient * c.wall_area
                if model.heat_law(i).code == CONSTANT and c.wall is None
                else 0.0
                for i, c in enumerate(model.chambers)
            ]
        )
    lin = linearize(model.elements) if elements else LinearElement()
    maxw = list(lin.branches)
    nq = len(maxw)
    size = 2 * n + nh + nq
    m = np.zeros((size, size), dtype=np.result_type(haw, float))
    m[:n, :n] = -(kap * r * t0 / vz)[:, None] * lap
    m[:n, n : 2 * n] = np.diag(-(kap - 1.0) * haw / vz)
    m[n : 2 * n, :n] = -(r * t0 / mcv)[:, None] * lap
    m[n : 2 * n, n : 2 * n] = np.diag(-haw / mcv)
    labels_heat = _place_heat_blocks(m, blocks, n, kap, vz, mcv)
    b = np.concatenate((kap * p * a / vz, p * a / mcv, np.zeros(nh), [c for c, _ in maxw]))
    for k, (_, tau) in enumerate(maxw):
        m[2 * n + nh + k, 2 * n + nh + k] = -1.0 / tau
    c = np.concatenate((at, np.zeros(n + nh), np.ones(nq)))
    d = float(np.sum((p - model.ambient_pressure) * slope)) + lin.stiffness
    names = model.chamber_names
    labels = tuple(
        [f"p[{s}]" for s in names] + [f"T[{s}]" for s in names] + labels_heat + [f"q[{k}]" for k in range(nq)]
    )
    scale = np.concatenate((np.full(n, model.initial_pressure), np.full(n, t0), np.full(nh, t0), np.ones(nq)))
    return m, b, c, d, labels, scale


def _heat_blocks(model, p, vz) -> list:
    """Per chamber whose law has states or whose wall stores heat: ``(i, names, A_h, q_h, q_T, e_h)``.

    Its heat states h (the conduction law's :math:`\\xi_j`, then the wall's :math:`\\delta T_W`) obey
    :math:`\\dot h = A_h h + e_h \\delta T_i`, and the heat flow into the gas is
    :math:`Q_i = q_h \\cdot h + q_T \\delta T_i` (the kernels' law linearized at rest, :mod:`airspring.physics.heat`).
    """
    gas, t0 = model.gas, model.initial_temperature
    cp = gas.kappa * gas.cv
    out = []
    for i, c in enumerate(model.chambers):
        law = model.heat_law(i)
        poles, residues = law.modes()
        if not len(poles) and c.wall is None:
            continue
        mass = p[i] * vz[i] / (gas.gas_constant * t0)
        if law.code == CONSTANT:
            scale, steady, rate = law.coefficient * c.wall_area, 1.0, 0.0
        else:
            par = law.kernel_parameters()
            scale = par["conductivity"] * c.wall_area**2 / (par["length_factor"] ** 2 * vz[i])
            steady, rate = par["steady_nusselt"], scale / (mass * cp)
        nm = len(poles)
        k = len(poles) + (c.wall is not None)
        total = scale * (steady + residues.sum())  # dQ/de, e = T_W - T
        a_h, q_h, e_h = np.zeros((k, k)), np.zeros(k), np.zeros(k)
        q_h[:nm] = -scale * residues
        a_h[np.arange(nm), np.arange(nm)] = -rate * poles
        e_h[:nm] = -rate * poles
        names = [f"xi[{c.name}][{j}]" for j in range(nm)]
        if c.wall is not None:
            w = nm
            q_h[w] = total
            a_h[:nm, w] = rate * poles
            cw, go = c.wall.heat_capacity, c.wall.outer_conductance(c.wall_area)
            a_h[w, :] = -q_h / cw
            a_h[w, w] -= go / cw
            names.append(f"T_wall[{c.name}]")
        out.append(
            (i, names, a_h, q_h, -total, np.r_[e_h[:nm], [total / c.wall.heat_capacity]] if c.wall is not None else e_h)
        )
    return out


def _place_heat_blocks(m, blocks, n, kap, vz, mcv) -> list:
    """Write :func:`_heat_blocks` into the system matrix after the temperatures; returns their state names."""
    at, names = 2 * n, []
    for i, labels, a_h, q_h, q_t, e_h in blocks:
        k = len(labels)
        sl = slice(at, at + k)
        m[sl, sl] = a_h
        m[sl, n + i] = e_h
        for row, factor in ((n + i, 1.0 / mcv[i]), (i, (kap - 1.0) / vz[i])):
            m[row, sl] += factor * q_h
            m[row, n + i] += factor * q_t
        names += labels
        at += k
    return names


def _exact_admittances(model, s, z=0.0) -> np.ndarray:
    """Each chamber's exact heat admittance :math:`Y_i(s)` [W/K] at rest at ``z``: its law's :math:`H_i(s)`
    (:meth:`~airspring.physics.heat.HeatTransfer.admittance`), in series with its wall where that stores heat."""
    p, vz, *_ = _rest(model, z)
    gas, t0 = model.gas, model.initial_temperature
    out = np.zeros(model.n_chambers, complex)
    for i, c in enumerate(model.chambers):
        mass = p[i] * vz[i] / (gas.gas_constant * t0)
        y = complex(model.heat_law(i).admittance(s, vz[i], c.wall_area, mass, gas.kappa * gas.cv))
        if c.wall is not None:
            y = c.wall.in_series(y, c.wall_area, s)
        out[i] = y
    return out


def _reduce(m, b, c, d, scale):
    """Minimal-rank realization with input z: the shifted state xi = x - b z stays in range(M).

    dxi/dt = M xi + M b z keeps xi in the column space of M (mass conservation and unobservable
    adiabatic temperatures are its complement), so with an orthonormal basis P of range(M) (in
    states scaled by p0, T0): A = P^T M P, B = P^T M b, C = c P, D = c b + d. A is invertible.
    """
    ms = m * (1.0 / scale)[:, None] * scale[None, :]
    bs, cs = b / scale, c * scale
    u, sv, _ = linalg.svd(ms)
    rank = int(np.sum(sv > sv[0] * 1e-13 * len(sv))) if sv.size and sv[0] > 0 else 0
    pb = u[:, :rank]
    return pb.T @ ms @ pb, (pb.T @ ms @ bs)[:, None], (cs @ pb)[None, :], np.array([[cs @ bs + d]]), pb, bs


def state_space(
    model: LFD, z: float = 0.0, *, input: str = "displacement", elements: bool = True, minimal: bool = False
) -> StateSpace:
    r"""Exact small-amplitude linearization of the full model about rest (module docstring).

    States per chamber :math:`\delta p_i` [Pa], :math:`\delta T_i` [K], then one force
    :math:`q_k` [N] per Maxwell branch (:math:`\dot q_k = c_k \dot z - q_k/\tau_k`). Bellows
    springs add their stiffness to D; Jenkins, Coulomb and Masing elements are taken stuck
    (their stiffness :math:`k`), the small-amplitude limit below slip (:math:`\hat z < F_s/k`).

    Parameters
    ----------
    model : LFD
    z : float
        Compression [m] of the rest state (isothermal settling, see :func:`c_inf`).
    input : {"displacement", "velocity"}
        ``"displacement"`` (u = z): states :math:`\xi = x - b z` (x the physical perturbation,
        b its response to a step in z), :math:`A = M`, :math:`B = M b`, :math:`D = c b + d`, so
        :math:`D = c_\infty` plus the bellows' high-frequency stiffness. ``"velocity"`` (u = ż):
        the physical states and z itself; D = 0.
    elements : bool
        Include the bellows elements (False: the gas force alone).
    minimal : bool
        Displacement input only: project onto range(M) (:func:`_reduce`), which removes the zero
        eigenvalues of mass conservation and the unobservable adiabatic temperatures; the
        states are then combinations of the scaled physical ones (named ``mode[k]``).

    Returns
    -------
    StateSpace
        The matrices A, B, C, D (SI; the output the force [N]) and the states' names.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> ss = asp.state_space(model, minimal=True)
    >>> k = ss.transfer([1.0, 15.41])                        # K(f) [N/m] at 1 Hz and at f0
    >>> np.allclose(k, asp.complex_stiffness(model, [1.0, 15.41]), rtol=1e-9), len(ss.states)
    (True, 3)
    """
    require_model(model)
    m, b, c, d, labels, scale = _system(model, z, elements)
    damping = linearize(model.elements).damping if elements else 0.0  # viscous dampers: E (displacement input)
    if input == "velocity":
        k = len(b)
        a_ = np.zeros((k + 1, k + 1))
        a_[:k, :k] = m
        return StateSpace(
            a_, np.append(b, 1.0)[:, None], np.append(c, d)[None, :], np.array([[damping]]), labels + ("z",), input
        )
    if input != "displacement":
        raise ValueError(f"input = {input!r}: expected 'displacement' or 'velocity'")
    if minimal:
        a_, b_, c_, d_, pb, _ = _reduce(m, b, c, d, scale)
        return StateSpace(a_, b_, c_, d_, tuple(f"mode[{k}]" for k in range(pb.shape[1])), input, damping)
    return StateSpace(m, (m @ b)[:, None], c[None, :], np.array([[c @ b + d]]), labels, input, damping)


def complex_stiffness(
    model: LFD, frequency: npt.ArrayLike, z: float = 0.0, *, elements: bool = True
) -> complex | np.ndarray:
    r"""Complex stiffness :math:`K(f) = \hat F/\hat z` [N/m] of the linearized model (:func:`state_space`).

    A linear damper :math:`c` adds :math:`i 2\pi f c`.

    Exact transfer function; :math:`f = 0` gives the static (isothermal if :math:`h > 0`)
    stiffness. Where a chamber has a heat law other than the constant one, or a wall that stores heat,
    its exact heat admittance :math:`H(i\\omega)` (:mod:`airspring.physics.heat`) is used at every
    frequency (not the realization the time integration runs). ``frequency`` [Hz], scalar or array; returns
    the same shape.

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    frequency : float or array_like
        [Hz].
    z : float
        Compression [m] of the operating point (default 0).
    elements : bool
        Include the bellows elements' linear parts (default True); False: the gas alone.

    Returns
    -------
    complex or ndarray of complex
        :math:`K(f)` [N/m], the shape of ``frequency``.

    Examples
    --------
    >>> import numpy as np, airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> np.round(asp.complex_stiffness(model, [0.0, 15.41, 1e3]) * 1e-3, 1)   # N/mm: isothermal, f0, closed
    array([ 19.2  +0.j , 241.9+215.1j, 456.9  +6.6j])
    """
    require_model(model)
    f = np.asarray(frequency, float)
    k = state_space(model, z, elements=elements, minimal=True).transfer(f)
    if not model.heat_laws_constant:  # the exact H(s) of the laws, frequency by frequency (f = 0: steady, exact)
        damping = linearize(model.elements).damping if elements else 0.0
        flat = np.atleast_1d(f).ravel()
        for j, fj in enumerate(flat):
            if fj > 0:
                s = 2j * np.pi * fj
                m, b, c, d, _, _ = _system(model, z, elements, admittances=_exact_admittances(model, s, z))
                k[j] = s * (c @ np.linalg.solve(s * np.eye(len(b)) - m, b)) + d + s * damping
    return k.reshape(f.shape) if f.ndim else complex(k[0])


def relaxation_frequencies(model: LFD, z: float = 0.0, *, elements: bool = False) -> np.ndarray:
    r"""Relaxation frequencies :math:`|\lambda_k|/(2\pi)` [Hz] of the linearized model, ascending.

    The eigenvalues :math:`\lambda_k` of the minimal realization (real and negative for a passive
    network): valve equalization (:math:`f_0` for two adiabatic chambers), wall heat exchange, and
    with ``elements`` the Maxwell branches.

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    z : float
        Compression [m] of the operating point (default 0).
    elements : bool
        Include the Maxwell branches of the bellows (default False: the gas alone).

    Returns
    -------
    ndarray
        The relaxation frequencies [Hz], ascending.

    Examples
    --------
    >>> import numpy as np, airspring as asp
    >>> np.round(asp.relaxation_frequencies(asp.load_config("examples/lfd_2chamber.toml")), 4)   # walls, valve
    array([ 0.0158,  0.0221, 15.4146])
    """
    require_model(model)
    ss = state_space(model, z, elements=elements, minimal=True)
    return np.sort(np.abs(np.linalg.eigvals(ss.A))) / (2 * np.pi) if ss.A.size else np.zeros(0)


# -- describing function of the nonlinear valves ----------------------------------------------------
def first_harmonic_conductance(valve: Valve, model, dp_amplitude: float) -> float:
    r"""Describing-function conductance [kg/(s Pa)] of a valve at a pressure-difference amplitude [Pa].

    .. math:: G_{eq}(\hat{\Delta p}) = \frac{1}{\pi\hat{\Delta p}}\int_0^{2\pi}
              \dot m(\hat{\Delta p}\sin\theta)\sin\theta\,d\theta

    the first harmonic of the full valve law for a sinusoidal :math:`\Delta p` about the mean
    pressure :math:`p_0` (:math:`p_{u,d} = p_0 \pm \Delta p/2`, :math:`T_u = T_0`), computed by the
    valve's kind (:meth:`~airspring.physics.valves.Valve.first_harmonic_conductance`; from its
    kernel law by default, :func:`~airspring.physics.valves.law_first_harmonic_conductance`).
    For :math:`\hat{\Delta p} \to 0` it is :func:`valve_conductance`; well above the laminar range
    the orifice gives :math:`N_{1/2}\,\alpha A_b\sqrt{2\rho_0/\hat{\Delta p}}`
    (:func:`airspring.analysis.scaling.describing_function_gain`).

    Raises
    ------
    DescribingFunctionRangeError
        (a ValueError) for :math:`\hat{\Delta p} \ge 2 p_0`.
    """
    return float(
        valve.first_harmonic_conductance(model.gas, model.initial_pressure, model.initial_temperature, dp_amplitude)
    )


def _pressure_response(model, conductances, frequency):
    """Complex chamber-pressure amplitudes [Pa] per unit z amplitude (gas and heat, no elements)."""
    m, b, c, d, _, scale = _system(model, 0.0, False, conductances)
    a_, b_, _, _, pb, bs = _reduce(m, b, c, d, scale)
    s = 2j * np.pi * frequency
    y = np.linalg.solve(s * np.eye(a_.shape[0]) - a_, b_[:, 0]) if a_.size else np.zeros(0)
    x = (pb @ y + bs) * scale
    return x[: model.n_chambers]


def equivalent_conductances(
    model, amplitude: float, frequency: float, *, rtol: float = 1e-12, max_iter: int = 500
) -> np.ndarray:
    r"""Amplitude-dependent describing-function conductances of all valves [kg/(s Pa)].

    Fixed point :math:`G_k = G_{eq,k}(\hat z\,|\hat p_i - \hat p_j|(G))`: the pressure-difference
    amplitude across each valve is the one the linear model (:func:`state_space`, gas and wall
    heat, bellows excluded) predicts with the current conductances, and each nonlinear valve is
    replaced by its first-harmonic conductance at that amplitude (:func:`first_harmonic_conductance`).
    For two adiabatic chambers this is the Zener model with :math:`G = G_{eq}`.

    Assumptions: :math:`\Delta p(t)` stays sinusoidal (the higher harmonics the valve creates
    are dropped), pressures and temperatures stay near :math:`p_0, T_0` (mean-state drift from
    rectified flow and dissipative heating ignored), the flow is quasi-steady. Linear valves
    keep their conductance. For two chambers the loop gain of the iteration is
    :math:`1/(2(1+\omega^2\tau^2)) \le 1/2`, so plain iteration converges.

    Parameters
    ----------
    model : LFD
    amplitude : float
        Excitation amplitude :math:`\hat z` [m].
    frequency : float
        Excitation frequency [Hz].
    """
    require_model(model)
    g = np.array([valve_conductance(v, model) for v in model.valves])
    for _ in range(max_iter):
        p = _pressure_response(model, g, frequency)
        new = np.array(
            [
                first_harmonic_conductance(v, model, amplitude * abs(p[v.between[0]] - p[v.between[1]]))
                for v in model.valves
            ]
        )
        if np.all(np.abs(new - g) <= rtol * np.abs(new)):
            return new
        g = new
    raise RuntimeError(f"equivalent conductance: no fixed point after {max_iter} iterations")


def equivalent_conductance(valve: Valve | int, model: LFD, amplitude: float, frequency: float) -> float:
    r"""Describing-function conductance [kg/(s Pa)] of one valve (:func:`equivalent_conductances`).

    ``valve`` is its index in ``model.valves`` or the valve object (chamber names or indices).

    Parameters
    ----------
    valve : Valve or int
        The valve, or its index in ``model.valves``.
    model : LFD
        The air spring air damping system.
    amplitude : float
        Compression amplitude :math:`\hat z` [m].
    frequency : float
        [Hz].

    Returns
    -------
    float
        :math:`G_{eq}` [kg/(s Pa)].

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> g_small = model.valves[0].small_signal_conductance(model.gas, 9e5, 293.15)    # at dp = 0 [kg/(s Pa)]
    >>> g1, g3 = (asp.equivalent_conductance(0, model, a, 2.0) for a in (1e-3, 3e-3))   # [kg/(s Pa)]
    >>> f"{g1:.3e}", bool(g3 < g1 < g_small)                # a turbulent orifice passes less per Pa at larger dp
    ('2.100e-07', True)
    """
    if not isinstance(valve, (int, np.integer)):
        names = model.chamber_names
        norm = replace(valve, between=tuple(model._index(b, names) for b in valve.between))
        hits = [k for k, v in enumerate(model.valves) if v == norm]
        if not hits:
            raise ValueError(f"valve {valve!r} is not a valve of model {model.name!r}")
        valve = hits[0]
    return float(equivalent_conductances(model, amplitude, frequency)[valve])


# -- summary --------------------------------------------------------------------------------------
def _max_loss_stiffness(model) -> float:
    """max over f of Im K(f) [N/m] of the gas part (state space), found numerically."""
    fr = relaxation_frequencies(model)
    fr = fr[fr > 0]
    if fr.size == 0:
        return 0.0
    grid = np.logspace(np.log10(fr.min()) - 3, np.log10(fr.max()) + 3, 400)
    im = np.imag(np.asarray(complex_stiffness(model, grid, elements=False)))
    k = int(np.argmax(im))
    lo, hi = np.log10(grid[max(k - 1, 0)]), np.log10(grid[min(k + 1, len(grid) - 1)])
    from scipy import optimize  # (here: scipy.optimize costs 0.2 s of start-up to every command that loads this module)

    res = optimize.minimize_scalar(
        lambda lf: -np.imag(complex_stiffness(model, 10**lf, elements=False)),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return float(max(-res.fun, im[k]))


def equivalent_tuning_frequency(model: LFD, amplitude: float) -> float:
    r"""Tuning frequency [Hz] of a two-chamber model with nonlinear valves, by describing function.

    At :math:`\omega\tau = 1` the Zener model gives the pressure-difference amplitude
    :math:`\hat{\Delta p} = \kappa p_0 |A_1/V_1 - A_2/V_2|\,\hat z/\sqrt 2`; with
    :math:`G = G_{eq}(\hat{\Delta p})` (:func:`~airspring.analysis.linear.first_harmonic_conductance`,
    the full valve law; valves in parallel summed),
    :math:`f_0 = \kappa R T_0 G (V_1+V_2)/(2\pi V_1 V_2)`. This is the frequency where the
    describing-function :math:`W_d` peaks, at the Zener :math:`W_{d,max}`. Adiabatic chambers.

    Parameters
    ----------
    model : LFD
        A two-chamber model with nonlinear valves.
    amplitude : float
        Compression amplitude :math:`\hat z` [m].

    Returns
    -------
    float
        :math:`f_0` [Hz].

    Raises
    ------
    DescribingFunctionRangeError
        (a ValueError, with ``amplitude``) where :math:`\hat{\Delta p} \ge 2 p_0`, naming the largest
        amplitude with a linear theory.

    Examples
    --------
    >>> import airspring as asp
    >>> round(asp.equivalent_tuning_frequency(asp.load_config("examples/lfd_2chamber.toml"), 1e-3), 3)  # Hz at 1 mm
    3.714
    """
    _two_chamber(model)
    v1, v2 = (c.volume for c in model.chambers)
    a1, a2 = (float(c.displacement_area(0.0)) for c in model.chambers)
    dp = model.gas.kappa * model.initial_pressure * abs(a1 / v1 - a2 / v2) * amplitude / math.sqrt(2.0)
    try:
        g = sum(first_harmonic_conductance(v, model, dp) for v in model.valves)
    except DescribingFunctionRangeError as exc:
        largest = amplitude * exc.limit / dp  # dp is proportional to the amplitude
        raise DescribingFunctionRangeError(
            f"at the tuning frequency the linear theory puts a pressure-"
            f"difference amplitude of {dp * 1e-5:.4g} bar across the valve (kappa p0 |A1/V1 - A2/V2| z/sqrt(2)), "
            f"at least 2 p0 = {exc.limit * 1e-5:.4g} bar, where a sinusoidal pressure difference about p0 would "
            "drive a chamber pressure below zero: the valve has no describing function (no f0_equivalent); the "
            f"linear theory holds up to {largest * 1e3:.2f} mm here",
            dp,
            exc.limit,
            amplitude,
        ) from None
    return zener(model, conductance=g).f0


def linear_summary(model, amplitudes) -> dict:
    r"""Linear-theory figures of a model for the CLI.

    Returns a dict with ``c0``, ``c_inf`` [N/m] (eqs. (1), (5), gas only; ``c0`` per group of chambers
    joined by valves); ``groups`` (the chamber names of each group, :func:`chamber_groups`) and
    ``closed_chambers`` (those joined to no other chamber); ``tau`` [s] and ``f0``
    [Hz] of the Zener element (two chambers; None otherwise); ``relaxation_frequencies`` [Hz]
    (:func:`relaxation_frequencies`, any number of chambers, gas with wall heat);
    ``amplitudes`` [m]; ``wd_max`` [J] per amplitude — the Zener value
    :math:`\frac{\pi}{2}(c_\infty - c_0)\hat z^2` (eq. (6)) for two chambers, else
    :math:`\pi\hat z^2 \max_f \mathrm{Im}\,K` of the adiabatic network (gas only, state space); and
    ``f0_equivalent`` [Hz] per amplitude for two chambers with a nonlinear valve
    (:func:`equivalent_tuning_frequency`), else None.
    """
    require_model(model)
    amps = [float(a) for a in np.atleast_1d(amplitudes)]
    two = model.n_chambers == 2 and len(model.valves) > 0
    grp, names = chamber_groups(model), model.chamber_names
    groups = [[names[i] for i in np.flatnonzero(grp == k)] for k in np.unique(grp)]
    out = {
        "c0": c0(model),
        "c_inf": c_inf(model),
        "tau": None,
        "f0": None,
        "groups": groups,
        "closed_chambers": [g[0] for g in groups if len(g) == 1 and model.n_chambers > 1],
        "relaxation_frequencies": relaxation_frequencies(model).tolist(),
        "amplitudes": amps,
        "wd_max": None,
        "f0_equivalent": None,
    }
    if two:
        zn = zener(model)
        out.update(tau=zn.tau, f0=zn.f0, wd_max=[float(zn.wd_max(a)) for a in amps])
        if any(v.nonlinear for v in model.valves):
            out["f0_equivalent"] = [equivalent_tuning_frequency(model, a) for a in amps]
    else:
        adiabatic = model.replace(
            heat_transfer_coefficient=0.0,
            heat_transfer=None,
            chambers=[replace(c, heat_transfer=None, wall=None) for c in model.chambers],
        )
        kmax = _max_loss_stiffness(adiabatic)
        out["wd_max"] = [float(np.pi * a * a * kmax) for a in amps]
    return out
