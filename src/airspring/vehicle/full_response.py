r"""The full car under a harmonic road: its periodic state, per frequency, with both tracks alike or opposite.

The left track is :math:`u(t) = \hat u\sin\omega t`; the right one is the same (``parallel``: heave
and pitch) or its opposite (``opposite``: roll); the rear wheels see each track a wheelbase later,
:math:`u(t - L/v)`. The periodic state is found by Newton shooting on the one-period map
(:func:`~airspring.numerics.shooting.periodic_steady_state`, each strut's gas mass conserved on its
own), the state at the previous frequency the warm start of the next. A row holds the first-harmonic
amplitudes over the road amplitude: body heave [-], pitch and roll [rad/m], the body acceleration
amplitude [m/s^2], per corner the wheel-load ratio (dynamic tire force amplitude over the corner's
static wheel load) and the stroke gain; and whether the state converged (the shooting, and every
strut's cycle energy balance, :mod:`airspring.analysis.energy`) and is valid (its mean gas
temperatures below ``max_temperature``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.energy import cycle_balance
from ..analysis.thermal import MAX_TEMPERATURE
from ..excitation import Harmonic
from ..numerics.shooting import periodic_steady_state
from ..numerics.solve import Stats
from .dynamics import RESPONSE_SAMPLES, RESPONSE_SHOOTING_TOL, first_harmonic
from .full_car import CORNERS, TRACK_MODES, FullCar

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["FullResponseResult", "full_response", "full_linear_response", "FULL_RESPONSE_COLUMNS"]

#: the columns of a full car's response table
FULL_RESPONSE_COLUMNS = ("road_amplitude_mm", "frequency_hz", "body_heave_gain", "body_pitch_gain_rad_per_m",
                         "body_roll_gain_rad_per_m", "body_accel_m_s2",
                         *(f"wheel_load_ratio_{c}" for c in CORNERS), *(f"stroke_gain_{c}" for c in CORNERS),
                         "converged", "valid")


@dataclass
class FullResponseResult:
    """The response table of a full car (one row per amplitude and frequency) and how it was driven."""

    table: pd.DataFrame
    speed: float
    tracks: str
    name: str = "full car"

    def to_pandas(self):
        return self.table

    @property
    def converged(self) -> bool:
        return bool(self.table["converged"].all())


def _point(car: FullCar, amplitude, f, speed, sign, x_guess, max_temperature):
    """Periodic state of ``car`` under a harmonic road of ``amplitude`` [m] at ``f`` [Hz] -> (row, state)."""
    exc = Harmonic(amplitude, f)
    sysm = car.pack(exc, delay=car.wheelbase / speed, right_sign=sign, right_track=0)
    opts = car.front.lfd.solver
    opts = replace(opts, shooting_tol=max(opts.shooting_tol, RESPONSE_SHOOTING_TOL))
    T = exc.period
    t_out = np.arange(RESPONSE_SAMPLES) * T / RESPONSE_SAMPLES
    struts = tuple((st.mass, st.energy, _adiabatic(m)) for st, m in zip(sysm.struts, sysm.models))
    scales = sysm.scales(amplitude)
    stats = Stats()
    sh = periodic_steady_state(sysm.P, sysm.history(0.0), sysm.rest_state(), T, np.zeros(0), scales, opts, t_out,
                               x_guess, stats, struts=struts)
    cols = {name: sh.out[:, j] for j, name in enumerate(sysm.output_names())}
    lay = sysm.layout
    balances = []
    for s, st in enumerate(sysm.struts):
        w_pv, q_in, w_gas, w_el = (sh.y_end[lay[f"strut{s}.{q}"]] for q in ("w_pv", "q_in", "w_gas", "w_elements"))
        balances.append(cycle_balance(w_pv, q_in, w_gas, w_el, unresolved=sh.residual * float(scales[st.energy].sum())))
    temps = [v.mean() for k, v in cols.items() if ".temperature." in k]
    converged = bool(sh.converged and all(b.ok for b in balances))
    hot = max(temps) > max_temperature
    valid = converged and not hot
    validity = ("" if valid else "not a periodic state" if not converged else
                f"mean gas temperature {max(temps):.1f} K above {max_temperature:.1f} K")
    loads = car.static_wheel_loads
    row = {"road_amplitude_mm": amplitude * 1e3, "frequency_hz": float(f),
           "body_heave_gain": abs(first_harmonic(cols["heave"])) / amplitude,
           "body_pitch_gain_rad_per_m": abs(first_harmonic(cols["pitch"])) / amplitude,
           "body_roll_gain_rad_per_m": abs(first_harmonic(cols["roll"])) / amplitude,
           "body_accel_m_s2": abs(first_harmonic(cols["heave_accel"]))}
    for s, c in enumerate(CORNERS):
        row[f"wheel_load_ratio_{c}"] = abs(first_harmonic(cols[f"tire_force.{c}"])) / loads[s]
    for s, c in enumerate(CORNERS):
        row[f"stroke_gain_{c}"] = abs(first_harmonic(cols[f"strut{s}.z"])) / amplitude
    row.update(converged=converged, valid=valid, validity=validity, residual=sh.residual,
               energy_balance_residual=max(b.residual for b in balances),
               lift_off=bool(any(np.any(cols[f"tire_contact.{c}"] < 0.5) for c in CORNERS)),
               iterations=sh.iterations, periods=sh.periods, steps=stats.accepted)
    return row, (sh.x.copy() if converged else None)


def _adiabatic(model) -> bool:
    """Whether an LFD exchanges no heat (:math:`h\\sum A_W = 0`): its internal energy is conserved by the map."""
    return model.heat_transfer_coefficient * sum(c.wall_area for c in model.chambers) == 0.0


def full_response(car: FullCar, amplitudes, frequencies, *, speed: float, tracks: str = "parallel",
                  max_temperature: float = MAX_TEMPERATURE) -> FullResponseResult:
    """The periodic state of ``car`` under harmonic roads (module docstring).

    Parameters
    ----------
    car : FullCar
    amplitudes : sequence of float
        Road amplitudes [m], > 0.
    frequencies : sequence of float
        [Hz], > 0, swept upward for each amplitude (each state the warm start of the next).
    speed : float
        Driving speed [m/s], > 0 (the rear wheels' delay L/v).
    tracks : {"parallel", "opposite"}
        The right track equal to the left, or opposite.
    max_temperature : float
        [K]: a state with a mean gas temperature above it is not valid.
    """
    import pandas as pd
    if tracks not in TRACK_MODES:
        raise ValueError(f"tracks = {tracks!r}: expected one of {', '.join(TRACK_MODES)}")
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed = {speed} m/s: expected a positive speed")
    amps = [float(a) for a in amplitudes]
    freqs = sorted(float(f) for f in frequencies)
    for name, values in (("amplitudes", amps), ("frequencies", freqs)):
        if not values or not all(np.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"{name} = {values}: expected positive finite values")
    sign = 1.0 if tracks == "parallel" else -1.0
    rows = []
    for a in amps:
        guess = None
        for f in freqs:
            row, guess = _point(car, a, f, float(speed), sign, guess, max_temperature)
            rows.append(row)
    return FullResponseResult(pd.DataFrame(rows), float(speed), tracks, car.name)


def full_linear_response(car: FullCar, frequencies, *, speed: float, tracks: str = "parallel") -> dict:
    r"""Exact small-amplitude response of the full car: the 7-DOF equations with each strut's complex stiffness.

    With :math:`k_s(\omega)` of each strut (:func:`~airspring.analysis.linear.complex_stiffness`, gas and
    bellows at z = 0), the tires :math:`k^*_k = k_{t,k} + i\omega c_{t,k}` and the road inputs of unit left
    amplitude :math:`U_k = \sigma_k e^{-i\omega\delta_k}` (the rear delayed by :math:`L/v`, the right side
    :math:`\sigma = \pm 1`):

    .. math:: \Big(-\omega^2 M + K + i\omega C + \sum_s k_s G_s^T G_s + \sum_k k^*_k H_k^T H_k\Big) X
              = \sum_k k^*_k H_k^T U_k

    Returns per frequency the complex amplitudes per unit road amplitude: ``heave`` [-], ``pitch``,
    ``roll`` [rad/m], ``strokes`` (4, per corner), ``tire_forces`` (4, [N/m]), and ``frequency``.
    """
    from ..analysis.linear import complex_stiffness
    if tracks not in TRACK_MODES:
        raise ValueError(f"tracks = {tracks!r}: expected one of {', '.join(TRACK_MODES)}")
    sign = 1.0 if tracks == "parallel" else -1.0
    mb = car.multibody(delay=car.wheelbase / speed, right_sign=sign, right_track=0)
    f = np.atleast_1d(np.asarray(frequencies, float))
    ks = np.array([np.atleast_1d(complex_stiffness(m, f)) for m in car.lfds])        # (4, nf)
    G, H = mb.struts, mb.contacts
    out: dict[str, list] = {"heave": [], "pitch": [], "roll": [], "strokes": [], "tire_forces": []}
    for j, fj in enumerate(f):
        w = 2 * np.pi * fj
        kt = mb.contact_stiffness + 1j * w * mb.contact_damping
        u = mb.sign * np.exp(-1j * w * mb.delay)
        S = -w ** 2 * np.diag(mb.mass) + mb.stiffness + 1j * w * mb.damping
        S = S + (G.T * ks[:, j]) @ G + (H.T * kt) @ H
        X = np.linalg.solve(S, H.T @ (kt * u))
        out["heave"].append(X[0])
        out["pitch"].append(X[1])
        out["roll"].append(X[2])
        out["strokes"].append(G @ X)
        out["tire_forces"].append(kt * (u - H @ X))
    return {"frequency": f, **{k: np.asarray(v) for k, v in out.items()}}
