r"""The long drive of a full car: its four LFDs heat, window by window, and the body rises at every corner.

The car rides the road (repeated back and forth where shorter, :func:`~airspring.vehicle.road.repeated`) for the
whole duration in one ride (:func:`~airspring.vehicle.full_ride.full_ride`); per window it reports the comfort at the
seat point (ISO 2631-1 W_k of the vertical acceleration there and the total vibration value, the filters run over
the whole drive), and per corner the wheel-load ratio rms, the ride height change :math:`-\bar z` (the mean of the
strut's compression from static equilibrium, up positive), the dynamic stroke and the mean gas and wall
temperatures of each chamber. As on the quarter car (:mod:`airspring.vehicle.duty`), a corner whose load is
carried at a pressure fixed by that load rises by :math:`V_0 (T/T_0 - 1)/(A_1 + A_2)` as its gas warms; a
left-right symmetric car keeps its static axle loads (heave and pitch decide them), so the law holds per corner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.thermal import MAX_TEMPERATURE
from .duty import DriveWindows
from .dynamics import chamber_emptied
from .full_car import CORNERS, FullCar
from .full_ride import AXIS_FACTORS, full_ride
from .road import Road, repeated

__all__ = ["FullDriveResult", "full_drive"]


@dataclass
class FullDriveResult(DriveWindows):
    """Per window of a full car's long drive (SI arrays, one row per window; per corner a column per corner in
    :data:`~airspring.vehicle.full_car.CORNERS` order).

    Attributes
    ----------
    time : ndarray
        End of each window [s].
    seat_accel_wk_rms : ndarray
        ISO 2631-1 W_k weighted vertical acceleration rms at the seat point [m/s^2].
    total_vibration_value : ndarray
        ISO 2631-1 total vibration value at the seat (W_k vertical, W_e pitch and roll) [m/s^2].
    wheel_load_ratio_rms : ndarray
        Standard deviation of each corner's tire force over its static wheel load [-], windows x 4.
    ride_height : ndarray
        Each corner's ride height change, :math:`-\\bar z` [m] (up positive), windows x 4.
    stroke_dynamic_rms : ndarray
        Standard deviation of each corner's stroke in the window [m], windows x 4.
    mean_temperature, wall_temperature : ndarray
        Mean gas and wall temperature [K], windows x (4 corners x chambers), named in ``chamber_names``
        (the wall: the ambient where it is held there).
    chamber_names : list of str
        ``<corner>_<chamber>``.
    walls : tuple of int
        The columns whose wall stores heat.
    speed : float
        [m/s].
    duration : float
        [s].
    seat : tuple of float
        Seat point (X ahead of, Y left of the centre of gravity) [m].
    max_temperature : float
        Validity bound on the mean gas temperature [K].
    crossed_at : float or None
        End of the first window whose mean gas temperature exceeded it [s] (None: never).
    collapsed : str
        Where a chamber went below :data:`~airspring.vehicle.dynamics.COLLAPSE_SHARE` of its volume (its corner,
        name and when; empty: never): the drive left the model's range there.
    collapsed_at : float or None
        The first instant that happened [s] (None: never).
    steps : int
        Accepted integrator steps.
    seconds : float
        Wall time of the integration [s].
    """

    time: np.ndarray = field(repr=False)
    seat_accel_wk_rms: np.ndarray = field(repr=False)
    total_vibration_value: np.ndarray = field(repr=False)
    wheel_load_ratio_rms: np.ndarray = field(repr=False)
    ride_height: np.ndarray = field(repr=False)
    stroke_dynamic_rms: np.ndarray = field(repr=False)
    mean_temperature: np.ndarray = field(repr=False)
    wall_temperature: np.ndarray = field(repr=False)
    chamber_names: list
    walls: tuple
    speed: float
    duration: float
    seat: tuple = (0.0, 0.0)
    max_temperature: float = MAX_TEMPERATURE
    crossed_at: float | None = None
    collapsed: str = ""
    collapsed_at: float | None = None
    steps: int = 0
    seconds: float = 0.0

    def to_pandas(self):
        """``duty.csv``: time_min, time_s, seat_accel_wk_rms_m_s2, total_vibration_value_m_s2, per corner
        wheel_load_ratio_rms_<c>, ride_height_<c>_mm, stroke_dynamic_rms_<c>_mm, then t_mean_<c>_<chamber>_k and
        t_wall_<c>_<chamber>_k of the walls that store heat."""
        import pandas as pd

        d = {
            "time_min": self.time / 60.0,
            "time_s": self.time,
            "seat_accel_wk_rms_m_s2": self.seat_accel_wk_rms,
            "total_vibration_value_m_s2": self.total_vibration_value,
        }
        for k, c in enumerate(CORNERS):
            d[f"wheel_load_ratio_rms_{c}"] = self.wheel_load_ratio_rms[:, k]
            d[f"ride_height_{c}_mm"] = self.ride_height[:, k] * 1e3
            d[f"stroke_dynamic_rms_{c}_mm"] = self.stroke_dynamic_rms[:, k] * 1e3
        return pd.DataFrame({**d, **self.temperature_columns()})

    def summary(self) -> dict:
        """The first and the last window and the final thermal state, in engineering units."""
        frame = self.to_pandas()
        first, last = frame.iloc[0].to_dict(), frame.iloc[-1].to_dict()
        return {
            "speed_km_h": self.speed * 3.6,
            "duration_s": self.duration,
            "seat_x_m": float(self.seat[0]),
            "seat_y_m": float(self.seat[1]),
            **self.window_summary(frame),
            "ride_height_change_mm": {
                c: float(last[f"ride_height_{c}_mm"] - first[f"ride_height_{c}_mm"]) for c in CORNERS
            },
        }

    def plot(self, path=None, title=None):
        """Temperatures, each corner's ride height, and the seat's comfort over the drive (``duty.png``)."""
        from ..plotting import _finish, new_figure, plot_temperatures

        fig, (a1, a2) = new_figure(1, 2, figsize=(11, 4))
        minutes = self.time / 60.0
        plot_temperatures(a1, self)
        for k, (c, style) in enumerate(zip(CORNERS, ("-", "--", "-.", ":"))):
            a2.plot(minutes, self.ride_height[:, k] * 1e3, style, color="C3", label=f"ride height {c}")
        a2.set_xlabel("time in min")
        a2.set_ylabel("ride height change in mm", color="C3")
        a2.legend(fontsize=8, loc="upper left")
        b2 = a2.twinx()
        b2.plot(minutes, self.seat_accel_wk_rms, color="C0", label="seat W_k rms")
        b2.plot(minutes, self.total_vibration_value, color="C2", label="total vibration value")
        b2.set_ylabel("m/s^2", color="C0")
        b2.legend(fontsize=8, loc="lower right")
        if title:
            fig.suptitle(title, fontsize=10)
        return _finish(fig, path)


def full_drive(
    car: FullCar,
    road: Road,
    speed: float,
    duration: float,
    *,
    every: float = 60.0,
    fs: float = 500.0,
    seat=(0.0, 0.0),
    tracks: str | None = None,
    max_temperature: float = MAX_TEMPERATURE,
    progress: bool = False,
) -> FullDriveResult:
    r"""Drive the full car ``car`` over ``road`` at ``speed`` for ``duration`` from static equilibrium.

    Parameters
    ----------
    car : FullCar
    road : Road
        One track (both sides alike) or two; repeated back and forth where shorter than the drive.
    speed : float
        [m/s], > 0.
    duration : float
        [s], at least one window.
    every : float
        Window length [s].
    fs : float
        Output rate [Hz] of the ride the windows are taken from (the W_k weighting is accurate to 1 % below
        ``fs / 20``).
    seat : (float, float)
        Seat point (X ahead of, Y left of the centre of gravity) [m].
    tracks : {None, "parallel"}
        As :func:`~airspring.vehicle.full_ride.full_ride`.
    max_temperature : float
        Validity bound on the mean gas temperature [K]; the time it is first crossed is reported.
    progress : bool
        A progress bar on stderr (a terminal only).

    Returns
    -------
    FullDriveResult
    """
    for name, value in (("speed", speed), ("duration", duration), ("every", every), ("fs", fs)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: expected a finite value > 0")
    if duration < every:
        raise ValueError(f"duration = {duration:g} s is shorter than one window (every = {every:g} s)")
    n_win = int(math.floor(duration / every + 1e-9))
    t_end = n_win * every
    r = full_ride(
        car, repeated(road, speed * t_end), speed, fs=fs, seat=seat, tracks=tracks, chunks=max(40, n_win),
        progress=progress,
    )  # fmt: skip
    return _windows(car, r, every, n_win, max_temperature)


def _windows(car: FullCar, r, every: float, n_win: int, max_temperature: float) -> FullDriveResult:
    """The per-window figures of the full ride ``r`` (its samples with ``k every < t <= (k + 1) every``)."""
    from scipy.signal import sosfilt

    from .comfort import weighting_filter

    o, fs = r.outputs, r.fs
    ends = np.arange(1, n_win + 1) * every
    cut = np.searchsorted(r.time, np.concatenate(([0.0], ends)) + 0.5 / fs, side="left")
    sl = [slice(max(cut[k], 1), cut[k + 1]) for k in range(n_win)]
    seat_wk = sosfilt(weighting_filter("Wk", fs), r.seat_acceleration())
    pitch_we = sosfilt(weighting_filter("We", fs), o["pitch_accel"])
    roll_we = sosfilt(weighting_filter("We", fs), o["roll_accel"])
    k_ = AXIS_FACTORS

    def rms(x, s):
        return float(np.sqrt(np.mean(x[s] ** 2)))

    z = np.column_stack([o[f"strut{s}.z"] for s in range(len(CORNERS))])
    loads = np.column_stack([o[f"tire_force.{c}"] for c in CORNERS])
    names: list[str] = []
    gas, wall, walls = [], [], []
    for s, (c, lfd) in enumerate(zip(CORNERS, car.lfds)):
        for i, ch in enumerate(lfd.chambers):
            if i in lfd.wall_chambers:
                walls.append(len(names))
            names.append(f"{c}_{ch.name}")
            gas.append(o[f"strut{s}.temperature.{ch.name}"])
            wall.append(o[f"strut{s}.wall_temperature.{ch.name}"])
    gas_t, wall_t = np.column_stack(gas), np.column_stack(wall)
    mean_t = np.array([gas_t[s].mean(axis=0) for s in sl])
    hot = np.flatnonzero(mean_t.max(axis=1) > max_temperature)
    collapsed, collapsed_at = "", None
    for s, (c, lfd) in enumerate(zip(CORNERS, car.lfds)):
        text, at = chamber_emptied(lfd, z[:, s], r.time)
        if at is not None and (collapsed_at is None or at < collapsed_at):
            collapsed, collapsed_at = f"corner {c}: {text}", at
    return FullDriveResult(
        time=ends,
        seat_accel_wk_rms=np.array([rms(seat_wk, s) for s in sl]),
        total_vibration_value=np.array(
            [
                math.sqrt(
                    (k_["z"] * rms(seat_wk, s)) ** 2
                    + (k_["roll"] * rms(roll_we, s)) ** 2
                    + (k_["pitch"] * rms(pitch_we, s)) ** 2
                )
                for s in sl
            ]
        ),  # fmt: skip
        wheel_load_ratio_rms=np.array([np.std(loads[s], axis=0) / r.static_wheel_loads for s in sl]),
        ride_height=np.array([-np.mean(z[s], axis=0) for s in sl]),
        stroke_dynamic_rms=np.array([np.std(z[s], axis=0) for s in sl]),
        mean_temperature=mean_t,
        wall_temperature=np.array([wall_t[s].mean(axis=0) for s in sl]),
        chamber_names=names,
        walls=tuple(walls),
        speed=float(r.speed),
        duration=float(n_win * every),
        seat=tuple(r.seat),
        max_temperature=float(max_temperature),
        crossed_at=float(ends[hot[0]]) if hot.size else None,
        collapsed=collapsed,
        collapsed_at=collapsed_at,
        steps=r.steps,
        seconds=r.seconds,
    )
