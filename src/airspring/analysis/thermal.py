r"""Thermal balance of a harmonically driven LFD and the physical validity of its results.

Over one period of a periodic state the internal energy of the gas returns to its value, so
the work done on the gas (its dissipation, :math:`W_{d,gas}`) leaves through the walls
(docs/model.md, section 3, chamber equations):

.. math:: W_{d,gas}\,f = \sum_i h A_{W,i} (\bar T_i - T_a) = H (\bar T_W - T_a)

with :math:`H = h \sum_i A_{W,i}` and :math:`\bar T_W` the wall-area weighted mean gas
temperature. The dissipation grows with the mean pressure and so with the temperature; when
it grows faster than the wall removes heat, the balance lies at thousands of kelvin or
nowhere (thermal runaway). :func:`thermal_balance` estimates it from a few cycles from rest
and says which case it is; :func:`check_validity` flags a result that cannot be physical.

References
----------
docs/model.md, sections 3 (chamber equations) and 8 (the periodic steady state, validity).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..excitation import Harmonic
from ..numerics.kernels import output_fields, pack
from ..numerics.solve import advance, rest_state, state_scales

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["MAX_TEMPERATURE", "ThermalBalance", "thermal_balance", "check_validity", "wd_roundoff", "TemperatureBound"]

#: default upper bound of a plausible mean gas temperature [K] (150 degC)
MAX_TEMPERATURE = 423.15
#: the second run from rest starts this much hotter (relative), for the slope of W_d over temperature
HEATED = 0.2
#: highest temperature searched for an equilibrium [K]; none below it is a thermal runaway
_T_SEARCH_MAX = 1e5
#: relative round-off of the period quadrature of W_d against 4 zhat |F|max (rtol 1e-8 integrations; 100x margin)
WD_ROUNDOFF = 1e-6
#: periodic state: the wall-weighted mean temperature may lie this far below T_a (relative) from sampling
_BELOW_AMBIENT = 1e-3

CASES = {
    "converging": "converging to a plausible periodic state",
    "implausible": "converging to an implausible temperature",
    "runaway": "running away (thermal runaway: no equilibrium of dissipation and wall heat transfer)",
}


@dataclass(frozen=True)
class ThermalBalance:
    r"""Estimated thermal balance of an operating point (SI: K, W, J).

    Attributes
    ----------
    case : {"converging", "implausible", "runaway"}
        An equilibrium below ``max_temperature``, one above it, or none.
    cycles : int
        Cycles integrated from rest.
    temperature, rise_per_cycle : float
        The wall-weighted mean gas temperature of the last cycle [K] and its change over that cycle
        [K].
    dissipated_power : float
        :math:`W_{d,gas} f` over that cycle [W].
    heat_removal : float
        :math:`H(\bar T_W - T_a)` over that cycle [W].
    exponent : float
        :math:`\alpha` of the fitted :math:`W_{d,gas} \propto \bar T_W^\alpha` [-].
    equilibrium_temperature : float
        The root of :math:`W_{d,gas}(T) f = H (T - T_a)` [K] (NaN for a runaway).
    settling_cycles : float
        The thermal time constant at the equilibrium, in cycles.
    max_temperature : float
        Largest plausible mean gas temperature [K].

    Examples
    --------
    >>> import airspring as asp
    >>> b = asp.thermal_balance(asp.load_config("examples/lfd_2chamber.toml"), 5e-3, 1.0)
    >>> b.case, b.plausible, bool(293.15 < b.equilibrium_temperature < b.max_temperature)   # [K]
    ('converging', True, True)
    """

    case: str
    cycles: int
    temperature: float
    rise_per_cycle: float
    dissipated_power: float
    heat_removal: float
    exponent: float
    equilibrium_temperature: float
    settling_cycles: float
    max_temperature: float

    @property
    def plausible(self) -> bool:
        return self.case == "converging"

    def text(self) -> str:
        """One line: the case with its numbers (K, K per cycle, W)."""
        s = (
            f"thermal balance after {self.cycles} cycles from rest: {CASES[self.case]}; mean gas temperature "
            f"{self.temperature:.4g} K rising {self.rise_per_cycle:.3g} K per cycle, dissipated "
            f"{self.dissipated_power:.4g} W against {self.heat_removal:.4g} W removed through the walls"
        )
        if self.case == "runaway":
            return s
        s += f"; estimated equilibrium {self.equilibrium_temperature:.4g} K"
        if self.case == "implausible":
            s += f" (above the bound {self.max_temperature:.4g} K)"
        return s + f", reached in about {self.settling_cycles:.3g} cycles"

    def summary(self) -> dict:
        return {
            "thermal_case": self.case,
            "thermal_temperature_k": self.temperature,
            "thermal_rise_k_per_cycle": self.rise_per_cycle,
            "thermal_dissipated_w": self.dissipated_power,
            "thermal_removed_w": self.heat_removal,
            "thermal_equilibrium_k": self.equilibrium_temperature,
            "thermal_settling_cycles": self.settling_cycles,
        }


def _cycles_from_rest(model, exc, cycles, samples, heated=1.0):
    """Per cycle from rest: wall-weighted mean gas temperature [K], W_d,gas [J] and heat into the gas [J].

    ``heated`` scales the initial temperature of the gas at rest (same masses).
    """
    P = pack(model, exc)
    lay, nd, opts, T = P.layout, P.layout["n_dynamic"], model.solver, exc.period
    atol = opts.atol * state_scales(model, P, exc.amplitude)
    y = rest_state(model, P)
    y[lay["energy"]] *= heated
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = exc.offset
    aw = np.array([c.wall_area for c in model.chambers])
    weights = aw / aw.sum() if aw.sum() > 0 else np.full(len(aw), 1.0 / len(aw))
    temps, work, heat = [], [], []
    for k in range(cycles):
        t0 = k * T
        y[nd:] = 0.0
        y, out, _ = advance(
            P,
            hist,
            y,
            t0,
            t0 + T,
            opts.rtol,
            atol,
            T / 50,
            T / 4,
            exc.stops(t0, t0 + T),
            t_out=t0 + np.arange(samples) * T / samples,
            max_steps=opts.max_steps,
            method=opts.method,
        )
        temps.append(float(output_fields(out, P.n)["temperature"].mean(axis=0) @ weights))
        work.append(float(y[lay["w_gas"]]))
        heat.append(float(y[lay["q_in"]]))
    return np.array(temps), np.array(work), np.array(heat)


def _exponent(t1, w1, t2, w2):
    r"""Exponent :math:`\alpha` of :math:`W \propto T^\alpha` through two (temperature, dissipation) points.

    Without positive dissipations, :math:`\alpha = 1`: at fixed mass the pressures, and with them
    the dissipation, scale with the temperature.
    """
    if w1 <= 0 or w2 <= 0 or abs(np.log(t2 / t1)) < 1e-6:
        return 1.0
    alpha = float(np.log(w2 / w1) / np.log(t2 / t1))
    return alpha if np.isfinite(alpha) else 1.0


def thermal_balance(
    model: LFD,
    amplitude: float,
    frequency: float,
    offset: float = 0.0,
    cycles: int = 4,
    samples: int = 64,
    max_temperature: float = MAX_TEMPERATURE,
) -> ThermalBalance:
    r"""Estimate where the balance of dissipation and wall heat transfer lies, from a few cycles from rest.

    The mean energy of the gas obeys :math:`m c_v\, d\bar T/dt = W_{d,gas}(\bar T) f - H(\bar T - T_a)`.
    The dissipation of the last cycle, extrapolated in temperature as
    :math:`W_{d,gas}(T) = W_N (T/T_N)^\alpha`, gives the equilibrium: the first root of the net
    power above or below the present temperature, where it falls through zero (stable). None up
    to 1e5 K is a thermal runaway. :math:`\alpha` comes from a second run from rest with the gas
    20 % hotter (same masses), whose last cycle sees the same start-up transient. The thermal
    time constant at the root, :math:`m c_v / (H - f\,dW_{d,gas}/dT)`, gives ``settling_cycles``.

    Parameters
    ----------
    model : LFD
    amplitude, frequency, offset : float
        [m], [Hz], [m] as :func:`~airspring.analysis.harmonic.characterize`.
    cycles : int
        Cycles from rest (>= 3); the last one is evaluated, its change from the one before is
        the rate of rise.
    samples : int
        Samples per cycle of the mean temperature.
    max_temperature : float
        Upper bound of a plausible mean gas temperature [K].

    Returns
    -------
    ThermalBalance
        The estimated equilibrium temperature [K], the powers [W] and which case it is.

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.analysis.thermal import thermal_balance
    >>> b = thermal_balance(asp.load_config("examples/lfd_2chamber.toml"), 5e-3, 1.0)
    >>> b.case
    'converging'
    """
    if int(cycles) != cycles or cycles < 3:
        raise ValueError(f"cycles = {cycles!r}: expected a whole number of at least 3 cycles from rest")
    exc = Harmonic(amplitude, frequency, offset)
    temps, work, heat = _cycles_from_rest(model, exc, int(cycles), samples)
    hot_t, hot_w, _ = _cycles_from_rest(model, exc, int(cycles), samples, heated=1.0 + HEATED)
    f = exc.frequency
    H = model.heat_conductance()
    ta = model.ambient_temperature
    t_now, w_now = temps[-1], work[-1]
    alpha = _exponent(t_now, w_now, hot_t[-1], hot_w[-1])
    mcv = float(model.initial_masses().sum() * model.gas.cv)

    def net(t):  # net power into the gas [W] at mean temperature t
        return max(w_now, 0.0) * (t / t_now) ** alpha * f - H * (t - ta)

    t_eq = _equilibrium(net, t_now, ta)
    if np.isfinite(t_eq):
        slope = H - alpha * max(w_now, 0.0) * (t_eq / t_now) ** alpha / t_eq * f  # -d(net)/dT > 0 at a stable root
        settle = mcv * f / slope if slope > 0 else float("inf")
        case = "converging" if t_eq <= max_temperature else "implausible"
    else:
        settle, case = float("nan"), "runaway"
    return ThermalBalance(
        case=case,
        cycles=int(cycles),
        temperature=float(t_now),
        rise_per_cycle=float(temps[-1] - temps[-2]),
        dissipated_power=float(w_now * f),
        heat_removal=float(-heat[-1] * f),
        exponent=alpha,
        equilibrium_temperature=float(t_eq),
        settling_cycles=float(settle),
        max_temperature=float(max_temperature),
    )


def _equilibrium(net, t_now, ta):
    """The stable root of ``net`` nearest ``t_now`` in the direction it drives (NaN if none below 1e5 K)."""
    from scipy.optimize import brentq

    if net(t_now) >= 0:
        grid = np.geomspace(t_now, _T_SEARCH_MAX, 400)
    else:
        grid = np.geomspace(t_now, max(ta, 1e-3), 400)
    vals = np.array([net(t) for t in grid])
    change = np.nonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))[0]
    if not len(change):
        return float(ta) if net(t_now) < 0 else float("nan")
    k = int(change[0])
    return float(brentq(net, grid[k], grid[k + 1], xtol=1e-6, rtol=1e-10))


def wd_roundoff(z_amplitude, f_peak):
    r"""Largest negative :math:`W_d` [J] that is round-off: ``WD_ROUNDOFF`` times :math:`4 \hat z |F|_{max}`.

    :math:`4 \hat z |F|_{max}` bounds :math:`\int_0^T |F \dot z|\,dt`, the scale of the period
    quadrature :math:`\int F \dot z\,dt`: the static force (which does no net work) and the
    reversible part cancel in it, and the integration is accurate to about rtol = 1e-8 of it.
    """
    return WD_ROUNDOFF * 4.0 * abs(z_amplitude) * abs(f_peak)


def check_validity(
    model,
    *,
    temperature,
    pressure,
    mean_temperature,
    masses,
    wd_parts,
    roundoff,
    periodic,
    max_temperature=MAX_TEMPERATURE,
) -> tuple[bool, str]:
    r"""Is a result physically possible? Returns ``(valid, reason)``, the reason empty when valid.

    Invalid: a non-finite or non-positive temperature or pressure, a negative mass, a
    dissipated energy below ``-roundoff`` (a passive LFD only dissipates), a mean gas
    temperature above ``max_temperature`` [K], and, for a periodic state with wall heat
    transfer, a wall-weighted mean temperature below the ambient (impossible: the periodic
    energy balance :math:`W_{d,gas} f = H(\bar T_W - T_a) \ge 0`).

    Parameters
    ----------
    temperature, pressure : ndarray
        Samples over the period, one column per chamber [K], [Pa].
    mean_temperature : ndarray
        Mean over the period per chamber [K].
    masses : sequence of ndarray
        Chamber masses [kg] known (start and end of the period).
    wd_parts : dict
        Name -> dissipated energy per cycle [J] (total, gas, bellows).
    roundoff : float
        Round-off of the W_d quadrature [J] (:func:`wd_roundoff`).
    periodic : bool
        A periodic steady state (enables the ambient check).
    """
    names = model.chamber_names
    reasons = []
    t, p = np.asarray(temperature, float), np.asarray(pressure, float)
    for k, name in enumerate(names):
        tk, pk = t[:, k], p[:, k]
        if not (np.all(np.isfinite(tk)) and np.all(np.isfinite(pk))):
            reasons.append(f"chamber {name!r}: non-finite temperature or pressure")
        elif tk.min() <= 0 or pk.min() <= 0:
            reasons.append(
                f"chamber {name!r}: temperature {tk.min():.4g} K, pressure {pk.min():.4g} Pa (expected both positive)"
            )
    for m in masses:
        if m is not None and np.any(np.asarray(m) < 0):
            k = int(np.argmin(m))
            reasons.append(f"chamber {names[k]!r}: negative mass {float(np.min(m)):.4g} kg")
            break
    tm = np.asarray(mean_temperature, float)
    for name, tk in zip(names, tm):
        if tk > max_temperature:
            reasons.append(
                f"chamber {name!r}: mean gas temperature {tk:.4g} K above the bound "
                f"{max_temperature:.4g} K ({max_temperature - 273.15:.4g} degC)"
            )
    for part, w in wd_parts.items():
        if not np.isfinite(w) or w < -roundoff:
            reasons.append(
                f"W_d{part} = {w:.4g} J < 0 beyond round-off ({roundoff:.2g} J): a passive LFD only dissipates"
            )
    aw = np.array([c.wall_area for c in model.chambers])
    if periodic and model.exchanges_heat and aw.sum() > 0:
        tw = float(tm @ aw / aw.sum())
        ta = model.ambient_temperature
        if tw < ta * (1 - _BELOW_AMBIENT):
            reasons.append(
                f"wall-weighted mean gas temperature {tw:.4g} K below the ambient {ta:.4g} K: "
                f"impossible in a periodic state (the dissipated heat leaves through the walls)"
            )
    return not reasons, "; ".join(reasons)


class TemperatureBound:
    """What a long run reports of its temperatures: a mixin over ``max_temperature`` [K], ``crossed_at`` [s] (when
    the mean gas temperature first exceeded it; None: never) and the temperatures per chamber (windows x
    chambers [K]); the annotations here are the dataclass fields of the results that use it."""

    max_temperature: float
    crossed_at: float | None
    chamber_names: list
    mean_temperature: np.ndarray
    wall_temperature: np.ndarray
    walls: tuple

    def temperature_columns(self) -> dict:
        """``t_mean_<chamber>_k`` per chamber and ``t_wall_<chamber>_k`` per wall that stores heat (arrays [K])."""
        out = {f"t_mean_{name}_k": self.mean_temperature[:, k] for k, name in enumerate(self.chamber_names)}
        out.update({f"t_wall_{self.chamber_names[k]}_k": self.wall_temperature[:, k] for k in self.walls})
        return out

    @property
    def valid(self) -> bool:
        """Whether the mean gas temperature stayed below ``max_temperature``."""
        return self.crossed_at is None

    @property
    def validity(self) -> str:
        """Why not valid (empty when valid)."""
        if self.crossed_at is None:
            return ""
        return (
            f"mean gas temperature above the bound {self.max_temperature:.4g} K "
            f"({self.max_temperature - 273.15:.4g} degC) from t = {self.crossed_at:.4g} s on"
        )
