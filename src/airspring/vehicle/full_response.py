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
from ..io.arguments import optional_workers, whole_number
from ..numerics.shooting import periodic_steady_state
from ..numerics.solve import Stats
from .dynamics import RESPONSE_SAMPLES, RESPONSE_SHOOTING_TOL, first_harmonic, response_table
from .full_car import CORNERS, TRACK_MODES, FullCar

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["FullResponseResult", "full_response", "full_linear_response", "FULL_RESPONSE_COLUMNS"]

#: the body gains a left-right symmetric car does not move under each track mode (their round-off is not drawn)
SYMMETRIC_ZERO = {
    "parallel": ("body_roll_gain_rad_per_m",),
    "opposite": ("body_heave_gain", "body_pitch_gain_rad_per_m"),
}
#: the columns of a full car's response table
FULL_RESPONSE_COLUMNS = (
    "road_amplitude_mm",
    "frequency_hz",
    "body_heave_gain",
    "body_pitch_gain_rad_per_m",
    "body_roll_gain_rad_per_m",
    "body_accel_m_s2",
    *(f"wheel_load_ratio_{c}" for c in CORNERS),
    *(f"stroke_gain_{c}" for c in CORNERS),
    "converged",
    "valid",
)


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

    def plot(self, path=None, title=None):
        """Body gains, and each corner's wheel-load ratio and stroke gain over log frequency; returns the Figure.

        One colour per road amplitude, one line style per corner; points that did not converge are open markers.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 7.5))
        FigureCanvasAgg(fig)
        axes = fig.subplots(2, 2, sharex=True).ravel()
        styles = dict(zip(CORNERS, ("-", "--", "-.", ":")))
        panels = (
            (axes[0], [("body_heave_gain", "heave", "-")]),
            (axes[1], [("body_pitch_gain_rad_per_m", "pitch", "-"), ("body_roll_gain_rad_per_m", "roll", "--")]),
            (axes[2], [(f"wheel_load_ratio_{c}", c, styles[c]) for c in CORNERS]),
            (axes[3], [(f"stroke_gain_{c}", c, styles[c]) for c in CORNERS]),
        )
        for k, (a, g) in enumerate(self.table.groupby("road_amplitude_mm", sort=False)):
            g = g.sort_values("frequency_hz")
            bad = ~g["converged"].astype(bool)
            for ax, curves in panels:
                for column, label, style in curves:
                    if column in SYMMETRIC_ZERO[self.tracks]:  # zero by symmetry: its round-off not drawn
                        continue
                    y = g[column].where(g[column] > 0)
                    ax.loglog(g["frequency_hz"], y, style, color=f"C{k}", label=f"{label}, road {a:g} mm")
                    if bad.any():
                        ax.loglog(g["frequency_hz"][bad], y[bad], "o", mfc="none", color=f"C{k}")
        labels = (
            "body heave / road",
            "body pitch, roll / road [rad/m]",
            "dynamic wheel load / static",
            "stroke / road",
        )
        for ax, label in zip(axes, labels):
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
            if ax.get_lines():
                ax.legend(fontsize=7)
            else:
                ax.text(
                    0.5,
                    0.5,
                    f"zero by symmetry ({self.tracks} tracks)",
                    ha="center",
                    va="center",
                    transform=ax.transAxes,
                )
        for ax in axes[2:]:
            ax.set_xlabel("frequency [Hz]")
        fig.suptitle(
            title
            or f"{self.name}: {self.tracks} tracks at {self.speed * 3.6:.4g} km/h (periodic steady "
            "state; open: not converged)",
            fontsize=10,
        )
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def _point(car: FullCar, amplitude, f, speed, sign, x_guess, max_temperature, cycles=None):
    """Periodic state of ``car`` under a harmonic road of ``amplitude`` [m] at ``f`` [Hz] -> (row, state)
    (``cycles``: warm-up periods from rest before a shooting without a guess; default the front LFD's solver's)."""
    exc = Harmonic(amplitude, f)
    sysm = car.pack(exc, delay=car.wheelbase / speed, right_sign=sign, right_track=0)
    opts = car.front.lfd.solver
    opts = replace(
        opts,
        shooting_tol=max(opts.shooting_tol, RESPONSE_SHOOTING_TOL),
        warmup_cycles=opts.warmup_cycles if cycles is None else int(cycles),
    )
    T = exc.period
    t_out = np.arange(RESPONSE_SAMPLES) * T / RESPONSE_SAMPLES
    struts = tuple((st.mass, st.energy, _adiabatic(m)) for st, m in zip(sysm.struts, sysm.models))
    scales = sysm.scales(amplitude)
    stats = Stats()
    sh = periodic_steady_state(
        sysm.P, sysm.history(0.0), sysm.rest_state(), T, np.zeros(0), scales, opts, t_out, x_guess, stats, struts=struts
    )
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
    validity = (
        ""
        if valid
        else "not a periodic state"
        if not converged
        else f"mean gas temperature {max(temps):.1f} K above {max_temperature:.1f} K"
    )
    loads = car.static_wheel_loads
    row = {
        "road_amplitude_mm": amplitude * 1e3,
        "frequency_hz": float(f),
        "body_heave_gain": abs(first_harmonic(cols["heave"])) / amplitude,
        "body_pitch_gain_rad_per_m": abs(first_harmonic(cols["pitch"])) / amplitude,
        "body_roll_gain_rad_per_m": abs(first_harmonic(cols["roll"])) / amplitude,
        "body_accel_m_s2": abs(first_harmonic(cols["heave_accel"])),
    }
    for s, c in enumerate(CORNERS):
        row[f"wheel_load_ratio_{c}"] = abs(first_harmonic(cols[f"tire_force.{c}"])) / loads[s]
    for s, c in enumerate(CORNERS):
        row[f"stroke_gain_{c}"] = abs(first_harmonic(cols[f"strut{s}.z"])) / amplitude
    row.update(
        converged=converged,
        valid=valid,
        validity=validity,
        residual=sh.residual,
        energy_balance_residual=max(b.residual for b in balances),
        lift_off=bool(any(np.any(cols[f"tire_contact.{c}"] < 0.5) for c in CORNERS)),
        iterations=sh.iterations,
        periods=sh.periods,
        steps=stats.accepted,
    )
    return row, (sh.x.copy() if converged else None)


def _adiabatic(model) -> bool:
    """Whether an LFD exchanges no heat (:meth:`~airspring.model.LFD.heat_conductance` 0): its internal energy is
    conserved by the map."""
    return not model.exchanges_heat


def _solve(car, amplitude, speed, sign, max_temperature, cycles, f, x_guess):
    return _point(car, amplitude, f, speed, sign, x_guess, max_temperature, cycles)


def _base(amplitude, f):
    return {"road_amplitude_mm": amplitude * 1e3, "frequency_hz": f}


def _chain(car, amplitude, frequencies, speed, sign, max_temperature, cycles=None):
    """Worker: one warm-started chain of frequencies (:func:`~airspring.analysis.sweep.warm_chain`; the front
    left strut's masses and energies are the entries its predictions keep positive)."""
    from functools import partial

    from ..analysis.sweep import warm_chain

    return warm_chain(
        partial(_solve, car, amplitude, speed, sign, max_temperature, cycles),
        frequencies,
        2 * car.front.lfd.n_chambers,
        partial(_base, amplitude),
    )


def _warm(car, speed):
    """Load the compiled kernels in this process (forked workers inherit them): a few steps of a ride."""
    from ..numerics.solve import advance

    sysm = car.pack(Harmonic(1e-4, 1.0), delay=car.wheelbase / speed, right_track=0)
    advance(
        sysm.P,
        sysm.history(0.0),
        sysm.rest_state(),
        0.0,
        1e-3,
        1e-6,
        1e-6 * sysm.scales(1e-4),
        1e-4,
        1e-3,
        np.zeros(0),
        t_out=np.array([0.0, 1e-3]),
        n_outputs=sysm.n_outputs,
    )


def full_response(
    car: FullCar,
    amplitudes,
    frequencies,
    *,
    speed: float,
    tracks: str = "parallel",
    max_temperature: float = MAX_TEMPERATURE,
    executor=None,
    workers: int | None = None,
    progress: bool = False,
    direction: str = "up",
    cycles: int | None = None,
) -> FullResponseResult:
    """The periodic state of ``car`` under harmonic roads (module docstring).

    Parameters
    ----------
    car : FullCar
    amplitudes : sequence of float
        Road amplitudes [m], > 0.
    frequencies : sequence of float
        [Hz], > 0, each amplitude's frequencies warm-started in turn
        (:func:`~airspring.analysis.sweep.warm_chain`).
    speed : float
        Driving speed [m/s], > 0 (the rear wheels' delay L/v).
    tracks : {"parallel", "opposite"}
        The right track equal to the left, or opposite.
    max_temperature : float
        [K]: a state with a mean gas temperature above it is not valid.
    executor, workers, progress :
        As :func:`~airspring.analysis.sweep.sweep` (chains of frequencies on the sweep executors; default a
        local pool of all cores, ``workers=1`` in this process).
    direction : {"up", "down"}
        The order each chain is warm-started in (:func:`airspring.vehicle.dynamics.response`).
    cycles : int, optional
        Warm-up periods from rest before the first shooting of a chain (default the front LFD's
        ``solver.warmup_cycles``).

    Returns
    -------
    FullResponseResult
        Rows by amplitude and frequency in the order given: :data:`FULL_RESPONSE_COLUMNS`, then the
        diagnostics (``validity``, ``residual``, ``energy_balance_residual``, ``lift_off``, ``substeps``,
        ``error``, ...).
    """
    from ..analysis.sweep import _chunks, default_workers, run_tasks

    if tracks not in TRACK_MODES:
        raise ValueError(f"tracks = {tracks!r}: expected one of {', '.join(TRACK_MODES)}")
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed = {speed} m/s: expected a positive speed")
    if direction not in ("up", "down"):
        raise ValueError(f"direction = {direction!r}: expected 'up' or 'down'")
    if any(axle.lfd.level_control is not None for axle in (car.front, car.rear)):
        raise ValueError(
            "level_control: a level controller integrates the air it feeds and bleeds, so the car has no periodic "
            "state to shoot; expected a ride or no [level_control] table"
        )
    amps = [float(a) for a in amplitudes]
    freqs = [float(f) for f in frequencies]
    for name, values in (("amplitudes", amps), ("frequencies", freqs)):
        if not values or not all(np.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"{name} = {values}: expected positive finite values")
    workers = optional_workers(workers) or default_workers()
    sign = 1.0 if tracks == "parallel" else -1.0
    ordered = sorted(freqs, reverse=direction == "down")
    per = max(1, -(-workers * 2 // len(amps))) if workers > 1 else 1  # as the quarter car's response
    if cycles is not None:
        whole_number(cycles, "cycles", 0)
    tasks = [
        (car, a, list(c), float(speed), sign, max_temperature, cycles) for a in amps for c in _chunks(ordered, per)
    ]

    def failed(task, exc):
        return [
            {
                **_base(task[1], f),
                "converged": False,
                "valid": False,
                "validity": "the point failed (see error)",
                "error": f"{type(exc).__name__}: {exc}",
            }
            for f in task[2]
        ]

    results = run_tasks(
        _chain,
        tasks,
        lambda t: len(t[2]),
        failed,
        executor=executor,
        workers=workers,
        progress=progress,
        warm=lambda: _warm(car, float(speed)),
        label="full-car response",
    )
    df = response_table(results, FULL_RESPONSE_COLUMNS, amps, freqs)
    df["valid"] = df["valid"].fillna(False).astype(bool)
    return FullResponseResult(df, float(speed), tracks, car.name)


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
    ks = np.array([np.atleast_1d(complex_stiffness(m, f)) for m in car.lfds])  # (4, nf)
    G, H = mb.struts, mb.contacts
    out: dict[str, list] = {"heave": [], "pitch": [], "roll": [], "strokes": [], "tire_forces": []}
    for j, fj in enumerate(f):
        w = 2 * np.pi * fj
        kt = mb.contact_stiffness + 1j * w * mb.contact_damping
        u = mb.sign * np.exp(-1j * w * mb.delay)
        S = -(w**2) * np.diag(mb.mass) + mb.stiffness + 1j * w * mb.damping
        S = S + (G.T * ks[:, j]) @ G + (H.T * kt) @ H
        X = np.linalg.solve(S, H.T @ (kt * u))
        out["heave"].append(X[0])
        out["pitch"].append(X[1])
        out["roll"].append(X[2])
        out["strokes"].append(G @ X)
        out["tire_forces"].append(kt * (u - H @ X))
    return {"frequency": f, **{k: np.asarray(v) for k, v in out.items()}}
