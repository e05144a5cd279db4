r"""Compiled right-hand side, force and outputs of an LFD network (docs/model.md, sections 3-6; paper eqs. (7)-(17)).

The model is packed once into :class:`KernelParams`: one float array ``f`` and one integer
array ``i`` (SI values and a header of sizes and offsets). Compiled functions receive just
these two arrays, which keeps a call cheap (numba reference-counts every array argument).

The gas right-hand side :func:`gas_rhs` takes the compression ``z`` and its rate ``zdot`` as
inputs (it does not know where they come from), so the same kernel serves a prescribed
displacement (:func:`system_rhs`) and a force-coupled system whose mechanics provides them.

State vector (:func:`layout`)::

    y = [m_1..m_n,  U_1..U_n,  q_1..q_nq,  <mechanical states>,  W_pV, Q_in, W_gas, W_el,  <mechanical quadratures>]

The mechanics (:mod:`airspring.numerics.mechanics`: prescribed, mass on base, quarter car) gives
the compression from the excitation and its own states and moves by the LFD force; each declares
its states, float slots, scales, quadratures and outputs in its own module, and the layout,
:func:`pack` and the compiled dispatch on the mode are generated from those declarations.

``m_i`` mass [kg], ``U_i = m_i c_v T_i`` internal energy [J], ``q_k`` Maxwell branch forces [N];
the last four are quadratures [J]: work done on the gas by the volume change
:math:`\int \sum_i p_i A_i \dot z\,dt`, heat into the gas :math:`\int \sum_i \dot Q_i\,dt`, and
the mechanical work of the gas force and of the bellows elements, :math:`\int F\,\dot z\,dt`.
With (m, U) as states the total mass and :math:`U - W_{pV} - Q_{in}` are linear invariants:
the integrator conserves them to round-off.

Jenkins elements (Coulomb, Masing) are not ODE states: their history ``hist = [f_1..f_nj, z_0]``
(forces at the compression ``z_0`` where the current step began) is updated exactly at the
end of every accepted step, :math:`f \leftarrow \mathrm{clip}(f + k\,\Delta z, \pm F_s)`, so the
right-hand side stays continuous (Lipschitz) and the integrator never stalls on a stick-slip switch.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 3-6.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from .._jit import compiled

from ..physics.elements import jenkins_force, jenkins_stiffness
from ..physics.gas import pressure_from_energy, temperature_from_energy
from ..physics.geometry import table_integral, table_slope, table_value
from ..physics.heat import wall_heat_flow
from ..physics.gas import critical_pressure_ratio
from ..physics.valves import (LINEAR, N_VALVE_PARAMETERS, ORIFICE, PRESSURE_LIMITING, psi_given_critical,
                              valve_mass_flow_fast, valve_mass_flow_partials)
from . import mechanics as _mechanics
from .header import *  # noqa: F401,F403  (the header slots I_*, F_* and the excitation kernel)
from .header import (F_CLIN, F_FIXED, F_H, F_KAPPA, F_KLIN, F_PA, F_PIC, F_R, F_TA, HARMONIC, HEADER, I_IMECH,
                     I_IMQ, I_IQ, I_K, I_M, I_MODE, I_N, I_NDT, I_NJ, I_NQ, I_NX, I_OAW, I_OBA, I_OBN, I_OBZ, I_ODA,
                     I_ODC, I_ODN, I_ODTF, I_ODTV, I_ODZ, I_OJF, I_OJK, I_OMC, I_OMF, I_OMT, I_OV0, I_OVC, I_OVI,
                     I_OVJ, I_OVP, I_OVSA, I_OVSN, I_OVST, I_OXZ, I_S, I_XKIND, SAMPLED)
from .mechanics import _dispatch as mech

__all__ = ["KernelParams", "layout", "pack", "system_rhs", "system_jacobian", "system_output", "system_accept",
           "jacobian_signs", "fd_jacobian_columns", "system_derivatives", "system_switches", "switch_count", "mechanics_switches", "switch_floors", "N_SWITCHES", "n_outputs", "output_fields", "update_jenkins",
           "PRESCRIBED", "MASS_ON_BASE", "QUARTER_CAR", "N_QUADRATURES", "OUTPUT_FIXED", "HARMONIC", "SAMPLED"]

#: number of quadrature states of the LFD at the end of the state vector (the mechanics may add its own)
N_QUADRATURES = 4
#: fixed output columns before the per-chamber pressures and temperatures (then the mechanics' outputs)
OUTPUT_FIXED = ("z", "zdot", "force", "force_gas", "force_elements")
#: per valve: the parameters of physics.valves.PARAMETER_LAYOUT, then psi(pi_lam)
VALVE_BLOCK = N_VALVE_PARAMETERS + 1

#: How the compression is obtained (:mod:`airspring.numerics.mechanics`): prescribed by the excitation,
#: from a mass carried by the LFD whose base follows the excitation (``z = u - x``), or a quarter car
#: on a road (``z = z_eq + x_w - x_b``).
PRESCRIBED = _mechanics.prescribed.CODE
MASS_ON_BASE = _mechanics.mass_on_base.CODE
QUARTER_CAR = _mechanics.quarter_car.CODE
#: number of mechanical states per mode
MECHANICAL_STATES = {code: s.n_states for code, s in _mechanics.MECHANICS.items()}


class KernelParams(NamedTuple):
    """The packed model (all SI): float array ``f`` and integer array ``i``; built by :func:`pack`."""

    f: np.ndarray
    i: np.ndarray

    @property
    def n(self) -> int:
        return int(self.i[I_N])

    @property
    def nq(self) -> int:
        return int(self.i[I_NQ])

    @property
    def nj(self) -> int:
        return int(self.i[I_NJ])

    @property
    def mode(self) -> int:
        return int(self.i[I_MODE])

    @property
    def mechanics(self):
        """The :class:`~airspring.numerics.mechanics.MechanicsSpec` of the mode."""
        return _mechanics.spec(self.mode)

    @property
    def layout(self) -> dict:
        """Index ranges of the state vector (:func:`layout`)."""
        return layout(self.n, self.nq, self.mode)

    @property
    def n_outputs(self) -> int:
        return n_outputs(self.n, self.mode)

    @property
    def heat_exchange(self) -> float:
        """:math:`h \\sum_i A_{W,i}` [W/K]."""
        o = self.i[I_OAW]
        return float(self.f[F_H] * self.f[o:o + self.n].sum())


def layout(n: int, nq: int, mode: int = PRESCRIBED) -> dict:
    """Index ranges of the state vector of :func:`system_rhs`.

    ``mass``, ``energy``, ``maxwell``, ``mechanics`` (slices), ``n_dynamic`` (the states the
    right-hand side depends on), the LFD quadratures ``w_pv``, ``q_in``, ``w_gas``, ``w_elements``,
    then one index per quadrature of the mechanics (by its name) and every mechanical state by its
    name (``mechanics.<name>``), and ``size``.
    """
    sp = _mechanics.spec(mode)
    m0 = 2 * n + nq
    q0 = m0 + sp.n_states
    out = {"mass": slice(0, n), "energy": slice(n, 2 * n), "maxwell": slice(2 * n, m0),
           "mechanics": slice(m0, q0), "n_dynamic": q0, "w_pv": q0, "q_in": q0 + 1, "w_gas": q0 + 2,
           "w_elements": q0 + 3}
    for k, (name, _) in enumerate(sp.states):
        out[f"mechanics.{name}"] = m0 + k
    for k, name in enumerate(sp.quadratures):
        out[name] = q0 + N_QUADRATURES + k
    out["size"] = q0 + N_QUADRATURES + len(sp.quadratures)
    return out


def _damper_table(tables):
    """One force-velocity table [m/s], [N] that is the sum of the given ones (all held beyond their ends).

    Held piecewise-linear interpolants summed are piecewise linear on the union of the knots and
    held beyond it, so the sum is exact.
    """
    if not tables:
        return np.zeros(0), np.zeros(0)
    v = np.unique(np.concatenate([np.asarray(t[0], float) for t in tables]))
    force = sum(np.interp(v, np.asarray(t[0], float), np.asarray(t[1], float)) for t in tables)
    return v, np.asarray(force, float)


def pack(model, excitation, mode: int = PRESCRIBED, **mechanics) -> KernelParams:
    """Pack an :class:`~airspring.model.LFD`, an excitation and the mechanics into :class:`KernelParams`.

    ``excitation`` has ``kernel_arrays()`` returning ``(kind, xpar, xt, xz)`` (see
    :mod:`airspring.excitation`): the compression itself (``mode=PRESCRIBED``), the base
    displacement under a carried mass (``mode=MASS_ON_BASE``, keywords ``mass`` [kg] and
    ``weight`` [N]) or the road height under a quarter car (``mode=QUARTER_CAR``, keywords
    ``body_mass``, ``wheel_mass``, ``tire_stiffness``, ``tire_damping``, ``gravity``,
    ``static_compression``). The keywords are the mechanics' ``FLOATS``
    (:mod:`airspring.numerics.mechanics`).
    """
    sp = _mechanics.spec(mode)
    mech_f = sp.parameters(**mechanics)
    ch = model.chambers
    n, m = len(ch), len(model.valves)
    K = max(max(len(c.displacement_area.z), len(c.bearing_area.z)) for c in ch)
    sched = [v.area_schedule() for v in model.valves]
    S = max([1] + [len(s[0]) for s in sched if s is not None])
    prim = model.primitives
    nj, nq = len(prim.jenkins), len(prim.maxwell)
    dv, dfo = _damper_table(getattr(prim, "damper_tables", ()))
    if excitation is None:
        xkind, xpar, xt, xz = HARMONIC, np.zeros(4), np.zeros(1), np.zeros(1)
    else:
        xkind, xpar, xt, xz = excitation.kernel_arrays()
    nx = len(xt)
    sizes = {"v0": n, "aw": n, "dz": n * K, "da": n * K, "dc": n * K, "bz": n * K, "ba": n * K,
             "vp": m * VALVE_BLOCK, "vst": m * S, "vsa": m * S, "jk": nj, "jf": nj, "mc": nq, "mt": nq,
             "xt": nx, "xz": len(xz), "mf": len(mech_f), "dtv": len(dv), "dtf": len(dv)}
    off, pos = {}, F_FIXED
    for key, size in sizes.items():
        off[key], pos = pos, pos + size
    f = np.zeros(pos)
    isizes = {"dn": n, "bn": n, "vc": m, "vi": m, "vj": m, "vsn": m}
    ioff, ipos = {}, HEADER
    for key, size in isizes.items():
        ioff[key], ipos = ipos, ipos + size
    i = np.zeros(ipos, dtype=np.int64)
    i[[I_N, I_M, I_NQ, I_NJ, I_K, I_S, I_XKIND, I_NX]] = [n, m, nq, nj, K, S, xkind, nx]
    i[I_OV0:I_OXZ + 1] = [off[k] for k in list(sizes)[:16]]
    i[I_ODN:I_OVSN + 1] = [ioff[k] for k in isizes]
    lay = layout(n, nq, mode)
    g = model.gas
    i[I_MODE], i[I_IMECH], i[I_IQ] = sp.code, lay["mechanics"].start, lay["w_pv"]
    i[I_OMF], i[I_IMQ] = off["mf"], lay["w_pv"] + N_QUADRATURES
    i[I_NDT], i[I_ODTV], i[I_ODTF] = len(dv), off["dtv"], off["dtf"]
    f[:F_FIXED] = [g.kappa, g.gas_constant, model.ambient_pressure, model.ambient_temperature,
                   model.heat_transfer_coefficient, prim.stiffness, getattr(prim, "damping", 0.0),
                   *np.asarray(xpar, float), critical_pressure_ratio(g.kappa)]
    f[off["mf"]:off["mf"] + len(mech_f)] = mech_f
    f[off["dtv"]:off["dtv"] + len(dv)] = dv
    f[off["dtf"]:off["dtf"] + len(dv)] = dfo
    f[off["v0"]:off["v0"] + n] = [c.volume for c in ch]
    f[off["aw"]:off["aw"] + n] = [c.wall_area for c in ch]
    for r, c in enumerate(ch):
        d, b = c.displacement_area, c.bearing_area
        f[off["dz"] + r * K: off["dz"] + r * K + len(d.z)] = d.z
        f[off["da"] + r * K: off["da"] + r * K + len(d.z)] = d.value
        f[off["dc"] + r * K: off["dc"] + r * K + len(d.z)] = d.cumulative
        f[off["bz"] + r * K: off["bz"] + r * K + len(b.z)] = b.z
        f[off["ba"] + r * K: off["ba"] + r * K + len(b.z)] = b.value
        i[ioff["dn"] + r], i[ioff["bn"] + r] = len(d.z), len(b.z)
    for k, v in enumerate(model.valves):
        par = v.parameters()
        o = off["vp"] + k * VALVE_BLOCK
        f[o:o + N_VALVE_PARAMETERS] = par
        f[o + N_VALVE_PARAMETERS] = psi_given_critical(par[2], g.kappa, critical_pressure_ratio(g.kappa))
        i[ioff["vc"] + k], i[ioff["vi"] + k], i[ioff["vj"] + k] = v.code, v.between[0], v.between[1]
        s = sched[k]
        if s is not None:
            f[off["vst"] + k * S: off["vst"] + k * S + len(s[0])] = s[0]
            f[off["vsa"] + k * S: off["vsa"] + k * S + len(s[0])] = s[1]
            i[ioff["vsn"] + k] = len(s[0])
    f[off["jk"]:off["jk"] + nj] = [j[0] for j in prim.jenkins]
    f[off["jf"]:off["jf"] + nj] = [j[1] for j in prim.jenkins]
    f[off["mc"]:off["mc"] + nq] = [q[0] for q in prim.maxwell]
    f[off["mt"]:off["mt"] + nq] = [q[1] for q in prim.maxwell]
    f[off["xt"]:off["xt"] + nx] = xt
    f[off["xz"]:off["xz"] + len(xz)] = xz
    return KernelParams(f, i)


@compiled(inline="always")
def chamber_volume(f, ip, r, z):
    r""":math:`V_r(z) = V_{r0} - \int_0^z A_r\,d\zeta` [m^3] of chamber ``r``."""
    K = ip[I_K]
    return f[ip[I_OV0] + r] - table_integral(f, ip[I_ODZ] + r * K, ip[I_ODA] + r * K, ip[I_ODC] + r * K,
                                             ip[ip[I_ODN] + r], z)


@compiled(inline="always")
def chamber_pressure(y, f, ip, r, z):
    """Pressure [Pa] of chamber ``r`` (ideal gas, :math:`p = (\\kappa-1)U/V`)."""
    return pressure_from_energy(y[ip[I_N] + r], chamber_volume(f, ip, r, z), f[F_KAPPA])


@compiled(inline="always")
def gas_rhs(t, y, z, zdot, f, ip, dydt):
    r"""Mass and energy balance of every chamber (eqs. (7)-(13)) for given ``z`` [m], ``zdot`` [m/s].

    Writes :math:`\dot m_i`, :math:`\dot U_i` into ``dydt[0:2n]`` and the rates of the
    quadratures :math:`W_{pV}`, :math:`Q_{in}` into ``dydt[2n+nq]``, ``dydt[2n+nq+1]``:

    .. math::
        \dot m_i = \sum_{in} \dot m - \sum_{out} \dot m, \qquad
        \dot U_i = p_i A_i \dot z + c_p\Big(\sum_{in}\dot m\,T_{up} - \sum_{out}\dot m\,T_i\Big) + h A_{W,i}(T_a - T_i)

    (:math:`-p_i\,dV_i/dt = p_i A_i \dot z`). Flow through a valve carries the enthalpy of the
    chamber at the higher pressure (eq. (11)). Returns the gas force
    :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)).
    """
    n, K = ip[I_N], ip[I_K]
    kappa, R, pa, ta, h = f[F_KAPPA], f[F_R], f[F_PA], f[F_TA], f[F_H]
    cv = R / (kappa - 1.0)
    cp = kappa * cv
    wpv = 0.0
    qin = 0.0
    force = 0.0
    for r in range(n):
        p = chamber_pressure(y, f, ip, r, z)
        T = temperature_from_energy(y[n + r], y[r], cv)
        A = table_value(f, ip[I_ODZ] + r * K, ip[I_ODA] + r * K, ip[ip[I_ODN] + r], z)
        dydt[r] = 0.0
        work = p * A * zdot
        q = wall_heat_flow(h, f[ip[I_OAW] + r], ta, T)
        dydt[n + r] = work + q
        wpv += work
        qin += q
        force += (p - pa) * table_value(f, ip[I_OBZ] + r * K, ip[I_OBA] + r * K, ip[ip[I_OBN] + r], z)
    S = ip[I_S]
    for k in range(ip[I_M]):
        a, b = ip[ip[I_OVI] + k], ip[ip[I_OVJ] + k]
        pa_ = chamber_pressure(y, f, ip, a, z)
        pb_ = chamber_pressure(y, f, ip, b, z)
        ta_ = temperature_from_energy(y[n + a], y[a], cv)
        tb_ = temperature_from_energy(y[n + b], y[b], cv)
        code = ip[ip[I_OVC] + k]
        o = ip[I_OVP] + k * VALVE_BLOCK
        area = f[o]
        ns = ip[ip[I_OVSN] + k]
        if code == ORIFICE and ns > 0:
            area = table_value(f, ip[I_OVST] + k * S, ip[I_OVSA] + k * S, ns, t)
        md = valve_mass_flow_fast(code, area, f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5], f[o + 6], f[o + 7],
                                  pa_, ta_, pb_, tb_, kappa, R, f[F_PIC], f[o + 8])
        tup = ta_ if md >= 0.0 else tb_
        dydt[a] -= md
        dydt[b] += md
        dydt[n + a] -= md * cp * tup
        dydt[n + b] += md * cp * tup
    iq = ip[I_IQ]
    dydt[iq] = wpv
    dydt[iq + 1] = qin
    return force


@compiled
def gas_jacobian(t, y, z, zdot, f, ip, jac, gz, gzd):
    r"""Analytic partials of :func:`gas_rhs` (and of the gas-force quadrature) by the masses, the energies, z and zdot.

    Fills the columns ``0..2n-1`` of ``jac`` (rows: masses, energies, quadratures ``W_pV``,
    ``Q_in``, ``W_gas``), with :math:`\partial p/\partial U = (\kappa-1)/V`,
    :math:`\partial T/\partial U = 1/(m c_v)`, :math:`\partial T/\partial m = -T/m` and the valve
    partials of :func:`~airspring.physics.valves.valve_mass_flow_partials`; and the same rows of
    ``gz`` and ``gzd`` with the partials by the compression and its rate (the rest of them is
    left as it is): :math:`\partial p/\partial z = pA/V` (:math:`dV/dz = -A`), the area tables'
    slopes (one-sided in the direction of :math:`\dot z`), the work :math:`pA\dot z` and the
    force's work :math:`F_{gas}\dot z`. Returns :math:`\partial F_{gas}/\partial z` [N/m].
    Checked against finite differences in ``tests/test_jacobian.py``.
    """
    n, K = ip[I_N], ip[I_K]
    kappa, R, h, pa = f[F_KAPPA], f[F_R], f[F_H], f[F_PA]
    cv = R / (kappa - 1.0)
    cp = kappa * cv
    iq = ip[I_IQ]
    s = 1.0 if zdot >= 0.0 else -1.0
    for c in range(2 * n):
        for r in range(jac.shape[0]):
            jac[r, c] = 0.0
    fz = 0.0
    force = 0.0
    wz = 0.0
    wzd = 0.0
    for r in range(n):
        V = chamber_volume(f, ip, r, z)
        m, U = y[r], y[n + r]
        T = temperature_from_energy(U, m, cv)
        pU = (kappa - 1.0) / V
        TU = 1.0 / (m * cv)
        Tm = -T / m
        A = table_value(f, ip[I_ODZ] + r * K, ip[I_ODA] + r * K, ip[ip[I_ODN] + r], z)
        AT = table_value(f, ip[I_OBZ] + r * K, ip[I_OBA] + r * K, ip[ip[I_OBN] + r], z)
        hA = h * f[ip[I_OAW] + r]
        jac[n + r, n + r] += pU * A * zdot - hA * TU
        jac[n + r, r] += -hA * Tm
        jac[iq, n + r] += pU * A * zdot
        jac[iq + 1, n + r] += -hA * TU
        jac[iq + 1, r] += -hA * Tm
        jac[iq + 2, n + r] += pU * AT * zdot
        p = pressure_from_energy(U, V, kappa)
        pz = p * A / V
        Az = table_slope(f, ip[I_ODZ] + r * K, ip[I_ODA] + r * K, ip[ip[I_ODN] + r], z, s)
        ATz = table_slope(f, ip[I_OBZ] + r * K, ip[I_OBA] + r * K, ip[ip[I_OBN] + r], z, s)
        gz[r] = 0.0
        gzd[r] = 0.0
        gz[n + r] = (pz * A + p * Az) * zdot
        gzd[n + r] = p * A
        wz += gz[n + r]
        wzd += p * A
        fz += pz * AT + (p - pa) * ATz
        force += (p - pa) * AT
    S = ip[I_S]
    for k in range(ip[I_M]):
        a, b = ip[ip[I_OVI] + k], ip[ip[I_OVJ] + k]
        ma, Ua, mb, Ub = y[a], y[n + a], y[b], y[n + b]
        Va, Vb = chamber_volume(f, ip, a, z), chamber_volume(f, ip, b, z)
        pUa = (kappa - 1.0) / Va
        pUb = (kappa - 1.0) / Vb
        pa_, pb_ = pressure_from_energy(Ua, Va, kappa), pressure_from_energy(Ub, Vb, kappa)
        ta_ = temperature_from_energy(Ua, ma, cv)
        tb_ = temperature_from_energy(Ub, mb, cv)
        code = ip[ip[I_OVC] + k]
        o = ip[I_OVP] + k * VALVE_BLOCK
        area = f[o]
        ns = ip[ip[I_OVSN] + k]
        if code == ORIFICE and ns > 0:
            area = table_value(f, ip[I_OVST] + k * S, ip[I_OVSA] + k * S, ns, t)
        md, d_pa, d_ta, d_pb, d_tb = valve_mass_flow_partials(
            code, area, f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5], f[o + 6], f[o + 7],
            pa_, ta_, pb_, tb_, kappa, R, f[F_PIC], f[o + 8])
        TUa, Tma = 1.0 / (ma * cv), -ta_ / ma
        TUb, Tmb = 1.0 / (mb * cv), -tb_ / mb
        # d mdot / d [m_a, U_a, m_b, U_b]
        g_ma, g_Ua = d_ta * Tma, d_pa * pUa + d_ta * TUa
        g_mb, g_Ub = d_tb * Tmb, d_pb * pUb + d_tb * TUb
        up_a = md >= 0.0
        tup = ta_ if up_a else tb_
        cols = (a, n + a, b, n + b)
        gs = (g_ma, g_Ua, g_mb, g_Ub)
        # d T_up / d [m_a, U_a, m_b, U_b]
        dts = (Tma, TUa, 0.0, 0.0) if up_a else (0.0, 0.0, Tmb, TUb)
        for q in range(4):
            c = cols[q]
            dm = gs[q]
            de = cp * (tup * dm + md * dts[q])
            jac[a, c] -= dm
            jac[b, c] += dm
            jac[n + a, c] -= de
            jac[n + b, c] += de
        # d mdot / dz through the pressures (the temperatures do not depend on z)
        Aa = table_value(f, ip[I_ODZ] + a * K, ip[I_ODA] + a * K, ip[ip[I_ODN] + a], z)
        Ab = table_value(f, ip[I_ODZ] + b * K, ip[I_ODA] + b * K, ip[ip[I_ODN] + b], z)
        dmz = d_pa * pa_ * Aa / Va + d_pb * pb_ * Ab / Vb
        gz[a] -= dmz
        gz[b] += dmz
        gz[n + a] -= cp * tup * dmz
        gz[n + b] += cp * tup * dmz
    gz[iq], gzd[iq] = wz, wzd
    gz[iq + 1], gzd[iq + 1] = 0.0, 0.0
    gz[iq + 2], gzd[iq + 2] = fz * zdot, force
    return fz


@compiled(inline="always")
def schedule_rate(t, y, z, f, ip, fx):
    r"""Adds to ``fx`` the explicit time rate of the valves that follow an area schedule.

    The orifice law is proportional to its area, :math:`\dot m = A(t)\,g(p, T)`, so
    :math:`\partial\dot m/\partial t = g\,dA/dt` (the schedule's slope, forward in time; :math:`g`
    the flow per unit area), carrying the enthalpy of the upstream chamber as in :func:`gas_rhs`.
    """
    n, S = ip[I_N], ip[I_S]
    kappa, R = f[F_KAPPA], f[F_R]
    cp = kappa * R / (kappa - 1.0)
    cv = R / (kappa - 1.0)
    for k in range(ip[I_M]):
        ns = ip[ip[I_OVSN] + k]
        code = ip[ip[I_OVC] + k]
        if code != ORIFICE or ns == 0:
            continue
        rate = table_slope(f, ip[I_OVST] + k * S, ip[I_OVSA] + k * S, ns, t, 1.0)
        if rate == 0.0:
            continue
        a, b = ip[ip[I_OVI] + k], ip[ip[I_OVJ] + k]
        pa_ = chamber_pressure(y, f, ip, a, z)
        pb_ = chamber_pressure(y, f, ip, b, z)
        ta_ = temperature_from_energy(y[n + a], y[a], cv)
        tb_ = temperature_from_energy(y[n + b], y[b], cv)
        o = ip[I_OVP] + k * VALVE_BLOCK
        g = valve_mass_flow_fast(code, 1.0, f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5], f[o + 6], f[o + 7],
                                 pa_, ta_, pb_, tb_, kappa, R, f[F_PIC], f[o + 8])
        dm = g * rate
        tup = ta_ if g >= 0.0 else tb_
        fx[a] -= dm
        fx[b] += dm
        fx[n + a] -= dm * cp * tup
        fx[n + b] += dm * cp * tup


@compiled(inline="always")
def elements_partials(y, z, zdot, f, ip, hist, gz, gzd):
    r"""Partials of the bellows elements by z and zdot: the Maxwell rows and ``W_el`` of ``gz``, ``gzd``.

    :math:`\dot q_k = c_k\dot z - q_k/\tau_k`, :math:`F_{el} = kz + c\dot z + F_d(\dot z) + \sum f_k + \sum q_k`
    with the Jenkins tangent stiffnesses (:func:`~airspring.physics.elements.jenkins_stiffness`,
    in the direction of :math:`\dot z`), and :math:`\dot W_{el} = F_{el}\dot z`. Returns
    :math:`(\partial F_{el}/\partial z, \partial F_{el}/\partial\dot z)` [N/m], [N s/m].
    """
    s = 1.0 if zdot >= 0.0 else -1.0
    fz, fzd = f[F_KLIN], f[F_CLIN]
    nd = ip[I_NDT]
    if nd > 0:
        fzd += table_slope(f, ip[I_ODTV], ip[I_ODTF], nd, zdot, 1.0)
    nj, ok, of = ip[I_NJ], ip[I_OJK], ip[I_OJF]
    z0 = hist[nj]
    for k in range(nj):
        fz += jenkins_stiffness(hist[k], z0, z, f[ok + k], f[of + k], s)
    q0 = 2 * ip[I_N]
    oc = ip[I_OMC]
    for k in range(ip[I_NQ]):
        gz[q0 + k] = 0.0
        gzd[q0 + k] = f[oc + k]
    iq = ip[I_IQ]
    fe = element_force(y, z, zdot, f, ip, hist)
    gz[iq + 3] = fz * zdot
    gzd[iq + 3] = fe + fzd * zdot
    return fz, fzd


@compiled(inline="always")
def gas_force(y, z, f, ip):
    r"""Gas force :math:`F_{gas} = \sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)); positive pushes back."""
    n, K = ip[I_N], ip[I_K]
    force = 0.0
    for r in range(n):
        p = chamber_pressure(y, f, ip, r, z)
        force += (p - f[F_PA]) * table_value(f, ip[I_OBZ] + r * K, ip[I_OBA] + r * K, ip[ip[I_OBN] + r], z)
    return force


@compiled(inline="always")
def element_force(y, z, zdot, f, ip, hist):
    r"""Force of the bellows elements [N]: linear spring and damper, damper table, Jenkins elements (from ``hist``), Maxwell branches.

    .. math:: F_{el} = k z + c\dot z + F_d(\dot z) + \sum_k f_k + \sum_k q_k
    """
    force = f[F_KLIN] * z + f[F_CLIN] * zdot
    nd = ip[I_NDT]
    if nd > 0:
        force += table_value(f, ip[I_ODTV], ip[I_ODTF], nd, zdot)
    nj, ok, of = ip[I_NJ], ip[I_OJK], ip[I_OJF]
    z0 = hist[nj]
    for k in range(nj):
        force += jenkins_force(hist[k], z0, z, f[ok + k], f[of + k])
    q0 = 2 * ip[I_N]
    for k in range(ip[I_NQ]):
        force += y[q0 + k]
    return force


@compiled(inline="always")
def elements_rhs(y, zdot, f, ip, dydt):
    r"""Maxwell branches :math:`\dot q_k = c_k \dot z - q_k/\tau_k` into ``dydt[2n:2n+nq]``."""
    q0 = 2 * ip[I_N]
    oc, ot = ip[I_OMC], ip[I_OMT]
    for k in range(ip[I_NQ]):
        dydt[q0 + k] = f[oc + k] * zdot - y[q0 + k] / f[ot + k]


@compiled(inline="always")
def compression(t, y, f, ip):
    """Compression ``z`` [m] and its rate [m/s] from the mechanics of the mode (:mod:`airspring.numerics.mechanics`)."""
    return mech.compression(t, y, f, ip)


@compiled
def system_rhs(t, y, P, hist, dydt):
    r"""Right-hand side of the system (state layout in the module docstring and :func:`layout`).

    The mechanics (:mod:`airspring.numerics.mechanics`) gives the compression and moves by the
    LFD force :math:`F = F_{gas} + F_{el}`; e.g. mass on base: :math:`\dot x = v`,
    :math:`M \dot v = F - W`.
    """
    f, ip = P.f, P.i
    z, zdot = mech.compression(t, y, f, ip)
    fg = gas_rhs(t, y, z, zdot, f, ip, dydt)
    elements_rhs(y, zdot, f, ip, dydt)
    fe = element_force(y, z, zdot, f, ip, hist)
    mech.rhs(t, y, z, zdot, fg + fe, f, ip, dydt)
    iq = ip[I_IQ]
    dydt[iq + 2] = fg * zdot
    dydt[iq + 3] = fe * zdot


@compiled(inline="always")
def update_jenkins(z, f, ip, hist):
    """Exact update of the Jenkins histories to the compression ``z`` [m] (end of an accepted step)."""
    nj, ok, of = ip[I_NJ], ip[I_OJK], ip[I_OJF]
    z0 = hist[nj]
    for k in range(nj):
        hist[k] = jenkins_force(hist[k], z0, z, f[ok + k], f[of + k])
    hist[nj] = z


@compiled
def jacobian_signs(t, y, P, signs):
    r"""Directions of the finite-difference perturbations for the Jacobian; returns the one of time.

    A Jenkins element that slips has no tangent stiffness in the direction of motion but its
    full stiffness against it; the Jacobian (and :math:`\partial f/\partial t`) must see the
    former. So every perturbation of a mechanical state is made in the direction that moves the
    compression the way it is moving (the mechanics' ``signs``; for the carried mass,
    ``z = u - x``, the position by ``-sign(zdot)`` and time by ``sign(udot zdot)``). Gas and
    Maxwell states do not enter a Jenkins force: ``+1``.
    """
    signs[:] = 1.0
    return mech.signs(t, y, P.f, P.i, signs)


@compiled
def fd_jacobian_columns(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs, c0, c1):
    """Forward-difference columns ``c0..c1-1`` of the Jacobian of :func:`system_rhs` (perturbation directions from :func:`jacobian_signs`)."""
    n = len(y)
    for j in range(c0, c1):
        d = signs[j] * 1.5e-8 * max(abs(y[j]), atol[j] / rtol)
        ytmp[:] = y
        ytmp[j] += d
        system_rhs(t, ytmp, P, hist, ftmp)
        for i in range(n):
            jac[i, j] = (ftmp[i] - f0[i]) / d
    return c1 - c0


@compiled(inline="always")
def _state_jacobian(t, y, P, hist, f0, jac, gz, gzd, atol, rtol, signs):
    r"""The columns of :func:`system_jacobian`; returns (right-hand sides used, dF/dz, dF/dzdot).

    Leaves :math:`\partial f/\partial z` and :math:`\partial f/\partial\dot z` of the LFD's rows in
    ``gz`` and ``gzd`` (zero elsewhere) unless the mechanics' columns are differenced (they are
    its work arrays then).
    """
    f, ip = P.f, P.i
    n, nq = ip[I_N], ip[I_NQ]
    z, zdot = mech.compression(t, y, f, ip)
    for r in range(len(y)):
        gz[r] = 0.0
        gzd[r] = 0.0
    fz = gas_jacobian(t, y, z, zdot, f, ip, jac, gz, gzd)
    ez, ezd = elements_partials(y, z, zdot, f, ip, hist, gz, gzd)
    fz += ez
    iq = ip[I_IQ]
    q0 = 2 * n
    for k in range(nq):
        c = q0 + k
        for r in range(jac.shape[0]):
            jac[r, c] = 0.0
        jac[c, c] = -1.0 / f[ip[I_OMT] + k]
        jac[iq + 3, c] = zdot
    im = ip[I_IMECH]
    if iq == im:      # no mechanical states
        return 0, fz, ezd
    kappa, K = f[F_KAPPA], ip[I_K]
    for r in range(n):
        AT = table_value(f, ip[I_OBZ] + r * K, ip[I_OBA] + r * K, ip[ip[I_OBN] + r], z)
        mech.force_partial(n + r, (kappa - 1.0) / chamber_volume(f, ip, r, z) * AT, f, ip, jac)
    for k in range(nq):
        mech.force_partial(q0 + k, 1.0, f, ip, jac)
    if not mech.analytic(ip):
        jacobian_signs(t, y, P, signs)
        return fd_jacobian_columns(t, y, P, hist, f0, jac, gz, gzd, atol, rtol, signs, im, iq), fz, ezd
    for c in range(im, iq):
        a, b = mech.compression_gradient(c - im, t, y, f, ip)
        for r in range(jac.shape[0]):
            jac[r, c] = a * gz[r] + b * gzd[r]
        mech.force_partial(c, a * fz + b * ezd, f, ip, jac)
    mech.own_jacobian(t, y, f, ip, jac)
    return 0, fz, ezd


@compiled
def system_jacobian(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs):
    r"""Jacobian of :func:`system_rhs` over the dynamic states; returns the right-hand-side evaluations it used.

    Analytic: the masses, energies and Maxwell branches (:func:`gas_jacobian`), including how the
    LFD force enters the mechanics (:math:`\partial F/\partial U_r = (\kappa-1)A_{T,r}/V_r`,
    :math:`\partial F/\partial q_k = 1`, through the mechanics' ``force_partial``), and the
    mechanical states by the chain rule: the LFD sees them only through :math:`z` and :math:`\dot z`,

    .. math:: \frac{\partial f}{\partial y_c} = \frac{\partial f}{\partial z}\frac{\partial z}{\partial y_c}
              + \frac{\partial f}{\partial\dot z}\frac{\partial\dot z}{\partial y_c} + (\text{the mechanics' own terms})

    (:func:`gas_jacobian`, :func:`elements_partials`; the mechanics' ``compression_gradient`` and
    ``own_jacobian``). A Jenkins element's tangent and a table's slope are taken in the direction
    :math:`\dot z` moves, as the forward differences of :func:`jacobian_signs` see them. A mechanics
    without ``compression_gradient`` gets direction-aware forward differences of its columns.
    ``ytmp``, ``ftmp``: work arrays.
    """
    nfev, _, _ = _state_jacobian(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs)
    return nfev


@compiled
def system_derivatives(t, y, P, hist, f0, jac, fx, ytmp, ftmp, atol, rtol, signs, dt, analytic):
    r""":func:`system_jacobian` into ``jac`` and :math:`\partial f/\partial t` into ``fx``; returns the right-hand sides used.

    :math:`\partial f/\partial t` is analytic where the mechanics gives ``compression_rate``:
    :math:`\partial f/\partial t = f_z\,\partial z/\partial t + f_{\dot z}\,\partial\dot z/\partial t`
    plus the valves' area schedules (:func:`schedule_rate`) and the mechanics' own terms
    (``own_time_partial``: the quarter car's tire, which the road enters), e.g.
    :math:`\partial z/\partial t = \dot u`, :math:`\partial\dot z/\partial t = \ddot u` on the rig.
    Else a forward difference over ``dt`` [s] (> 0; in the direction of :func:`jacobian_signs`)
    from ``f0 = f(t, y)``. ``analytic=False``: forward differences of every column and of time
    (the reference the analytic parts are tested against).
    """
    f, ip = P.f, P.i
    if analytic:
        nfev, fz, fzd = _state_jacobian(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs)
        if mech.analytic(ip):
            zt, zdt = mech.compression_rate(t, y, f, ip)
            for r in range(len(y)):
                fx[r] = zt * ytmp[r] + zdt * ftmp[r]
            z, _ = mech.compression(t, y, f, ip)
            schedule_rate(t, y, z, f, ip, fx)
            mech.own_time_partial(t, y, zt * fz + zdt * fzd, f, ip, fx)
            return nfev
    else:
        jacobian_signs(t, y, P, signs)
        nfev = fd_jacobian_columns(t, y, P, hist, f0, jac, ytmp, ftmp, atol, rtol, signs, 0, ip[I_IQ])
    d = jacobian_signs(t, y, P, signs) * dt
    system_rhs(t + d, y, P, hist, ftmp)
    for i in range(len(y)):
        fx[i] = (ftmp[i] - f0[i]) / d
    return nfev + 1


#: switching functions per valve (:func:`system_switches`): the flow reversal, the laminar boundary, the
#: opening and the full opening
N_SWITCHES = 4


@compiled(inline="always")
def mechanics_switches(ip):
    """Index of the first switching function of the mechanics in :func:`system_switches` (after the valves'
    :data:`N_SWITCHES` each): the compression's turning points, then one per Jenkins element."""
    return N_SWITCHES * ip[I_M]


@compiled(inline="always")
def switch_count(ip):
    """Number of switching functions of :func:`system_switches`: :data:`N_SWITCHES` per valve, and with
    Jenkins elements one per element and one for the turning points of the compression."""
    nj = ip[I_NJ]
    return mechanics_switches(ip) + (nj + 1 if nj > 0 else 0)


@compiled(inline="always")
def switch_floors(P, rtol, atol, floor):
    """Below these magnitudes at both ends of a step a sign change of :func:`system_switches` is noise
    (a motion that has died out, equal pressures at rest): ten times the relative tolerance, and for
    :math:`\\dot z` ten times the absolute tolerance of the mechanics' first velocity."""
    ip = P.i
    for k in range(len(floor)):
        floor[k] = 10.0 * rtol
    nj = ip[I_NJ]
    if nj > 0 and ip[I_IQ] != ip[I_IMECH]:
        floor[mechanics_switches(ip)] = 10.0 * atol[ip[I_IMECH] + 1]


@compiled(inline="always")
def system_switches(t, y, P, hist, g):
    r"""Switching functions into ``g`` (:func:`switch_count` of them): where one changes sign the
    right-hand side has a kink (its derivative jumps), and the integrator lands a step there.

    Per valve, with :math:`\pi = p_{min}/p_{max}` and :math:`\Delta p = p_{max} - p_{min}`:
    :math:`g_0 = (p_a - p_b)/p_{max}` (the flow reverses: the enthalpy it carries switches from one
    chamber's temperature to the other's), :math:`g_1 = \pi - \pi_{lam}` (the orifice law's laminar
    branch: its slope in :math:`\pi` is twice the orifice law's there), and for a pressure-limiting valve
    (eq. (23)) :math:`g_2 = (\Delta p - \Delta p_{open})/p_{max}` and
    :math:`g_3 = (\Delta p - \Delta p_{open} - A_{max}/s)/p_{max}` (where its area starts to grow and where
    it is fully open). The switches a law does not have give 1. All of these are relative: the
    integrator ignores a sign change within its noise (:func:`switch_floors`).

    With Jenkins elements (``hist``: their forces at the step's start): per element
    :math:`1 - |f_0 + k(z - z_0)|/F_s` (it starts to slip), and :math:`\dot z` [m/s] where the mechanics has
    states (the compression turns, and a slipping element sticks again; the exact update of the
    histories needs a monotone compression within a step: on the rig the turning points of the
    excitation are steps' stops already, so 1 there).
    """
    f, ip = P.f, P.i
    z, zdot = mech.compression(t, y, f, ip)
    for k in range(ip[I_M]):
        j = N_SWITCHES * k
        pa_ = chamber_pressure(y, f, ip, ip[ip[I_OVI] + k], z)
        pb_ = chamber_pressure(y, f, ip, ip[ip[I_OVJ] + k], z)
        hi, lo = (pa_, pb_) if pa_ >= pb_ else (pb_, pa_)
        pn = 1.0 / hi if hi > 0.0 else 1.0
        g[j] = (pa_ - pb_) * pn
        g[j + 1] = 1.0
        g[j + 2] = 1.0
        g[j + 3] = 1.0
        code = ip[ip[I_OVC] + k]
        if code == LINEAR:
            continue
        o = ip[I_OVP] + k * VALVE_BLOCK
        if hi > 0.0:
            g[j + 1] = lo / hi - f[o + 2]
        if code == PRESSURE_LIMITING:
            g[j + 2] = ((hi - lo) - f[o + 4]) * pn
            if f[o + 5] > 0.0:
                g[j + 3] = ((hi - lo) - f[o + 4] - f[o + 6] / f[o + 5]) * pn
    nj = ip[I_NJ]
    if nj > 0:
        j = mechanics_switches(ip)
        g[j] = zdot if ip[I_IQ] != ip[I_IMECH] else 1.0
        ok, of = ip[I_OJK], ip[I_OJF]
        z0 = hist[nj]
        for k in range(nj):
            g[j + 1 + k] = 1.0 - abs(hist[k] + f[ok + k] * (z - z0)) / f[of + k]


@compiled
def system_accept(t, y, P, hist):
    """After an accepted step ending at ``t``: exact update of the Jenkins histories."""
    z, _ = mech.compression(t, y, P.f, P.i)
    update_jenkins(z, P.f, P.i, hist)


def n_outputs(n: int, mode: int = PRESCRIBED) -> int:
    """Columns of a :func:`system_output` row: the fixed ones, p and T per chamber, the mechanics' outputs."""
    return len(OUTPUT_FIXED) + 2 * n + len(_mechanics.spec(mode).outputs)


def output_fields(out: np.ndarray, n: int, mode: int = PRESCRIBED) -> dict:
    """The columns of :func:`system_output` rows by name: z, force, force_gas, force_elements [SI],
    pressure and temperature (one column per chamber); zdot as well; then the outputs of the
    mechanics (e.g. ``body``, ``tire_force`` of the quarter car) under their names."""
    k = len(OUTPUT_FIXED)
    fields = {name: out[:, j] for j, name in enumerate(OUTPUT_FIXED)}
    fields["pressure"] = out[:, k:k + n]
    fields["temperature"] = out[:, k + n:k + 2 * n]
    for j, name in enumerate(_mechanics.spec(mode).outputs):
        fields[name] = out[:, k + 2 * n + j]
    return fields


@compiled
def system_output(t, y, P, hist, row):
    """Output row: z [m], zdot [m/s], F, F_gas, F_elements [N], p_1..p_n [Pa], T_1..T_n [K], then the mechanics' outputs."""
    f, ip = P.f, P.i
    z, zdot = mech.compression(t, y, f, ip)
    fg = gas_force(y, z, f, ip)
    fe = element_force(y, z, zdot, f, ip, hist)
    row[0], row[1], row[2], row[3], row[4] = z, zdot, fg + fe, fg, fe
    n = ip[I_N]
    cv = f[F_R] / (f[F_KAPPA] - 1.0)
    for r in range(n):
        row[5 + r] = chamber_pressure(y, f, ip, r, z)
        row[5 + n + r] = temperature_from_energy(y[n + r], y[r], cv)
    mech.output(t, y, z, zdot, fg + fe, f, ip, row, 5 + 2 * n)
