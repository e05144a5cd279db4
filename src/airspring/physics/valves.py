r"""Valves: the stateless connectors between two chambers (MODEL.md "Valve flow"; paper eqs. (14)-(16), (22), (23)).

Sign convention: :func:`valve_mass_flow` returns the mass flow [kg/s] from the valve's
first chamber ``i`` to its second chamber ``j``; it is positive when ``p_i > p_j``. The
flow carries the specific enthalpy :math:`c_p T_{up}` of the upstream chamber (eq. (11)).

Every valve kind is a dataclass registered in :data:`VALVE_KINDS` under its configuration
name; the compiled kernel dispatches on the integer :attr:`code` of the kind.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
import math
from typing import ClassVar

import numpy as np
from .._jit import compiled

from .gas import critical_pressure_ratio

#: Layout of the per-valve parameter vector the kernels read.
PARAMETER_LAYOUT = ("area", "discharge_coefficient", "laminar_pressure_ratio", "conductance",
                    "opening_pressure", "area_resilience", "max_area", "leak_area")
N_VALVE_PARAMETERS = len(PARAMETER_LAYOUT)

ORIFICE, LINEAR, PRESSURE_LIMITING = 0, 1, 2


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
    a = pi ** (1.0 / kappa)                      # pi^(2/k) = a^2, pi^((k+1)/k) = pi a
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
    :math:`\Delta p = 0` and is continuous at :math:`\pi_{lam}` (MODEL.md).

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
    return _orifice(p_up, t_up, p_down, area, alpha, kappa, gas_constant, pi_lam, pic, psi_given_critical(pi_lam, kappa, pic))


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
def valve_mass_flow(code, area, alpha, pi_lam, conductance, opening_pressure, area_resilience, max_area,
                    leak_area, p_i, t_i, p_j, t_j, kappa, gas_constant):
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
    return valve_mass_flow_fast(code, area, alpha, pi_lam, conductance, opening_pressure, area_resilience,
                                max_area, leak_area, p_i, t_i, p_j, t_j, kappa, gas_constant, pic,
                                psi_given_critical(pi_lam, kappa, pic))


@compiled(inline="always")
def valve_mass_flow_fast(code, area, alpha, pi_lam, conductance, opening_pressure, area_resilience, max_area,
                         leak_area, p_i, t_i, p_j, t_j, kappa, gas_constant, pic, psi_lam):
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


@dataclass(frozen=True)
class Valve(ABC):
    """Base of the valve kinds: a connector between chambers ``between[0]`` and ``between[1]``.

    ``between`` holds chamber indices once the network is built (names in the configuration).
    """

    between: tuple
    code: ClassVar[int]
    kind: ClassVar[str]

    @abstractmethod
    def parameters(self) -> np.ndarray:
        """The kernel parameter vector (:data:`PARAMETER_LAYOUT`), SI."""

    def area_schedule(self):
        """``(t [s], area [m^2])`` table of a continuously variable valve, or None."""
        return None


@dataclass(frozen=True)
class OrificeValve(Valve):
    r"""Isentropic orifice (eq. (14)) with choked, subsonic and laminar flow.

    Parameters
    ----------
    area : float
        Valve area :math:`A_b` [m^2].
    discharge_coefficient : float
        :math:`\alpha` [-], default 1.
    laminar_pressure_ratio : float
        :math:`\pi_{lam}` [-], default 0.999.
    schedule : tuple of ndarray, optional
        Continuously variable valve (Figure 6b, eq. (22)): times [s] and areas [m^2],
        interpolated linearly, held beyond the ends. Replaces ``area`` when given.
    """

    area: float = 0.0
    discharge_coefficient: float = 1.0
    laminar_pressure_ratio: float = 0.999
    schedule: tuple | None = None
    code: ClassVar[int] = ORIFICE
    kind: ClassVar[str] = "orifice"

    def __post_init__(self):
        _positive("area", self.area, allow_zero=True)
        _positive("discharge_coefficient", self.discharge_coefficient)
        pic = (2.0 / 2.4) ** 3.5
        if not (pic < self.laminar_pressure_ratio < 1.0):
            raise ValueError(f"valve laminar_pressure_ratio = {self.laminar_pressure_ratio}: expected a ratio "
                             f"between the critical ratio ({pic:.3f}) and 1")

    def parameters(self):
        return np.array([self.area, self.discharge_coefficient, self.laminar_pressure_ratio,
                         0.0, 0.0, 0.0, 0.0, 0.0])

    def area_schedule(self):
        return self.schedule


@dataclass(frozen=True)
class LinearValve(Valve):
    r"""Laminar valve :math:`\dot m = G (p_i - p_j)`; with it the small-amplitude model is exactly linear.

    Parameters
    ----------
    conductance : float
        :math:`G` [kg/(s Pa)] = [m s].
    """

    conductance: float = 0.0
    code: ClassVar[int] = LINEAR
    kind: ClassVar[str] = "linear"

    def __post_init__(self):
        _positive("conductance", self.conductance, allow_zero=True)

    def parameters(self):
        return np.array([0.0, 1.0, 0.999, self.conductance, 0.0, 0.0, 0.0, 0.0])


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
    """

    opening_pressure: float = 0.0
    area_resilience: float = 0.0
    max_area: float = 0.0
    leak_area: float = 0.0
    discharge_coefficient: float = 1.0
    laminar_pressure_ratio: float = 0.999
    code: ClassVar[int] = PRESSURE_LIMITING
    kind: ClassVar[str] = "pressure_limiting"

    def __post_init__(self):
        for key in ("opening_pressure", "area_resilience", "max_area", "leak_area"):
            _positive(key, getattr(self, key), allow_zero=True)
        _positive("discharge_coefficient", self.discharge_coefficient)

    def parameters(self):
        return np.array([0.0, self.discharge_coefficient, self.laminar_pressure_ratio, 0.0,
                         self.opening_pressure, self.area_resilience, self.max_area, self.leak_area])


#: Registry: configuration ``kind`` -> valve class.
VALVE_KINDS: dict[str, type[Valve]] = {cls.kind: cls for cls in (OrificeValve, LinearValve, PressureLimitingValve)}


def _positive(key, value, allow_zero=False):
    ok = value >= 0 if allow_zero else value > 0
    if not (np.isfinite(value) and ok):
        raise ValueError(f"valve {key} = {value}: expected a {'non-negative' if allow_zero else 'positive'} value")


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
def valve_mass_flow_partials(code, area, alpha, pi_lam, conductance, opening_pressure, area_resilience, max_area,
                             leak_area, p_i, t_i, p_j, t_j, kappa, gas_constant, pic, psi_lam):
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
