r"""The duty of a long drive: a quarter car on a road (repeated where shorter) for minutes, window by window.

Dissipation in the LFD heats its gas over a drive; the heated gas lifts the body (the stroke drifts
from static equilibrium) and stiffens the spring, and walls that store heat
(:class:`~airspring.physics.heat.Wall`) warm with it. :func:`drive` rides the car for ``duration``
seconds from static equilibrium (:func:`~airspring.vehicle.dynamics.ride`, the road repeated back and
forth by :func:`~airspring.vehicle.road.repeated`) and reports per window of ``every`` seconds: the
comfort (ISO 2631-1 W_k weighted body acceleration rms), the road holding (wheel-load ratio rms),
the ride height change (the body's mean position over the wheel's, :math:`-\bar s`), the dynamic
stroke, and the mean gas and wall temperatures per chamber; with a level controller
(:mod:`airspring.physics.level`) the air mass and the air it fed.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904 (section 3: the temperature rise).
.. [2] ISO 2631-1:1997 (the W_k weighting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.thermal import MAX_TEMPERATURE, TemperatureBound
from .car import QuarterCar, require_car
from .dynamics import COLLAPSE_SHARE
from .road import Road, repeated

__all__ = ["DriveWindows", "DriveResult", "drive", "DRIVE_OUTPUT_RATE"]

#: output rate of a long drive [Hz]: the ride's (its W_k weighting is accurate to 1 % below f_s/20)
DRIVE_OUTPUT_RATE = 500.0


class DriveWindows(TemperatureBound):
    """What the long drives of a quarter car and a full car report alike: their validity (a temperature bound
    crossed, a chamber emptied: ``collapsed``, ``collapsed_at`` [s]) and the summary of their windows; the
    annotations are the dataclass fields of the results that use it."""

    collapsed: str
    collapsed_at: float | None
    steps: int
    seconds: float

    @property
    def valid(self) -> bool:
        """Neither a temperature bound crossed nor a chamber's volume vanished."""
        return self.crossed_at is None and not self.collapsed

    @property
    def validity(self) -> str:
        """Why not valid (empty when valid)."""
        parts = [TemperatureBound.validity.fget(self), self.collapsed]  # type: ignore[attr-defined]
        return "; ".join(p for p in parts if p)

    def window_summary(self, frame) -> dict:
        """The first and last rows of ``frame`` (the result's ``to_pandas()``), the final thermal state (its
        ``t_`` columns), the validity and the integrator's effort."""
        first, last = frame.iloc[0].to_dict(), frame.iloc[-1].to_dict()
        return {
            "windows": len(frame),
            "first_window": {k: float(v) for k, v in first.items()},
            "final_window": {k: float(v) for k, v in last.items()},
            "final_thermal_state": {k: float(v) for k, v in last.items() if k.startswith("t_")},
            "valid": self.valid,
            "validity": self.validity,
            "max_temperature_crossed_at_s": self.crossed_at,
            "chamber_emptied_at_s": self.collapsed_at,
            "steps": self.steps,
            "seconds": self.seconds,
        }


