r"""Valves: the stateless connectors between two chambers (docs/model.md "Valve flow"; paper eqs. (14)-(16), (22), (23)).

Sign convention: :func:`valve_mass_flow` returns the mass flow [kg/s] from the valve's
first chamber ``i`` to its second chamber ``j``; it is positive when ``p_i > p_j``. The
flow carries the specific enthalpy :math:`c_p T_{up}` of the upstream chamber (eq. (11)).

**Kinds carry their own behaviour; laws reach the kernels.** The compiled kernels know a
fixed set of *valve laws* (:data:`KERNEL_LAWS`): the isentropic orifice with a laminar core
(:data:`ORIFICE`, with an optional area schedule), the linear valve (:data:`LINEAR`) and the
pressure-limiting valve (:data:`PRESSURE_LIMITING`), each reading the parameter vector
:data:`PARAMETER_LAYOUT`. Compiled code cannot dispatch on a Python class registered from
outside, so a *kind* (a frozen dataclass subclass of :class:`Valve`, registered in
:data:`VALVE_KINDS` with :func:`register_valve_kind`) maps itself onto one law: its class
attribute ``code`` names the law and :meth:`Valve.parameters` fills the law's vector (an orifice
given by its diameter fills the area :math:`\pi d^2/4`; a valve whose area follows time fills an
area schedule). The kind also carries

* the SI unit of each of its configuration keys (``units``) and which keys may be left out
  (``optional``): the configuration's unit table is built from the registered kinds;
* its linearizations, :meth:`Valve.small_signal_conductance` (small-signal :math:`d\dot m/d\Delta p` at
  :math:`\Delta p = 0`) and :meth:`Valve.first_harmonic_conductance` (describing function at a
  pressure-difference amplitude), computed by default from its law
  (:func:`law_conductance`, :func:`law_first_harmonic_conductance`), so a new kind that reuses a
  law gets them for free and may override them;
* :meth:`Valve.check_gas` (what it needs of the gas, e.g. :math:`\pi_{lam} > \pi^*(\kappa)`)
  and :meth:`Valve.with_area` (for valve-area sweeps).

A kind whose physics no law expresses needs a new law in the kernels (a new ``code`` branch in
:func:`valve_mass_flow_fast` and :func:`valve_mass_flow_partials`), not only a class.

**Critical pressure ratio.** :math:`\pi^* = (2/(\kappa+1))^{\kappa/(\kappa-1)}`
(:func:`~airspring.physics.gas.critical_pressure_ratio`) depends on the gas, which a valve does not
know: a kind validates :math:`\pi_{lam}` against the smallest admissible critical ratio
(:math:`\inf_{\kappa>1}\pi^* = 0`, so :math:`0 < \pi_{lam} < 1`), and the network
(:class:`~airspring.model.LFD`, the configuration loader) against :math:`\pi^*(\kappa)` of its gas
through :meth:`Valve.check_gas`.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 4.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
import math
from typing import ClassVar

import numpy as np
from .._jit import compiled

from .gas import critical_pressure_ratio
from .kinds import add_kind, check_kind

#: Layout of the per-valve parameter vector the kernels read.
PARAMETER_LAYOUT = (
    "area",
    "discharge_coefficient",
    "laminar_pressure_ratio",
    "conductance",
    "opening_pressure",
    "area_resilience",
    "max_area",
    "leak_area",
)
N_VALVE_PARAMETERS = len(PARAMETER_LAYOUT)
#: the slot of each parameter in the vector (:data:`PARAMETER_LAYOUT`)
(
    AREA,
    DISCHARGE_COEFFICIENT,
    LAMINAR_PRESSURE_RATIO,
    CONDUCTANCE,
    OPENING_PRESSURE,
    AREA_RESILIENCE,
    MAX_AREA,
    LEAK_AREA,
) = (
    PARAMETER_LAYOUT.index(name)
    for name in (
        "area",
        "discharge_coefficient",
        "laminar_pressure_ratio",
        "conductance",
        "opening_pressure",
        "area_resilience",
        "max_area",
        "leak_area",
    )
)

ORIFICE, LINEAR, PRESSURE_LIMITING = 0, 1, 2
#: The valve laws of the compiled kernels: ``code`` -> name. A kind maps itself onto one of them.
KERNEL_LAWS = {ORIFICE: "orifice", LINEAR: "linear", PRESSURE_LIMITING: "pressure_limiting"}

__all__ = [
    "PARAMETER_LAYOUT",
    "N_VALVE_PARAMETERS",
    "law_parameters",
    "AREA",
    "DISCHARGE_COEFFICIENT",
    "LAMINAR_PRESSURE_RATIO",
    "CONDUCTANCE",
    "OPENING_PRESSURE",
    "AREA_RESILIENCE",
    "MAX_AREA",
    "LEAK_AREA",
    "ORIFICE",
    "LINEAR",
    "PRESSURE_LIMITING",
    "KERNEL_LAWS",
    "outflow_function",
    "psi_given_critical",
    "orifice_mass_flow",
    "pressure_limiting_area",
    "valve_mass_flow",
    "valve_mass_flow_fast",
    "valve_mass_flow_partials",
    "law_conductance",
    "law_first_harmonic_conductance",
    "DescribingFunctionRangeError",
    "Valve",
    "OrificeValve",
    "LinearValve",
    "PressureLimitingValve",
    "VALVE_KINDS",
    "register_valve_kind",
    "unregister_valve_kind",
    "check_value",
    "check_orifice_coefficients",
]


def law_parameters(
    *,
    area: float = 0.0,
    discharge_coefficient: float = 1.0,
    laminar_pressure_ratio: float = 0.999,
    conductance: float = 0.0,
    opening_pressure: float = 0.0,
    area_resilience: float = 0.0,
    max_area: float = 0.0,
    leak_area: float = 0.0,
) -> np.ndarray:
    r"""The parameter vector of a kernel law (:data:`PARAMETER_LAYOUT`), built by keyword, SI.

    Parameters
    ----------
    area : float
        Orifice area :math:`A_b` [m^2] (orifice law).
    discharge_coefficient, laminar_pressure_ratio : float
        :math:`\alpha` [-] and :math:`\pi_{lam}` [-] (orifice and pressure-limiting laws).
    conductance : float
        :math:`G` [kg/(s Pa)] (linear law).
    opening_pressure, area_resilience, max_area, leak_area : float
        :math:`\Delta p_{open}` [Pa], :math:`s` [m^2/Pa], :math:`A_{max}`, :math:`A_{leak}` [m^2]
        (pressure-limiting law, eq. (23)).

    Examples
    --------
    >>> law_parameters(area=4e-6)[AREA], law_parameters(conductance=2e-8)[CONDUCTANCE]
    (np.float64(4e-06), np.float64(2e-08))
    """
    given = {
        "area": area,
        "discharge_coefficient": discharge_coefficient,
        "laminar_pressure_ratio": laminar_pressure_ratio,
        "conductance": conductance,
        "opening_pressure": opening_pressure,
        "area_resilience": area_resilience,
        "max_area": max_area,
        "leak_area": leak_area,
    }
    return np.array([float(given[name]) for name in PARAMETER_LAYOUT])


@compiled
def outflow_function(pi, kappa):
    r"""Outflow function :math:`\psi(\pi)` of the isentropic nozzle (eq. (14)).

    .. math::
        \psi(\pi) = \sqrt{\frac{\kappa}{\kappa-1}\left(\pi^{2/\kappa} - \pi^{(\kappa+1)/\kappa}\right)}
        \quad (\pi^* < \pi \le 1), \qquad \psi(\pi) = \psi(\pi^*) \quad (\pi \le \pi^*, \text{choked})

    Parameters
    ----------
    pi : float
        Pressure ratio downstream/upstream :math:`\pi = p_d/p_u` [-], in [0, 1].
    kappa : float
        Ratio of heat capacities [-].
    """
    return psi_given_critical(pi, kappa, critical_pressure_ratio(kappa))


@compiled(inline="always")
def psi_given_critical(pi, kappa, pic):
    """:func:`outflow_function` with the critical ratio :math:`\\pi^*` given (one power instead of three)."""
    if pi < pic:
        pi = pic
    a = pi ** (1.0 / kappa)  # pi^(2/k) = a^2, pi^((k+1)/k) = pi a
    arg = a * (a - pi)
    if arg < 0.0:
        arg = 0.0
    return math.sqrt(kappa / (kappa - 1.0) * arg)


@compiled
def orifice_mass_flow(p_up, t_up, p_down, area, alpha, kappa, gas_constant, pi_lam):
    r"""Mass flow through an isentropic orifice with a laminar region near :math:`\pi = 1`.

    .. math::
        \dot m = \alpha A_b\, p_u \sqrt{\frac{2}{R T_u}}\, \psi(\pi) \quad (\pi < \pi_{lam}),
        \qquad
        \dot m = \dot m(\pi_{lam}) \frac{1-\pi}{1-\pi_{lam}} \quad (\pi \ge \pi_{lam})

    The laminar branch regularizes the infinite conductance of the nozzle law at
    :math:`\Delta p = 0` and is continuous at :math:`\pi_{lam}` (docs/model.md, section 4).

    Parameters
    ----------
    p_up, p_down : float
        Upstream and downstream pressure [Pa], ``p_up >= p_down``.
    t_up : float
        Upstream temperature [K].
    area : float
        Valve area :math:`A_b` [m^2].
    alpha : float
        Discharge coefficient [-].
    kappa, gas_constant : float
        [-], [J/(kg K)].
    pi_lam : float
        Laminar pressure ratio [-], in (π*, 1).

    Returns
    -------
    float
        :math:`\dot m \ge 0` [kg/s] from upstream to downstream.
    """
    pic = critical_pressure_ratio(kappa)
    return _orifice(
        p_up, t_up, p_down, area, alpha, kappa, gas_constant, pi_lam, pic, psi_given_critical(pi_lam, kappa, pic)
    )


@compiled(inline="always")
def _orifice(p_up, t_up, p_down, area, alpha, kappa, gas_constant, pi_lam, pic, psi_lam):
    r""":func:`orifice_mass_flow` with the constants :math:`\pi^*` and :math:`\psi(\pi_{lam})` given."""
    if area <= 0.0 or p_up <= 0.0:
        return 0.0
    pi = p_down / p_up
    scale = alpha * area * p_up * math.sqrt(2.0 / (gas_constant * t_up))
    if pi >= pi_lam:
        return scale * psi_lam * (1.0 - pi) / (1.0 - pi_lam)
    return scale * psi_given_critical(pi, kappa, pic)


@compiled(inline="always")
def pressure_limiting_area(dp, opening_pressure, area_resilience, max_area, leak_area):
    r"""Open area of a pressure-limiting valve (eq. (23)).

    .. math:: A_b = A_{leak} + \min\left(A_{max},\; s\,\max(0, \Delta p - \Delta p_{open})\right)

    Parameters
    ----------
    dp : float
        Pressure difference across the valve [Pa], >= 0.
    opening_pressure : float
        :math:`\Delta p_{open}` [Pa].
    area_resilience : float
        :math:`s` [m^2/Pa].
    max_area, leak_area : float
        [m^2].
    """
    opening = area_resilience * max(0.0, dp - opening_pressure)
    return leak_area + min(max_area, opening)


@compiled
def valve_mass_flow(
    code,
    area,
    alpha,
    pi_lam,
    conductance,
    opening_pressure,
    area_resilience,
    max_area,
    leak_area,
    p_i,
    t_i,
    p_j,
    t_j,
    kappa,
    gas_constant,
):
    r"""Signed mass flow [kg/s] from chamber i to chamber j through one valve.

    Upstream is the chamber at the higher pressure (eqs. (11), (15), (16)).

    Parameters
    ----------
    code : int
        Valve kind (:data:`ORIFICE`, :data:`LINEAR`, :data:`PRESSURE_LIMITING`).
    area : float
        Current valve area [m^2] of an orifice (the continuously variable valve passes a
        time-dependent value here); ignored by the other kinds.
    alpha, pi_lam : float
        Discharge coefficient [-] and laminar pressure ratio [-] (orifice, pressure-limiting).
    conductance : float
        :math:`G` [kg/(s Pa)] of a linear valve.
    opening_pressure, area_resilience, max_area, leak_area : float
        Pressure-limiting valve, [Pa], [m^2/Pa], [m^2], [m^2] (eq. (23)).
    p_i, t_i, p_j, t_j : float
        Pressures [Pa] and temperatures [K] of the two chambers.
    kappa, gas_constant : float
    """
    pic = critical_pressure_ratio(kappa)
    return valve_mass_flow_fast(
        code,
        area,
        alpha,
        pi_lam,
        conductance,
        opening_pressure,
        area_resilience,
        max_area,
        leak_area,
        p_i,
        t_i,
        p_j,
        t_j,
        kappa,
        gas_constant,
        pic,
        psi_given_critical(pi_lam, kappa, pic),
    )


@compiled(inline="always")
def valve_mass_flow_fast(
    code,
    area,
    alpha,
    pi_lam,
    conductance,
    opening_pressure,
    area_resilience,
    max_area,
    leak_area,
    p_i,
    t_i,
    p_j,
    t_j,
    kappa,
    gas_constant,
    pic,
    psi_lam,
):
    r""":func:`valve_mass_flow` with :math:`\pi^*` and :math:`\psi(\pi_{lam})` given (the kernels' hot path)."""
    if code == LINEAR:
        return conductance * (p_i - p_j)
    if p_i >= p_j:
        sign, pu, tu, pd = 1.0, p_i, t_i, p_j
    else:
        sign, pu, tu, pd = -1.0, p_j, t_j, p_i
    if code == PRESSURE_LIMITING:
        area = pressure_limiting_area(pu - pd, opening_pressure, area_resilience, max_area, leak_area)
    return sign * _orifice(pu, tu, pd, area, alpha, kappa, gas_constant, pi_lam, pic, psi_lam)


# -- the kernel's valve laws, evaluated from Python ---------------------------------------------


def _law_area_at_rest(code, par):
    """Open area [m^2] of an orifice-type law at Delta p = 0 (pressure-limiting: eq. (23) at 0)."""
    if code == PRESSURE_LIMITING:
        return pressure_limiting_area(0.0, par[OPENING_PRESSURE], par[AREA_RESILIENCE], par[MAX_AREA], par[LEAK_AREA])
    return par[AREA]


def law_conductance(code: int, parameters, gas, pressure: float, temperature: float) -> float:
    r"""Small-signal conductance :math:`G = d\dot m/d\Delta p` at :math:`\Delta p = 0` [kg/(s Pa)] of a kernel law.

    * :data:`LINEAR`: the conductance :math:`G` itself.
    * :data:`ORIFICE`: the slope of the laminar branch of eq. (14) (docs/model.md),
      :math:`G = \dot m(\pi_{lam}) / ((1-\pi_{lam}) p_0)
      = \alpha A_b \sqrt{2/(R T_0)}\,\psi(\pi_{lam})/(1-\pi_{lam})`, exact for :math:`\pi \ge \pi_{lam}`;
      it does not depend on the pressure.
    * :data:`PRESSURE_LIMITING` (eq. (23)): the same with the open area at :math:`\Delta p = 0`
      (:math:`A_{leak}` for :math:`\Delta p_{open} \ge 0`; :math:`dA_b/d\Delta p` multiplies a zero flow).

    Parameters
    ----------
    code : int
        The law (:data:`KERNEL_LAWS`).
    parameters : ndarray
        The parameter vector (:data:`PARAMETER_LAYOUT`), SI.
    gas : Gas
    pressure, temperature : float
        Rest state :math:`p_0` [Pa], :math:`T_0` [K].

    Examples
    --------
    >>> from airspring.physics.gas import Gas
    >>> g = law_conductance(LINEAR, law_parameters(conductance=2e-8), Gas(), 9e5, 293.15)
    >>> float(g)
    2e-08
    """
    par = np.asarray(parameters, float)
    if code == LINEAR:
        return float(par[CONDUCTANCE])
    pil = par[LAMINAR_PRESSURE_RATIO]
    mdot = orifice_mass_flow(
        pressure,
        temperature,
        pressure * pil,
        _law_area_at_rest(code, par),
        par[DISCHARGE_COEFFICIENT],
        gas.kappa,
        gas.gas_constant,
        pil,
    )
    return float(mdot / ((1.0 - pil) * pressure))


class DescribingFunctionRangeError(ValueError):
    """A pressure-difference amplitude of at least :math:`2 p_0`: no sinusoidal :math:`\\Delta p` about
    :math:`p_0` keeps both chamber pressures positive, so no describing function exists.

    ``reason`` is the message; ``dp_amplitude`` and ``limit`` [Pa] say by how much; ``amplitude`` [m] is
    the excitation amplitude that led there, where an analysis knows it (else None; named in the message).
    """

    def __init__(self, reason, dp_amplitude, limit, amplitude=None):
        self.reason, self.dp_amplitude, self.limit, self.amplitude = reason, dp_amplitude, limit, amplitude
        super().__init__(reason if amplitude is None else f"amplitude {amplitude * 1e3:.6g} mm: {reason}")


def _law_kinks(code, par, pressure, kappa):
    """Pressure differences [Pa] where the law changes branch (laminar, choked, valve opening and full open)."""
    pil, pic = par[LAMINAR_PRESSURE_RATIO], critical_pressure_ratio(kappa)
    kinks = [2 * pressure * (1 - pil) / (1 + pil), 2 * pressure * (1 - pic) / (1 + pic)]
    if code == PRESSURE_LIMITING:
        kinks.append(par[OPENING_PRESSURE])
        if par[AREA_RESILIENCE] > 0:
            kinks.append(par[OPENING_PRESSURE] + par[MAX_AREA] / par[AREA_RESILIENCE])
    return kinks


def law_first_harmonic_conductance(
    code: int, parameters, gas, pressure: float, temperature: float, dp_amplitude: float
) -> float:
    r"""Describing-function conductance [kg/(s Pa)] of a kernel law at a pressure-difference amplitude [Pa].

    .. math:: G_{eq}(\hat{\Delta p}) = \frac{1}{\pi\hat{\Delta p}}\int_0^{2\pi}
              \dot m(\hat{\Delta p}\sin\theta)\sin\theta\,d\theta

    the first harmonic of the full law (orifice with choked, subsonic and laminar flow; the
    pressure-limiting area) for a sinusoidal :math:`\Delta p` about the mean pressure :math:`p_0`
    (:math:`p_{u,d} = p_0 \pm \Delta p/2`, :math:`T_u = T_0`); integrated with the law's kinks as
    break points (relative tolerance 1e-12). :data:`LINEAR` and :math:`\hat{\Delta p} \to 0` give
    :func:`law_conductance`.

    Raises
    ------
    DescribingFunctionRangeError
        For :math:`\hat{\Delta p} \ge 2 p_0` (a chamber pressure would turn negative).

    Examples
    --------
    >>> from airspring.physics.gas import Gas
    >>> par = OrificeValve((0, 1), area=4e-6).parameters()
    >>> g_small = law_first_harmonic_conductance(ORIFICE, par, Gas(), 9e5, 293.15, 500.0)   # laminar core
    >>> bool(abs(g_small / law_conductance(ORIFICE, par, Gas(), 9e5, 293.15) - 1) < 1e-10)
    True
    """
    par = np.asarray(parameters, float)
    if code == LINEAR or dp_amplitude <= 0:
        return law_conductance(code, par, gas, pressure, temperature)
    if dp_amplitude >= 2 * pressure:
        raise DescribingFunctionRangeError(
            f"pressure-difference amplitude {dp_amplitude:.6g} Pa across the valve is at least 2 p0 = "
            f"{2 * pressure:.6g} Pa: a sinusoidal pressure difference about p0 would drive a chamber pressure "
            "below zero, so the valve has no describing function (linear theory) there",
            dp_amplitude,
            2 * pressure,
        )
    from scipy import integrate

    kappa, r, pil = gas.kappa, gas.gas_constant, par[LAMINAR_PRESSURE_RATIO]
    pts = [math.asin(k / dp_amplitude) for k in _law_kinks(code, par, pressure, kappa) if 0 < k < dp_amplitude]

    def integrand(th):
        dp = dp_amplitude * math.sin(th)
        a = (
            pressure_limiting_area(dp, par[OPENING_PRESSURE], par[AREA_RESILIENCE], par[MAX_AREA], par[LEAK_AREA])
            if code == PRESSURE_LIMITING
            else par[AREA]
        )
        return orifice_mass_flow(
            pressure + dp / 2, temperature, pressure - dp / 2, a, par[DISCHARGE_COEFFICIENT], kappa, r, pil
        ) * math.sin(th)

    val, _ = integrate.quad(integrand, 0.0, math.pi / 2, points=pts or None, epsabs=0.0, epsrel=1e-12, limit=400)
    return float(4.0 * val / (math.pi * dp_amplitude))


# -- the kinds -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Valve(ABC):
    """Base of the valve kinds: a connector between chambers ``between[0]`` and ``between[1]``.

    ``between`` holds chamber indices once the network is built (names in the configuration).
    A kind carries its own behaviour (module docstring): ``kind`` (its configuration name),
    ``units`` (the SI unit of each configuration key; a dict for a nested table),
    ``optional`` (keys the configuration may leave out; by default those with a default), ``code`` and :meth:`parameters` (the
    kernel law it maps onto), and the linearizations :meth:`small_signal_conductance` and
    :meth:`first_harmonic_conductance` (from the law unless the kind knows better).

    Parameters
    ----------
    between : tuple of (str or int)
        The two chambers it joins, ``(i, j)``: names (as in the configuration) or indices [-]; the
        mass flow [kg/s] is positive from ``i`` to ``j``.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> v = model.valves[0]
    >>> isinstance(v, asp.Valve), v.between, v.nonlinear   # chamber indices once the model is built
    (True, (0, 1), True)
    """

    between: tuple
    code: ClassVar[int]
    kind: ClassVar[str]
    units: ClassVar[dict] = {}
    #: keys the configuration may leave out; None: the fields with a default
    optional: ClassVar[tuple | None] = None
    #: whether :meth:`with_area` sets the valve's open area (a valve-area sweep changes such valves)
    sized_by_area: ClassVar[bool] = False

    @abstractmethod
    def parameters(self) -> np.ndarray:
        """The kernel parameter vector (:data:`PARAMETER_LAYOUT`), SI."""

    def area_schedule(self):
        """``(t [s], area [m^2])`` table of a continuously variable valve (:data:`ORIFICE` law), or None."""
        return None

    def rest_parameters(self) -> np.ndarray:
        """The parameter vector at rest, t = 0 (a continuously variable valve at its area at t = 0)."""
        par = np.array(self.parameters(), float)
        sched = self.area_schedule()
        if sched is not None:
            par[AREA] = float(np.interp(0.0, np.asarray(sched[0], float), np.asarray(sched[1], float)))
        return par

    @property
    def nonlinear(self) -> bool:
        """Whether the conductance depends on the pressure-difference amplitude (all laws but :data:`LINEAR`)."""
        return self.code != LINEAR

    def small_signal_conductance(self, gas, pressure: float, temperature: float) -> float:
        r"""Small-signal conductance :math:`d\dot m/d\Delta p` at :math:`\Delta p = 0` [kg/(s Pa)] (:func:`law_conductance`)."""
        return law_conductance(self.code, self.rest_parameters(), gas, pressure, temperature)

    def first_harmonic_conductance(self, gas, pressure: float, temperature: float, dp_amplitude: float) -> float:
        """Describing-function conductance [kg/(s Pa)] at ``dp_amplitude`` [Pa] (:func:`law_first_harmonic_conductance`)."""
        return law_first_harmonic_conductance(
            self.code, self.rest_parameters(), gas, pressure, temperature, dp_amplitude
        )

    def check_gas(self, gas) -> None:
        r"""Raise ValueError if the valve does not suit ``gas``: a laminar pressure ratio at or below the
        critical ratio :math:`\pi^*(\kappa)` of that gas (the laminar branch would swallow the choked one)."""
        if self.code == LINEAR:
            return
        pil, pic = float(self.parameters()[LAMINAR_PRESSURE_RATIO]), critical_pressure_ratio(gas.kappa)
        if not pic < pil < 1.0:
            raise ValueError(
                f"valve laminar_pressure_ratio = {pil}: expected a ratio between the critical ratio "
                f"({pic:.4f} for kappa = {gas.kappa:g}) and 1"
            )

    def with_area(self, area: float) -> "Valve":
        """This valve with its open area set to ``area`` [m^2] (kinds with :attr:`sized_by_area`)."""
        raise ValueError(f"valve kind {self.kind!r} has no single open area to set")


@dataclass(frozen=True)
class OrificeValve(Valve):
    r"""Isentropic orifice (eq. (14)) with choked, subsonic and laminar flow.

    Parameters
    ----------
    area : float
        Valve area :math:`A_b` [m^2].
    discharge_coefficient : float
        :math:`\alpha` [-], in (0, 1], default 1.
    laminar_pressure_ratio : float
        :math:`\pi_{lam}` [-], default 0.999; in (0, 1) here, above the critical ratio
        :math:`\pi^*(\kappa)` of the model's gas (checked by :meth:`Valve.check_gas`).
    schedule : tuple of ndarray, optional
        Continuously variable valve (Figure 6b, eq. (22)): times [s] and areas [m^2],
        interpolated linearly, held beyond the ends. Replaces ``area`` when given.

    Examples
    --------
    >>> import airspring as asp
    >>> v = asp.OrificeValve(("upper", "lower"), area=4e-6)
    >>> g = v.small_signal_conductance(asp.Gas(), 9e5, 293.15)          # laminar branch at dp = 0 [kg/(s Pa)]
    >>> g2 = asp.OrificeValve(("upper", "lower"), area=8e-6).small_signal_conductance(asp.Gas(), 9e5, 293.15)
    >>> f"{g:.3e}", round(g2 / g, 9)                       # proportional to the area
    ('6.163e-07', 2.0)
    """

    area: float = 0.0
    discharge_coefficient: float = 1.0
    laminar_pressure_ratio: float = 0.999
    schedule: tuple | None = None
    code: ClassVar[int] = ORIFICE
    kind: ClassVar[str] = "orifice"
    units: ClassVar[dict] = {
        "area": "m^2",
        "discharge_coefficient": "",
        "laminar_pressure_ratio": "",
        "schedule": {"time": "s", "area": "m^2"},
    }
    optional: ClassVar[tuple] = ("discharge_coefficient", "laminar_pressure_ratio", "schedule")
    sized_by_area: ClassVar[bool] = True

    def __post_init__(self):
        check_value("area", self.area, allow_zero=True)
        check_orifice_coefficients(self.discharge_coefficient, self.laminar_pressure_ratio)

    def parameters(self):
        return law_parameters(
            area=self.area,
            discharge_coefficient=self.discharge_coefficient,
            laminar_pressure_ratio=self.laminar_pressure_ratio,
        )

    def area_schedule(self):
        return self.schedule

    def with_area(self, area):
        return replace(self, area=float(area), schedule=None)


@dataclass(frozen=True)
class LinearValve(Valve):
    r"""Laminar valve :math:`\dot m = G (p_i - p_j)`; with it the small-amplitude model is exactly linear.

    Parameters
    ----------
    conductance : float
        :math:`G` [kg/(s Pa)] = [m s].

    Examples
    --------
    >>> import airspring as asp
    >>> v = asp.LinearValve(("upper", "lower"), conductance=1e-8)
    >>> v.small_signal_conductance(asp.Gas(), 9e5, 293.15), v.nonlinear   # G [kg/(s Pa)] at any pressure
    (1e-08, False)
    """

    conductance: float = 0.0
    code: ClassVar[int] = LINEAR
    kind: ClassVar[str] = "linear"
    units: ClassVar[dict] = {"conductance": "kg/(s*Pa)"}
    optional: ClassVar[tuple] = ()

    def __post_init__(self):
        check_value("conductance", self.conductance, allow_zero=True)

    def parameters(self):
        return law_parameters(conductance=self.conductance)


@dataclass(frozen=True)
class PressureLimitingValve(Valve):
    r"""Pressure-limiting valve (eq. (23)): orifice whose area opens with the pressure difference.

    Parameters
    ----------
    opening_pressure : float
        :math:`\Delta p_{open}` [Pa].
    area_resilience : float
        :math:`s` [m^2/Pa].
    max_area : float
        Largest opening beyond the leak [m^2].
    leak_area : float
        Always-open area [m^2], default 0.
    discharge_coefficient, laminar_pressure_ratio : float
        As for :class:`OrificeValve`.

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.physics.valves import pressure_limiting_area
    >>> v = asp.PressureLimitingValve(
    ...     ("upper", "lower"), opening_pressure=1e5, area_resilience=1e-10, max_area=8e-6, leak_area=1e-6
    ... )
    >>> law = (v.opening_pressure, v.area_resilience, v.max_area, v.leak_area)
    >>> [float(pressure_limiting_area(dp, *law)) for dp in (0.0, 1.5e5, 1e6)]   # eq. (23): leak, opening, open [m^2]
    [1e-06, 6e-06, 9e-06]
    >>> leak = asp.OrificeValve(("upper", "lower"), area=1e-6)            # closed at rest: the leak's orifice
    >>> gas = asp.Gas()
    >>> round(v.small_signal_conductance(gas, 9e5, 293.15) / leak.small_signal_conductance(gas, 9e5, 293.15), 9)
    1.0
    """

    opening_pressure: float = 0.0
    area_resilience: float = 0.0
    max_area: float = 0.0
    leak_area: float = 0.0
    discharge_coefficient: float = 1.0
    laminar_pressure_ratio: float = 0.999
    code: ClassVar[int] = PRESSURE_LIMITING
    kind: ClassVar[str] = "pressure_limiting"
    units: ClassVar[dict] = {
        "opening_pressure": "Pa",
        "area_resilience": "m^2/Pa",
        "max_area": "m^2",
        "leak_area": "m^2",
        "discharge_coefficient": "",
        "laminar_pressure_ratio": "",
    }
    optional: ClassVar[tuple] = ("discharge_coefficient", "laminar_pressure_ratio", "leak_area")

    def __post_init__(self):
        for key in ("opening_pressure", "area_resilience", "max_area", "leak_area"):
            check_value(key, getattr(self, key), allow_zero=True)
        check_orifice_coefficients(self.discharge_coefficient, self.laminar_pressure_ratio)

    def parameters(self):
        return law_parameters(
            discharge_coefficient=self.discharge_coefficient,
            laminar_pressure_ratio=self.laminar_pressure_ratio,
            opening_pressure=self.opening_pressure,
            area_resilience=self.area_resilience,
            max_area=self.max_area,
            leak_area=self.leak_area,
        )


# -- validation helpers of the kinds --------------------------------------------------------------


def check_value(key: str, value: float, allow_zero: bool = False) -> float:
    """Raise ValueError unless ``value`` is finite and positive (non-negative with ``allow_zero``)."""
    ok = value >= 0 if allow_zero else value > 0
    if not (np.isfinite(value) and ok):
        raise ValueError(
            f"valve {key} = {value}: expected a {'non-negative' if allow_zero else 'positive'} finite value"
        )
    return float(value)


def check_orifice_coefficients(discharge_coefficient: float, laminar_pressure_ratio: float) -> None:
    r"""Validate :math:`0 < \alpha \le 1` and :math:`0 < \pi_{lam} < 1`.

    A discharge coefficient above 1 is not physical: the jet's vena contracta is never wider than the
    opening. The laminar ratio is checked here against the smallest admissible critical ratio,
    :math:`\inf_{\kappa > 1}\pi^*(\kappa) = 0` (:math:`\pi^*` falls from :math:`e^{-1/2}` at
    :math:`\kappa \to 1` towards 0); against :math:`\pi^*(\kappa)` of the model's gas where the
    network is built (:meth:`Valve.check_gas`).
    """
    check_value("discharge_coefficient", discharge_coefficient)
    if discharge_coefficient > 1.0:
        raise ValueError(
            f"valve discharge_coefficient = {discharge_coefficient}: expected a value in (0, 1]; a "
            "discharge coefficient above 1 is not physical (the jet's vena contracta is never wider "
            "than the opening)"
        )
    if not (np.isfinite(laminar_pressure_ratio) and 0.0 < laminar_pressure_ratio < 1.0):
        raise ValueError(
            f"valve laminar_pressure_ratio = {laminar_pressure_ratio}: expected a ratio between the "
            "critical ratio of the gas and 1"
        )


# -- the registry ---------------------------------------------------------------------------------

#: Registry: configuration ``kind`` -> valve class (:func:`register_valve_kind`).
VALVE_KINDS: dict[str, type[Valve]] = {}


def register_valve_kind(cls: type[Valve], replace: bool = False) -> type[Valve]:
    """Register a valve kind under ``cls.kind`` (usable as a class decorator); returns ``cls``.

    A name another class holds is refused unless ``replace``.

    Checks what the configuration and the kernels need: a dataclass subclass of :class:`Valve`, a
    kernel law ``code`` of :data:`KERNEL_LAWS`, and a unit in ``units`` for every field but ``between``.

    Parameters
    ----------
    replace : bool
        Whether ``cls`` may take a valve kind name that another class holds in :data:`VALVE_KINDS`
        (default False: a ValueError naming the holder).

    Returns
    -------
    type of Valve
        ``cls`` itself, now in :data:`VALVE_KINDS` (a configuration's ``[[valve]] kind`` can name it), so that
        the function works as a class decorator.

    Examples
    --------
    >>> import math
    >>> from dataclasses import dataclass
    >>> from typing import ClassVar
    >>> @dataclass(frozen=True)
    ... class RoundOrifice(Valve):
    ...     diameter: float = 0.0
    ...     code: ClassVar[int] = ORIFICE
    ...     kind: ClassVar[str] = "round_orifice_doc"
    ...     units: ClassVar[dict] = {"diameter": "m"}
    ...     def parameters(self):
    ...         return law_parameters(area=math.pi * self.diameter ** 2 / 4)
    >>> register_valve_kind(RoundOrifice) is RoundOrifice
    True
    >>> unregister_valve_kind("round_orifice_doc")
    """
    check_kind(cls, Valve, "valve", skip=("between",))
    if cls.code not in KERNEL_LAWS:
        raise TypeError(
            f"valve kind {cls.kind!r}: code = {cls.code!r}; expected a kernel law, one of "
            f"{', '.join(f'{c} ({n})' for c, n in KERNEL_LAWS.items())}"
        )
    add_kind(VALVE_KINDS, cls, "valve", replace)
    return cls


def unregister_valve_kind(kind: str) -> None:
    """Remove a kind registered with :func:`register_valve_kind` (tests and plug-ins that clean up)."""
    VALVE_KINDS.pop(kind, None)


for _cls in (OrificeValve, LinearValve, PressureLimitingValve):
    register_valve_kind(_cls)


@compiled(inline="always")
def _orifice_partials(p_up, t_up, p_down, area, alpha, kappa, gas_constant, pi_lam, pic, psi_lam):
    """Orifice flow from upstream to downstream and its partials (dm/dp_u, dm/dT_u, dm/dp_d)."""
    if area <= 0.0 or p_up <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    pi = p_down / p_up
    s = alpha * area * math.sqrt(2.0 / (gas_constant * t_up))
    if pi >= pi_lam:
        g = s * psi_lam / (1.0 - pi_lam)
        md = g * (p_up - p_down)
        return md, g, -0.5 * md / t_up, -g
    psi = psi_given_critical(pi, kappa, pic)
    md = s * p_up * psi
    if pi <= pic:
        return md, s * psi, -0.5 * md / t_up, 0.0
    a = pi ** (1.0 / kappa)
    dpsi = kappa / (kappa - 1.0) * ((2.0 / kappa) * a * a / pi - ((kappa + 1.0) / kappa) * a) / (2.0 * psi)
    return md, s * (psi - pi * dpsi), -0.5 * md / t_up, s * dpsi


@compiled(inline="always")
def valve_mass_flow_partials(
    code,
    area,
    alpha,
    pi_lam,
    conductance,
    opening_pressure,
    area_resilience,
    max_area,
    leak_area,
    p_i,
    t_i,
    p_j,
    t_j,
    kappa,
    gas_constant,
    pic,
    psi_lam,
):
    r""":func:`valve_mass_flow_fast` and its partial derivatives, for the analytic Jacobian of the kernels.

    Returns
    -------
    (mdot, d mdot/d p_i, d mdot/d T_i, d mdot/d p_j, d mdot/d T_j)
        [kg/s], [kg/(s Pa)], [kg/(s K)], [kg/(s Pa)], [kg/(s K)]. Subsonic:
        :math:`\partial\dot m/\partial p_u = S(\psi - \pi\psi')`, :math:`\partial\dot m/\partial p_d = S\psi'`
        with :math:`S = \alpha A_b\sqrt{2/(R T_u)}`; choked: :math:`\psi' = 0`; laminar: linear in
        :math:`p_u - p_d`; always :math:`\partial\dot m/\partial T_u = -\dot m/(2T_u)`. A pressure-limiting
        valve adds :math:`(\dot m/A_b)\,s` where its opening grows with the pressure difference.
    """
    if code == LINEAR:
        return conductance * (p_i - p_j), conductance, 0.0, -conductance, 0.0
    forward = p_i >= p_j
    if forward:
        pu, tu, pd = p_i, t_i, p_j
    else:
        pu, tu, pd = p_j, t_j, p_i
    dadp = 0.0
    if code == PRESSURE_LIMITING:
        opening = area_resilience * (pu - pd - opening_pressure)
        area = leak_area + min(max_area, max(0.0, opening))
        if 0.0 < opening < max_area:
            dadp = area_resilience
    md, d_pu, d_tu, d_pd = _orifice_partials(pu, tu, pd, area, alpha, kappa, gas_constant, pi_lam, pic, psi_lam)
    if dadp != 0.0:
        per_area = _orifice(pu, tu, pd, 1.0, alpha, kappa, gas_constant, pi_lam, pic, psi_lam)
        d_pu += per_area * dadp
        d_pd -= per_area * dadp
    if forward:
        return md, d_pu, d_tu, d_pd, 0.0
    return -md, -d_pd, 0.0, -d_pu, -d_tu
