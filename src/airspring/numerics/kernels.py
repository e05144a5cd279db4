r"""Compiled right-hand side, force and outputs of an LFD network (MODEL.md, eqs. (7)-(17)).

The model is packed once into :class:`KernelParams` (plain arrays, SI) so that the compiled
functions below never touch Python objects. The gas right-hand side :func:`gas_rhs` takes the
compression ``z`` and its rate ``zdot`` as inputs (it does not know where they come from),
so the same kernel serves a prescribed displacement (:func:`system_rhs`) and a
force-coupled system whose mechanics provides ``z`` and ``zdot``.

State vector of the prescribed-displacement system (:func:`layout`)::

    y = [m_1..m_n,  U_1..U_n,  q_1..q_nq,  W_pV, Q_in, W_gas, W_el]

``m_i`` mass [kg], ``U_i = m_i c_v T_i`` internal energy [J], ``q_k`` Maxwell branch forces [N];
the last four are quadratures [J]: work done on the gas by the volume change
:math:`\int \sum_i p_i A_i \dot z\,dt`, heat into the gas :math:`\int \sum_i \dot Q_i\,dt`, and
the mechanical work of the gas force and of the bellows elements, :math:`\int F\,\dot z\,dt`.
With (m, U) as states the total mass and :math:`U - W_{pV} - Q_{in}` are linear invariants:
the integrator conserves them to round-off.

Jenkins elements (Coulomb, Masing) are not ODE states: their history ``hist = [f_1..f_nj, z_0]``
(forces at the compression ``z_0`` where the current step began) is updated exactly at the
end of every accepted step, :math:`f \leftarrow \mathrm{clip}(f + k\,\Delta z, \pm F_s)`, so the
right-hand side stays continuous and the integrator never stalls on a stick-slip switch.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..physics.elements import jenkins_force
from ..physics.gas import pressure_from_energy, temperature_from_energy
from ..physics.geometry import table_integral, table_value
from ..physics.heat import wall_heat_flow
from ..physics.valves import N_VALVE_PARAMETERS, ORIFICE, valve_mass_flow

HARMONIC, SAMPLED = 0, 1
#: number of quadrature states at the end of the state vector
N_QUADRATURES = 4
#: fixed output columns before the per-chamber pressures and temperatures
OUTPUT_FIXED = ("z", "zdot", "force", "force_gas", "force_elements")


class KernelParams(NamedTuple):
    """The packed model (all SI). Built by :func:`pack`; read only by compiled code."""

    n: int
    nq: int
    nj: int
    gas: np.ndarray      # kappa, R, p_a, T_a, h
    v0: np.ndarray       # (n,) volumes at z = 0 [m^3]
    aw: np.ndarray       # (n,) wall areas [m^2]
    dz: np.ndarray       # (n, K) displacement-area knots [m]
    da: np.ndarray       # (n, K) displacement areas [m^2]
    dc: np.ndarray       # (n, K) cumulative integrals [m^3]
    dn: np.ndarray       # (n,) knot counts
    bz: np.ndarray       # (n, K) bearing-area knots [m]
    ba: np.ndarray       # (n, K) bearing areas [m^2]
    bn: np.ndarray       # (n,) knot counts
    vcode: np.ndarray    # (m,) valve kind codes
    vi: np.ndarray       # (m,) first chamber
    vj: np.ndarray       # (m,) second chamber
    vpar: np.ndarray     # (m, 8) parameters (physics.valves.PARAMETER_LAYOUT)
    vst: np.ndarray      # (m, S) schedule times [s]
    vsa: np.ndarray      # (m, S) schedule areas [m^2]
    vsn: np.ndarray      # (m,) schedule lengths (0: constant area)
    k_lin: float         # linear bellows stiffness [N/m]
    jk: np.ndarray       # (nj,) Jenkins stiffness [N/m]
    jf: np.ndarray       # (nj,) Jenkins slip force [N]
    mc: np.ndarray       # (nq,) Maxwell stiffness [N/m]
    mt: np.ndarray       # (nq,) Maxwell relaxation time [s]
    xkind: int           # HARMONIC or SAMPLED
    xpar: np.ndarray     # amplitude [m], frequency [Hz], offset [m], phase [rad]
    xt: np.ndarray       # sampled excitation: times [s]
    xz: np.ndarray       # sampled excitation: compression [m]


def layout(n: int, nq: int) -> dict:
    """Index ranges of the state vector of :func:`system_rhs`."""
    q0 = 2 * n + nq
    return {"mass": slice(0, n), "energy": slice(n, 2 * n), "maxwell": slice(2 * n, q0),
            "n_dynamic": q0, "w_pv": q0, "q_in": q0 + 1, "w_gas": q0 + 2, "w_elements": q0 + 3,
            "size": q0 + N_QUADRATURES}


def _tables(areas, width):
    z = np.zeros((len(areas), width))
    a = np.zeros((len(areas), width))
    c = np.zeros((len(areas), width))
    n = np.zeros(len(areas), dtype=np.int64)
    for i, t in enumerate(areas):
        k = len(t.z)
        z[i, :k], a[i, :k], c[i, :k], n[i] = t.z, t.value, t.cumulative, k
    return z, a, c, n


def pack(model, excitation) -> KernelParams:
    """Pack an :class:`~airspring.model.LFD` and an excitation into :class:`KernelParams`.

    ``excitation`` is an object with ``kernel_arrays()`` returning ``(kind, xpar, xt, xz)``
    (see :mod:`airspring.excitation`), or None for a force-coupled use (z supplied by the caller).
    """
    ch = model.chambers
    width = max(max(len(c.displacement_area.z), len(c.bearing_area.z)) for c in ch)
    dz, da, dc, dn = _tables([c.displacement_area for c in ch], width)
    bz, ba, _, bn = _tables([c.bearing_area for c in ch], width)
    m = len(model.valves)
    sched = [v.area_schedule() for v in model.valves]
    swidth = max([1] + [len(s[0]) for s in sched if s is not None])
    vst = np.zeros((m, swidth))
    vsa = np.zeros((m, swidth))
    vsn = np.zeros(m, dtype=np.int64)
    for k, s in enumerate(sched):
        if s is not None:
            vst[k, :len(s[0])], vsa[k, :len(s[0])], vsn[k] = s[0], s[1], len(s[0])
    vpar = np.array([v.parameters() for v in model.valves]).reshape(m, N_VALVE_PARAMETERS)
    prim = model.primitives
    jk = np.array([j[0] for j in prim.jenkins], dtype=float)
    jf = np.array([j[1] for j in prim.jenkins], dtype=float)
    mc = np.array([q[0] for q in prim.maxwell], dtype=float)
    mt = np.array([q[1] for q in prim.maxwell], dtype=float)
    if excitation is None:
        xkind, xpar, xt, xz = HARMONIC, np.zeros(4), np.zeros(1), np.zeros(1)
    else:
        xkind, xpar, xt, xz = excitation.kernel_arrays()
    g = model.gas
    return KernelParams(
        n=len(ch), nq=len(mc), nj=len(jk),
        gas=np.array([g.kappa, g.gas_constant, model.ambient_pressure, model.ambient_temperature,
                      model.heat_transfer_coefficient]),
        v0=np.array([c.volume for c in ch]), aw=np.array([c.wall_area for c in ch]),
        dz=dz, da=da, dc=dc, dn=dn, bz=bz, ba=ba, bn=bn,
        vcode=np.array([v.code for v in model.valves], dtype=np.int64),
        vi=np.array([v.between[0] for v in model.valves], dtype=np.int64),
        vj=np.array([v.between[1] for v in model.valves], dtype=np.int64),
        vpar=vpar, vst=vst, vsa=vsa, vsn=vsn,
        k_lin=float(prim.stiffness), jk=jk, jf=jf, mc=mc, mt=mt,
        xkind=int(xkind), xpar=np.asarray(xpar, float), xt=np.asarray(xt, float), xz=np.asarray(xz, float))


@njit(cache=True)
def excitation(t, P):
    """Prescribed compression ``z`` [m] and rate ``zdot`` [m/s] at time ``t`` [s]."""
    if P.xkind == HARMONIC:
        w = 2.0 * math.pi * P.xpar[1]
        ph = w * t + P.xpar[3]
        return P.xpar[2] + P.xpar[0] * math.sin(ph), P.xpar[0] * w * math.cos(ph)
    n = len(P.xt)
    if t <= P.xt[0]:
        return P.xz[0], 0.0
    if t >= P.xt[n - 1]:
        return P.xz[n - 1], 0.0
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if P.xt[mid] <= t:
            lo = mid
        else:
            hi = mid
    s = (P.xz[hi] - P.xz[lo]) / (P.xt[hi] - P.xt[lo])
    return P.xz[lo] + s * (t - P.xt[lo]), s


@njit(cache=True)
def chamber_volume(P, i, z):
    r""":math:`V_i(z) = V_{i0} - \int_0^z A_i\,d\zeta` [m^3]."""
    return P.v0[i] - table_integral(P.dz, P.da, P.dc, i, P.dn[i], z)


@njit(cache=True)
def gas_rhs(t, y, z, zdot, P, dydt):
    r"""Mass and energy balance of every chamber (eqs. (7)-(13)) for given ``z`` [m], ``zdot`` [m/s].

    Writes :math:`\dot m_i`, :math:`\dot U_i` into ``dydt[0:2n]`` and the rates of the
    quadratures :math:`W_{pV}`, :math:`Q_{in}` into ``dydt[2n+nq]``, ``dydt[2n+nq+1]``:

    .. math::
        \dot m_i = \sum_{in} \dot m - \sum_{out} \dot m, \qquad
        \dot U_i = p_i A_i \dot z + c_p\Big(\sum_{in}\dot m\,T_{up} - \sum_{out}\dot m\,T_i\Big) + h A_{W,i}(T_a - T_i)

    (:math:`-p_i\,dV_i/dt = p_i A_i \dot z`). Flow through a valve carries the enthalpy of the
    chamber at the higher pressure (eq. (11)). Pressures and temperatures of the chambers are
    left in ``dydt``-independent scratch: the function returns the gas force
    :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)).
    """
    # Array fields are read into locals once: attribute access on the parameter tuple inside
    # loops costs far more in numba than the arithmetic.
    n = P.n
    gas, v0, aw = P.gas, P.v0, P.aw
    dz, da, dc, dn, bz, ba, bn = P.dz, P.da, P.dc, P.dn, P.bz, P.ba, P.bn
    vcode, vi, vj, vp, vst, vsa, vsn = P.vcode, P.vi, P.vj, P.vpar, P.vst, P.vsa, P.vsn
    kappa, R, pa, ta, h = gas[0], gas[1], gas[2], gas[3], gas[4]
    cv = R / (kappa - 1.0)
    cp = kappa * cv
    wpv = 0.0
    qin = 0.0
    force = 0.0
    for i in range(n):
        V = v0[i] - table_integral(dz, da, dc, i, dn[i], z)
        p = pressure_from_energy(y[n + i], V, kappa)
        T = temperature_from_energy(y[n + i], y[i], cv)
        A = table_value(dz, da, i, dn[i], z)
        dydt[i] = 0.0
        work = p * A * zdot
        q = wall_heat_flow(h, aw[i], ta, T)
        dydt[n + i] = work + q
        wpv += work
        qin += q
        force += (p - pa) * table_value(bz, ba, i, bn[i], z)
    for k in range(len(vcode)):
        i, j = vi[k], vj[k]
        pi_ = pressure_from_energy(y[n + i], v0[i] - table_integral(dz, da, dc, i, dn[i], z), kappa)
        pj = pressure_from_energy(y[n + j], v0[j] - table_integral(dz, da, dc, j, dn[j], z), kappa)
        ti = temperature_from_energy(y[n + i], y[i], cv)
        tj = temperature_from_energy(y[n + j], y[j], cv)
        area = vp[k, 0]
        if vcode[k] == ORIFICE and vsn[k] > 0:
            area = table_value(vst, vsa, k, vsn[k], t)
        md = valve_mass_flow(vcode[k], area, vp[k, 1], vp[k, 2], vp[k, 3], vp[k, 4], vp[k, 5], vp[k, 6],
                             vp[k, 7], pi_, ti, pj, tj, kappa, R)
        tup = ti if md >= 0.0 else tj
        dydt[i] -= md
        dydt[j] += md
        dydt[n + i] -= md * cp * tup
        dydt[n + j] += md * cp * tup
    iq = 2 * n + P.nq
    dydt[iq] = wpv
    dydt[iq + 1] = qin
    return force


@njit(cache=True)
def gas_force(y, z, P):
    r"""Gas force :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)); positive pushes back."""
    n = P.n
    gas, v0, dz, da, dc, dn, bz, ba, bn = P.gas, P.v0, P.dz, P.da, P.dc, P.dn, P.bz, P.ba, P.bn
    kappa, pa = gas[0], gas[2]
    f = 0.0
    for i in range(n):
        p = pressure_from_energy(y[n + i], v0[i] - table_integral(dz, da, dc, i, dn[i], z), kappa)
        f += (p - pa) * table_value(bz, ba, i, bn[i], z)
    return f


@njit(cache=True)
def element_force(y, z, P, hist):
    """Force of the bellows elements [N]: linear spring, Jenkins elements (from ``hist``), Maxwell branches."""
    f = P.k_lin * z
    nj, jk, jf = P.nj, P.jk, P.jf
    z0 = hist[nj]
    for k in range(nj):
        f += jenkins_force(hist[k], z0, z, jk[k], jf[k])
    q0 = 2 * P.n
    for k in range(P.nq):
        f += y[q0 + k]
    return f


@njit(cache=True)
def system_rhs(t, y, P, hist, dydt):
    """Right-hand side of the prescribed-displacement system (state layout in the module docstring)."""
    z, zdot = excitation(t, P)
    fg = gas_rhs(t, y, z, zdot, P, dydt)
    q0 = 2 * P.n
    mc, mt = P.mc, P.mt
    for k in range(P.nq):
        dydt[q0 + k] = mc[k] * zdot - y[q0 + k] / mt[k]
    iq = q0 + P.nq
    dydt[iq + 2] = fg * zdot
    dydt[iq + 3] = element_force(y, z, P, hist) * zdot


@njit(cache=True)
def system_accept(t, y, P, hist):
    """After an accepted step ending at ``t``: exact update of the Jenkins histories."""
    z, _ = excitation(t, P)
    nj, jk, jf = P.nj, P.jk, P.jf
    z0 = hist[nj]
    for k in range(nj):
        hist[k] = jenkins_force(hist[k], z0, z, jk[k], jf[k])
    hist[nj] = z


def n_outputs(n: int) -> int:
    return len(OUTPUT_FIXED) + 2 * n


@njit(cache=True)
def system_output(t, y, P, hist, row):
    """Output row: z [m], zdot [m/s], F, F_gas, F_elements [N], p_1..p_n [Pa], T_1..T_n [K]."""
    z, zdot = excitation(t, P)
    fg = gas_force(y, z, P)
    fe = element_force(y, z, P, hist)
    row[0], row[1], row[2], row[3], row[4] = z, zdot, fg + fe, fg, fe
    n = P.n
    kappa, R = P.gas[0], P.gas[1]
    cv = R / (kappa - 1.0)
    for i in range(n):
        row[5 + i] = pressure_from_energy(y[n + i], chamber_volume(P, i, z), kappa)
        row[5 + n + i] = temperature_from_energy(y[n + i], y[i], cv)
