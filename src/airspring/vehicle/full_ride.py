r"""The full car on the road: a ride from static equilibrium, and the comfort at a seat point.

A ride integrates the :class:`~airspring.vehicle.full_car.FullCar` over a road at a constant speed
(one compiled integration per chunk of the road, the steps landing on the road's spline knots at the
front and, a wheelbase later, at the rear). The comfort at a seat point :math:`(X, Y)` [m] ahead of and
left of the centre of gravity follows ISO 2631-1: the vertical acceleration there,
:math:`\ddot z_s = \ddot x + X\ddot\theta + Y\ddot\varphi` (small angles), weighted by W_k, the pitch
and roll accelerations weighted by W_e, and the total vibration value
:math:`a_v = \sqrt{(k_z a_{wz})^2 + (k_{rx} a_{w,roll})^2 + (k_{ry} a_{w,pitch})^2}` with the seat's
axis factors :math:`k_z = 1`, :math:`k_{rx} = 0.63` m/rad, :math:`k_{ry} = 0.40` m/rad (ISO 2631-1:1997,
8.2.3 and Table 1).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import numpy as np

from ..analysis.progress import ProgressBar
from ..numerics.solve import Stats, advance
from .comfort import weighted_rms
from .dynamics import MAX_STEP, RIDE_RTOL, ride_solver
from .full_car import CORNERS, FullCar
from .road import require_road

__all__ = ["FullRideResult", "full_ride", "AXIS_FACTORS", "RIDE_TRACKS"]

#: ISO 2631-1 axis factors of a seated person for comfort: vertical [-], roll and pitch [m/rad]
AXIS_FACTORS = {"z": 1.0, "roll": 0.63, "pitch": 0.40}


@dataclass
class FullRideResult:
    """The time series of a full-car ride (SI) and its summary.

    ``outputs``: every output column of the packed system by name (``heave``, ``pitch_accel``,
    ``strut2.z``, ``tire_force.rr``, ``road.fl``, ...; :meth:`~airspring.numerics.kernels.System.output_names`),
    with a controlled valve ``k`` of a corner's LFD its area and command ``strut<s>.valve_area.<k>``,
    ``strut<s>.valve_command.<k>`` [m^2] (:meth:`to_pandas`: ``valve<k>_area_<corner>_mm2``,
    ``valve<k>_command_<corner>_mm2``).
    """

    time: np.ndarray
    outputs: dict
    static_wheel_loads: np.ndarray
    speed: float
    seat: tuple = (0.0, 0.0)
    steps: int = 0
    rejected: int = 0
    rhs_evaluations: int = 0
    seconds: float = 0.0
    name: str = field(default="full car")

    @property
    def fs(self) -> float:
        return 1.0 / float(np.median(np.diff(self.time)))

    def seat_acceleration(self, seat=None) -> np.ndarray:
        """Vertical acceleration [m/s^2] at ``seat`` = (X, Y) [m] (default the result's seat point)."""
        X, Y = self.seat if seat is None else seat
        o = self.outputs
        return o["heave_accel"] + X * o["pitch_accel"] + Y * o["roll_accel"]

    def summary(self) -> dict:
        """Body accelerations (rms, ISO 2631-1 weighted at the seat point, total vibration value), wheel-load
        ratio rms, stroke mean drift and dynamic rms per corner, lift-off fraction."""
        o, fs = self.outputs, self.fs
        awz = weighted_rms(self.seat_acceleration(), fs, "Wk")
        awp = weighted_rms(o["pitch_accel"], fs, "We")
        awr = weighted_rms(o["roll_accel"], fs, "We")
        k = AXIS_FACTORS
        out = {
            "speed_km_h": self.speed * 3.6,
            "duration_s": float(self.time[-1] - self.time[0]),
            "seat_x_m": float(self.seat[0]),
            "seat_y_m": float(self.seat[1]),
            "heave_accel_rms_m_s2": _rms(o["heave_accel"]),
            "pitch_accel_rms_rad_s2": _rms(o["pitch_accel"]),
            "roll_accel_rms_rad_s2": _rms(o["roll_accel"]),
            "seat_accel_wk_rms_m_s2": awz,
            "pitch_accel_we_rms_rad_s2": awp,
            "roll_accel_we_rms_rad_s2": awr,
            "total_vibration_value_m_s2": float(
                np.sqrt((k["z"] * awz) ** 2 + (k["roll"] * awr) ** 2 + (k["pitch"] * awp) ** 2)
            ),
        }
        contact = np.ones_like(self.time, dtype=bool)
        for s, c in enumerate(CORNERS):
            ft = o[f"tire_force.{c}"]
            stroke = o[f"strut{s}.z"]
            out[f"wheel_load_ratio_rms_{c}"] = float(np.std(ft) / self.static_wheel_loads[s])
            out[f"stroke_mean_drift_mm_{c}"] = float(np.mean(stroke) * 1e3)
            out[f"stroke_dynamic_rms_mm_{c}"] = float(np.std(stroke) * 1e3)
            contact &= o[f"tire_contact.{c}"] > 0.5
        out["lift_off_fraction"] = float(1.0 - contact.mean())
        out.update(steps=self.steps, rejected=self.rejected, rhs_evaluations=self.rhs_evaluations, seconds=self.seconds)
        return out

    def plot(self, path=None, title=None):
        """Welch PSDs (scipy.signal.welch) of the seat's vertical acceleration, the body's pitch and roll
        accelerations and each corner's tire force; returns the Figure."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from scipy import signal

        o, fs = self.outputs, self.fs
        nper = int(min(len(self.time), max(256, 2 ** int(np.log2(max(len(self.time) // 8, 2))))))

        def psd(x):
            f, p = signal.welch(x, fs=fs, nperseg=nper)
            return f[1:], p[1:]

        fig = Figure(figsize=(8, 8))
        FigureCanvasAgg(fig)
        ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
        ax1.loglog(*psd(self.seat_acceleration()), label=f"seat ({self.seat[0]:g}, {self.seat[1]:g}) m")
        ax1.loglog(*psd(o["heave_accel"]), "--", label="heave (centre of gravity)")
        ax1.set_ylabel("vertical accel. [(m/s²)²/Hz]")
        ax2.loglog(*psd(o["pitch_accel"]), label="pitch")
        ax2.loglog(*psd(o["roll_accel"]), "--", label="roll")
        ax2.set_ylabel("angular accel. [(rad/s²)²/Hz]")
        for c, style in zip(CORNERS, ("-", "--", "-.", ":")):
            ax3.loglog(*psd(o[f"tire_force.{c}"]), style, label=c)
        ax3.set_ylabel("tire force [N²/Hz]")
        ax3.set_xlabel("frequency [Hz]")
        for ax in (ax1, ax2, ax3):
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle(title or f"{self.name}: ride at {self.speed * 3.6:.4g} km/h (Welch PSD)", fontsize=10)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig

    def to_pandas(self):
        """The time series with units in the column names."""
        import pandas as pd

        o = self.outputs
        cols = {
            "time_s": self.time,
            "heave_mm": o["heave"] * 1e3,
            "pitch_mrad": o["pitch"] * 1e3,
            "roll_mrad": o["roll"] * 1e3,
            "heave_accel_m_s2": o["heave_accel"],
            "pitch_accel_rad_s2": o["pitch_accel"],
            "roll_accel_rad_s2": o["roll_accel"],
            "seat_accel_m_s2": self.seat_acceleration(),
        }
        for s, c in enumerate(CORNERS):
            cols[f"road_{c}_mm"] = o[f"road.{c}"] * 1e3
            cols[f"stroke_{c}_mm"] = o[f"strut{s}.z"] * 1e3
            cols[f"lfd_force_{c}_n"] = o[f"strut{s}.force"]
            cols[f"tire_force_{c}_n"] = o[f"tire_force.{c}"]
            cols[f"tire_contact_{c}"] = o[f"tire_contact.{c}"] > 0.5
        for s, c in enumerate(CORNERS):
            for k, what in self.controlled_valves(s):
                cols[f"valve{k}_{what}_{c}_mm2"] = o[f"strut{s}.valve_{what}.{k}"] * 1e6
        return pd.DataFrame(cols)

    def controlled_valves(self, strut: int) -> list:
        """``(valve, what)`` of the controlled valves of strut ``strut`` (corner order), ``what`` ``area`` (the
        valve's area) or ``command`` (its controller's command), as in the outputs ``strut<s>.valve_<what>.<valve>``
        [m^2]."""
        out = []
        for what in ("area", "command"):
            prefix = f"strut{strut}.valve_{what}."
            out += [(int(name[len(prefix) :]), what) for name in self.outputs if name.startswith(prefix)]
        return sorted(out)


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


#: how a ride's right wheels follow the road: its own right track (a two-track road; a one-track road drives both
#: sides alike) or the left track (``parallel``)
RIDE_TRACKS = (None, "parallel")


def _road_excitation(car: FullCar, road, speed: float, tracks=None):
    """(excitation, delay, right track index): a one-track road, or ``tracks = "parallel"``, drives both sides
    alike."""
    if tracks not in RIDE_TRACKS:
        opposite = (
            "; a one-track road's right side cannot be the opposite of its left: a ride follows the road "
            "(a two-track road gives the right track)"
            if tracks == "opposite"
            else ""
        )
        raise ValueError(
            f"tracks = {tracks!r}: expected 'parallel' (both sides on the left track) or None (the "
            f"road's own tracks){opposite}"
        )
    exc = road.excitation(speed)
    two = getattr(exc, "tracks", None) is not None and len(exc.tracks) > 1
    return exc, car.wheelbase / speed, (1 if two and tracks is None else 0)


def full_ride(
    car: FullCar,
    road,
    speed: float,
    *,
    fs: float = 1000.0,
    seat=(0.0, 0.0),
    rtol: float | None = None,
    chunks: int = 40,
    tracks: str | None = None,
    progress: bool = False,
) -> FullRideResult:
    """Ride ``car`` over ``road`` at ``speed`` [m/s] from static equilibrium.

    Parameters
    ----------
    car : FullCar
    road : Road
        A road of one track (both sides alike) or two (:func:`airspring.vehicle.road.iso8608` with
        ``tracks=2``); the rear wheels meet it a wheelbase later.
    speed : float
        [m/s], > 0.
    fs : float
        Output rate [Hz].
    seat : (float, float)
        Seat point (X ahead of, Y left of the centre of gravity) [m] for the comfort figures.
    rtol : float, optional
        Relative tolerance (default the quarter car's :data:`~airspring.vehicle.dynamics.RIDE_RTOL`).
    chunks : int
        Compiled integrations the ride is split into.
    tracks : {None, "parallel"}
        None: the road's own tracks (a one-track road drives both sides alike); ``"parallel"``: both sides on
        the road's left track. An opposite right track is a harmonic road's (:func:`~airspring.vehicle.
        full_response.full_response`): a ValueError here.
    progress : bool
        A progress bar on stderr (a terminal only), one step per chunk.
    """
    require_road(road)
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed = {speed} m/s: expected a positive speed")
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs = {fs} Hz: expected a positive output rate")
    exc, delay, right = _road_excitation(car, road, float(speed), tracks)
    car = _at_speed(car, float(speed))
    sysm = car.pack(exc, delay=delay, right_track=right)
    duration = float(road.length) / speed
    t_out = np.arange(0.0, duration, 1.0 / fs)
    if len(t_out) < 2:
        raise ValueError(f"road length {road.length} m at {speed} m/s: shorter than two output samples at {fs} Hz")
    rtol = RIDE_RTOL if rtol is None else float(rtol)
    lo, hi = exc.tracks[0].range if hasattr(exc, "tracks") else exc.range
    atol = rtol / 100 * sysm.scales(max(hi - lo, 1e-3))
    y = sysm.rest_state()
    hist = sysm.history(0.0)
    t_end = float(t_out[-1])
    knots = exc.breakpoints(0.0, t_end)
    stops = np.unique(np.concatenate([knots, knots + delay]))
    stops = stops[(stops > 0) & (stops < t_end)]
    edges = np.linspace(0.0, t_end, max(1, int(chunks)) + 1)
    first = np.searchsorted(t_out, edges, side="right")
    first[0] = 0
    out = np.empty((len(t_out), sysm.n_outputs))
    stats, h = Stats(), min(1e-3, t_end / 100)
    opts = ride_solver(car.front.lfd.solver)  # the quarter car's rule: Rodas5P unless the file names one
    t0 = _time.perf_counter()
    bar = ProgressBar(progress, len(edges) - 1, "ride")
    try:
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            st = stops[(stops > a) & (stops <= b)]
            y, out[first[k] : first[k + 1]], h = advance(
                sysm.P,
                hist,
                y,
                a,
                b,
                rtol,
                atol,
                h,
                MAX_STEP,
                st,
                t_out=t_out[first[k] : first[k + 1]],
                max_steps=opts.max_steps,
                method=opts.method,
                stats=stats,
                n_outputs=sysm.n_outputs,
            )
            bar.advance(1)
    finally:
        bar.close()
    secs = _time.perf_counter() - t0
    cols = {name: out[:, j] for j, name in enumerate(sysm.output_names())}
    return FullRideResult(
        time=t_out,
        outputs=cols,
        static_wheel_loads=car.static_wheel_loads,
        speed=float(speed),
        seat=tuple(float(v) for v in seat),
        steps=stats.accepted,
        rejected=stats.rejected,
        rhs_evaluations=stats.rhs_evaluations,
        seconds=secs,
        name=car.name,
    )


def _at_speed(car, speed: float):
    """The car with its walls' outer coefficients at the driving speed [m/s] (:meth:`~airspring.model.LFD.at_speed`)."""
    front, rear = car.front.lfd.at_speed(speed), car.rear.lfd.at_speed(speed)
    if front is car.front.lfd and rear is car.rear.lfd:
        return car
    return replace(car, front=replace(car.front, lfd=front), rear=replace(car.rear, lfd=rear))