@dataclass
class DriveResult(DriveWindows):
    """Per window of a long drive (SI arrays of equal length, one entry per window).

    Attributes
    ----------
    time : ndarray
        End of each window [s].
    body_accel_wk_rms : ndarray
        ISO 2631-1 W_k weighted body acceleration rms [m/s^2] (the filter run over the whole drive).
    wheel_load_ratio_rms : ndarray
        Standard deviation of the tire force over the static wheel load [-].
    ride_height : ndarray
        Mean body position over the wheel's from static equilibrium, :math:`-\\bar s` [m] (up positive).
    stroke_dynamic_rms : ndarray
        Standard deviation of the stroke in the window [m].
    mean_temperature, wall_temperature : ndarray
        Mean gas and wall temperature [K], windows x chambers (the wall: the ambient where it is held there).
    chamber_names : list of str
    walls : tuple of int
        The chambers whose wall stores heat.
    speed : float
        [m/s].
    duration : float
        [s].
    max_temperature : float
        Validity bound on the mean gas temperature [K].
    crossed_at : float or None
        End of the first window whose mean gas temperature exceeded it [s] (None: never).
    collapsed : str
        Where a chamber's volume vanished (its name and the end of that window; empty: never): the model
        has left its physical range there, and the windows from then on are no physical state.
    collapsed_at : float or None
        The end of that window [s] (None: never).
    air_mass : float
        The LFD's air mass at the start [kg].
    level_air_mass, level_air_fed : ndarray or None
        With a level controller: the mean air mass in each window and the net air mass fed by the end of it
        [kg] (None without one: the LFD is closed, its air mass ``air_mass`` throughout).
    steps : int
        Accepted integrator steps.
    seconds : float
        Wall time of the integration [s].

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")
    >>> d = asp.drive(car, asp.iso8608("B", 100.0, seed=1), 20.0, 4.0, every=2.0)
    >>> d.mean_temperature.shape, bool(np.all(np.abs(d.mean_temperature - 293.15) < 5.0))   # windows x chambers [K]
    ((2, 2), True)
    """

    time: np.ndarray = field(repr=False)
    body_accel_wk_rms: np.ndarray = field(repr=False)
    wheel_load_ratio_rms: np.ndarray = field(repr=False)
    ride_height: np.ndarray = field(repr=False)
    stroke_dynamic_rms: np.ndarray = field(repr=False)
    mean_temperature: np.ndarray = field(repr=False)
    wall_temperature: np.ndarray = field(repr=False)
    chamber_names: list
    walls: tuple
    speed: float
    duration: float
    max_temperature: float = MAX_TEMPERATURE
    crossed_at: float | None = None
    collapsed: str = ""
    collapsed_at: float | None = None
    air_mass: float = float("nan")
    level_air_mass: np.ndarray | None = field(default=None, repr=False)
    level_air_fed: np.ndarray | None = field(default=None, repr=False)
    steps: int = 0
    seconds: float = 0.0

    def to_pandas(self):
        """``duty.csv``: time_min, time_s, body_accel_wk_rms_m_s2, wheel_load_ratio_rms, ride_height_mm,
        stroke_dynamic_rms_mm, t_mean_<chamber>_k, and t_wall_<chamber>_k of the walls that store heat; with a level
        controller air_mass_g (the window's mean) and air_fed_g (by its end)."""
        import pandas as pd

        d = {
            "time_min": self.time / 60.0,
            "time_s": self.time,
            "body_accel_wk_rms_m_s2": self.body_accel_wk_rms,
            "wheel_load_ratio_rms": self.wheel_load_ratio_rms,
            "ride_height_mm": self.ride_height * 1e3,
            "stroke_dynamic_rms_mm": self.stroke_dynamic_rms * 1e3,
        }
        if self.level_air_mass is not None and self.level_air_fed is not None:
            d.update(air_mass_g=self.level_air_mass * 1e3, air_fed_g=self.level_air_fed * 1e3)
        return pd.DataFrame({**d, **self.temperature_columns()})

    def summary(self) -> dict:
        """The first and the last window and the final thermal state, in engineering units."""
        frame = self.to_pandas()
        first, last = frame.iloc[0].to_dict(), frame.iloc[-1].to_dict()
        return {
            "speed_km_h": self.speed * 3.6,
            "duration_s": self.duration,
            **self.window_summary(frame),
            "ride_height_change_mm": float(last["ride_height_mm"] - first["ride_height_mm"]),
            "air_mass_start_g": self.air_mass * 1e3,
            "air_mass_final_g": float(last.get("air_mass_g", self.air_mass * 1e3)),
            "level_control": self.level_air_mass is not None,
        }

    def plot(self, path=None, title=None):
        """Temperatures, ride height, comfort and road holding over the drive (``duty.png``)."""
        from ..plotting import _finish, new_figure, plot_temperatures

        fig, (a1, a2) = new_figure(1, 2, figsize=(10, 4))
        minutes = self.time / 60.0
        plot_temperatures(a1, self)
        a2.plot(minutes, self.ride_height * 1e3, color="C3", label="ride height change")
        a2.set_xlabel("time in min")
        a2.set_ylabel("ride height change in mm", color="C3")
        b2 = a2.twinx()
        b2.plot(minutes, self.body_accel_wk_rms, color="C0", label="W_k rms")
        b2.plot(minutes, self.wheel_load_ratio_rms, color="C2", label="wheel-load ratio rms")
        b2.set_ylabel("W_k rms in m/s^2, wheel-load ratio rms", color="C0")
        b2.legend(fontsize=8, loc="lower right")
        if title:
            fig.suptitle(title, fontsize=10)
        return _finish(fig, path)


def drive(
    car: QuarterCar,
    road: Road,
    speed: float,
    duration: float,
    *,
    every: float = 60.0,
    fs: float = DRIVE_OUTPUT_RATE,
    max_temperature: float = MAX_TEMPERATURE,
    progress: bool = False,
) -> DriveResult:
    r"""Drive ``car`` over ``road`` at ``speed`` for ``duration`` from static equilibrium, window by window.

    Parameters
    ----------
    car : QuarterCar
    road : Road
        Repeated back and forth where shorter than the drive (:func:`~airspring.vehicle.road.repeated`).
    speed : float
        [m/s], > 0.
    duration : float
        [s], at least one window.
    every : float
        Window length [s].
    fs : float
        Output rate [Hz] of the ride the windows are taken from.
    max_temperature : float
        Validity bound on the mean gas temperature [K]; the time it is first crossed is reported.
    progress : bool
        A progress bar on stderr (a terminal only).

    Returns
    -------
    DriveResult

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")
    >>> d = asp.drive(car, asp.iso8608("B", 100.0, seed=1), 20.0, 4.0, every=2.0)   # 4 s at 20 m/s, 2 windows
    >>> d.time.tolist(), d.valid, d.crossed_at
    ([2.0, 4.0], True, None)
    >>> [round(float(x), 3) for x in d.body_accel_wk_rms]                  # W_k weighted [m/s^2]
    [1.362, 2.167]
    """
    from scipy.signal import sosfilt

    from .comfort import weighting_filter
    from .dynamics import ride

    require_car(car)
    for name, value in (("speed", speed), ("duration", duration), ("every", every), ("fs", fs)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: expected a finite value > 0")
    if duration < every:
        raise ValueError(f"duration = {duration:g} s is shorter than one window (every = {every:g} s)")
    n_win = int(math.floor(duration / every + 1e-9))
    t_end = n_win * every
    r = ride(car, repeated(road, speed * t_end), speed, fs=fs, progress=progress, chunks=max(40, n_win))
    assert r.temperature is not None and r.wall_temperature is not None  # ride() fills them
    per = int(round(every * r.fs))
    wk = sosfilt(weighting_filter("Wk", r.fs), r.body_accel)
    sl = [slice(k * per + 1, (k + 1) * per + 1) for k in range(n_win)]
    static = r.static_wheel_load
    mean_t = np.array([r.temperature[s].mean(axis=0) for s in sl])
    hot = np.flatnonzero(mean_t.max(axis=1) > max_temperature)
    time = np.array([(k + 1) * every for k in range(n_win)])
    collapsed, collapsed_at = _collapsed(car, r.stroke + car.equilibrium_compression, sl, time)
    return DriveResult(
        time=time,
        body_accel_wk_rms=np.array([np.sqrt(np.mean(wk[s] ** 2)) for s in sl]),
        wheel_load_ratio_rms=np.array([np.std(r.wheel_load[s]) / static for s in sl]),
        ride_height=np.array([-np.mean(r.stroke[s]) for s in sl]),
        stroke_dynamic_rms=np.array([np.std(r.stroke[s]) for s in sl]),
        mean_temperature=mean_t,
        wall_temperature=np.array([r.wall_temperature[s].mean(axis=0) for s in sl]),
        chamber_names=car.lfd.chamber_names,
        walls=car.lfd.wall_chambers,
        speed=float(speed),
        duration=float(t_end),
        max_temperature=float(max_temperature),
        crossed_at=float(time[hot[0]]) if hot.size else None,
        collapsed=collapsed,
        collapsed_at=collapsed_at,
        air_mass=float(car.lfd.initial_masses().sum()),
        level_air_mass=None if r.air_mass is None else np.array([np.mean(r.air_mass[s]) for s in sl]),
        level_air_fed=None if r.air_fed is None else np.array([r.air_fed[s][-1] for s in sl]),
        steps=r.steps,
        seconds=r.seconds,
    )


def _collapsed(car, z, windows, time) -> tuple[str, float | None]:
    """Where the first chamber's volume fell below :data:`COLLAPSE_SHARE` of its volume at z = 0 over the
    compressions ``z`` [m] of the windows, and the end of that window [s] (``""``, None: never)."""
    for k, s in enumerate(windows):
        lo, hi = float(np.min(z[s])), float(np.max(z[s]))
        for c in car.lfd.chambers:
            if c.min_volume(lo, hi) < COLLAPSE_SHARE * c.volume:
                return (
                    f"chamber {c.name!r} down to less than {COLLAPSE_SHARE:.0%} of its volume in the window "
                    f"ending at t = {time[k]:.4g} s (compression {lo * 1e3:.4g} .. {hi * 1e3:.4g} mm): the "
                    "drive left the model's range there (a real strut meets its stop)"
                ), float(time[k])
    return "", None
