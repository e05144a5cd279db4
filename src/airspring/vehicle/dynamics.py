r"""The LFD in the car: a quarter car on a road (docs/model.md, section 11 "The vehicle").

Body mass :math:`M` above the LFD (gas force and every bellows element in parallel), wheel
mass :math:`m` below it, a tire spring :math:`k_t` with optional damping :math:`c_t` that lifts
off (the tire force never pulls). Positions from static equilibrium, upward positive; the
compression is :math:`z = z_{eq} + x_w - x_b` (``z > 0`` compresses the spring, as everywhere in
airspring); the *stroke* reported is :math:`x_w - x_b`, the compression from equilibrium.

.. math::
    M\ddot x_b = F(z, \dot z) - M g, \qquad
    m\ddot x_w = F_t - F(z, \dot z) - m g, \qquad
    F_t = \max\big(0, (M+m)g + k_t(u - x_w) + c_t(\dot u - \dot x_w)\big)

The same compiled gas and element kernels and integrator as the test rig run it
(:mod:`airspring.numerics.mechanics.quarter_car`); Jenkins elements stay exact per step.

* :func:`ride`: a ride over a road from static equilibrium (:class:`RideResult`);
* :func:`response`: the periodic steady state under a harmonic road :math:`u = a\sin 2\pi f t`
  over amplitudes x frequencies, by shooting, warm-started along frequency and parallel like
  :func:`~airspring.analysis.sweep.sweep` (:class:`ResponseResult`).

References
----------
docs/model.md, section 11 "The vehicle"; M. Mitschke, H. Wallentowitz, *Dynamik der Kraftfahrzeuge*,
Springer (the two-mass quarter-car model).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..analysis.energy import NoPeriodicState, no_periodic_state, period_balance
from ..analysis.harmonic import temperature_bound
from ..analysis.progress import ProgressBar
from ..analysis.thermal import MAX_TEMPERATURE
from ..excitation import Harmonic
from ..io.arguments import optional_workers, positive_numbers, real_number, whole_number
from ..numerics.kernels import output_fields
from ..numerics.shooting import floquet_multipliers, periodic_steady_state
from ..numerics.solve import IntegrationError, Stats, advance, rest_state, state_scales
from .car import STANDARD_GRAVITY, QuarterCar, require_car, settled_masses
from .road import require_road

if TYPE_CHECKING:
    from concurrent.futures import Executor

    import numpy.typing as npt
    import pandas as pd

    from .road import Road

__all__ = [
    "QuarterCar",
    "load_quarter_car",
    "settled_masses",
    "ride",
    "RideResult",
    "response",
    "ResponseResult",
    "STANDARD_GRAVITY",
    "RIDE_OUTPUT_RATE",
    "RIDE_RTOL",
    "RIDE_METHOD",
    "ride_solver",
    "COLLAPSE_SHARE",
    "chamber_emptied",
    "RESPONSE_SHOOTING_TOL",
    "first_harmonic",
    "linear_response",
    "RESPONSE_COLUMNS",
    "RideStopped",
    "MAX_RIDE_SAMPLES",
    "response_table",
]

#: relative tolerance of a ride: the comfort and road-holding numbers agree with rtol = 1e-9 to ~1e-5
#: (benchmarks/bench_vehicle.py prints the deviation); the rig's 1e-8 is for characteristics
RIDE_RTOL = 1e-6
#: the integrator of a ride where ``SolverOptions.method`` is ``"auto"``: the road enters the wheel's force
#: directly, so the solution is only as smooth as the road's spline between its knots; Rodas5P (order 5) takes a
#: third of Rodas4's steps there (docs/engine.md). The harmonic response keeps Rodas4: its shooting propagates
#: the variational equation over each step to second order, which Rodas5P's longer steps would blur.
RIDE_METHOD = "rodas5p"
#: output rate [Hz] of a ride (its default ``fs``): the time series and the comfort figures are sampled at it
RIDE_OUTPUT_RATE = 1000.0
#: most output samples of a ride (``fs`` x its duration; 83 min at 1 kHz): 5e6 samples of the 17 outputs of the
#: two-chamber car are 0.68 GB of float64
MAX_RIDE_SAMPLES = 5_000_000


def ride_solver(opts):
    """``opts`` with ``method = "auto"`` resolved to :data:`RIDE_METHOD` (an explicit method is kept)."""
    return replace(opts, method=RIDE_METHOD) if opts.method == "auto" else opts


#: largest step of a ride [s] (the road is resolved by the error control; this bounds the output interpolation)
MAX_STEP = 0.01


def load_quarter_car(path) -> QuarterCar:
    """A :class:`QuarterCar` from a TOML configuration with a ``[vehicle]`` table.

    Without ``pressure`` or ``load`` in ``[initial]`` the LFD is levelled on the body; with an
    explicit pressure the static equilibrium compression must exist (else a ConfigError).

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")      # levelled on the body
    >>> car.body_mass, car.wheel_mass, round(float(car.lfd.initial_pressure) * 1e-5, 3), round(car.static_wheel_load, 1)
    (600.0, 55.0, 8.355, 6423.4)
    """
    from .config import load_quarter_car as _load

    return _load(path)


# -- ride -------------------------------------------------------------------------------------------
@dataclass
class RideResult:
    """A ride of a :class:`QuarterCar` over a road (SI arrays, sampled at the constant rate ``fs``).

    Attributes
    ----------
    time : ndarray
        Output instants [s].
    road : ndarray
        Road height under the tire [m].
    body, wheel : ndarray
        Body and wheel positions from static equilibrium [m].
    stroke : ndarray
        :math:`x_w - x_b` [m].
    body_accel : ndarray
        Body acceleration [m/s^2].
    wheel_load : ndarray
        Tire force [N].
    tire_contact : ndarray of bool
        Whether the tire touches the road.
    static_wheel_load : float
        :math:`(M + m) g` [N].
    speed : float
        [m/s].
    energy : dict
        The terms of the energy balance [J] (:meth:`energy_balance`).
    steps, rejected, rhs_evaluations : int
        The integrator's accepted and rejected steps and right-hand-side evaluations.
    seconds : float
        Wall time of the integration [s].
    temperature, wall_temperature : ndarray, optional
        Mean gas and wall temperature [K] per output instant and chamber (the wall: the ambient where it is
        held there).
    valve_area, valve_command : ndarray, optional
        Area and commanded area [m^2] of each controlled valve per output instant (one column per controller of
        the LFD, :mod:`airspring.physics.control`).
    controlled_valves : tuple of int
        The indices of the valves those columns belong to.
    body_velocity, wheel_velocity : ndarray, optional
        [m/s], upward positive (what a valve controller measures).
    emptied : str
        ``""``, or where a chamber went below :data:`COLLAPSE_SHARE` of its volume (:func:`chamber_emptied`): the
        ride left the model's range there and is not physically valid.
    emptied_at : float or None
        The first output instant [s] that happened at (None: never).
    air_mass : ndarray, optional
        The LFD's air mass [kg] per output instant (a level controller's, :mod:`airspring.physics.level`;
        None without one: the LFD is closed, its air mass that at the start).
    level_height, level_flow, air_fed : ndarray, optional
        A level controller's filtered height [m], its commanded net mass flow [kg/s] (fill positive) and the
        net air mass it fed [kg] per output instant.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")
    >>> r = asp.ride(car, asp.bump(0.5, 0.02, start=1.0, run_out=4.0), 10.0)   # 20 mm bump at 10 m/s
    >>> r.valid, round(r.static_wheel_load), bool(np.allclose(r.stroke, r.wheel - r.body))   # -, N, m
    (True, 6423, True)
    >>> round(float(r.wheel_load.max() / r.static_wheel_load), 2)        # peak tire force over the static load
    1.63
    """

    time: np.ndarray = field(repr=False)
    road: np.ndarray = field(repr=False)
    body: np.ndarray = field(repr=False)
    wheel: np.ndarray = field(repr=False)
    stroke: np.ndarray = field(repr=False)
    body_accel: np.ndarray = field(repr=False)
    wheel_load: np.ndarray = field(repr=False)
    tire_contact: np.ndarray = field(repr=False)
    static_wheel_load: float
    speed: float
    energy: dict = field(default_factory=dict)
    steps: int = 0
    rejected: int = 0
    rhs_evaluations: int = 0
    seconds: float = 0.0
    temperature: np.ndarray | None = field(default=None, repr=False)
    wall_temperature: np.ndarray | None = field(default=None, repr=False)
    valve_area: np.ndarray | None = field(default=None, repr=False)
    valve_command: np.ndarray | None = field(default=None, repr=False)
    controlled_valves: tuple = ()
    body_velocity: np.ndarray | None = field(default=None, repr=False)
    wheel_velocity: np.ndarray | None = field(default=None, repr=False)
    air_mass: np.ndarray | None = field(default=None, repr=False)
    level_height: np.ndarray | None = field(default=None, repr=False)
    level_flow: np.ndarray | None = field(default=None, repr=False)
    air_fed: np.ndarray | None = field(default=None, repr=False)
    emptied: str = ""
    emptied_at: float | None = None

    @property
    def valid(self) -> bool:
        """Whether every chamber kept more than :data:`COLLAPSE_SHARE` of its volume over the ride."""
        return not self.emptied

    @property
    def fs(self) -> float:
        """Output sampling rate [Hz]."""
        return float((len(self.time) - 1) / (self.time[-1] - self.time[0]))

    def to_pandas(self):
        """``time_s, road_mm, body_mm, wheel_mm, stroke_mm, body_accel_m_s2, wheel_load_n, tire_contact``, then per
        controlled valve ``k`` its area and commanded area ``valve<k>_area_mm2``, ``valve<k>_command_mm2``; with a
        level controller ``level_height_mm`` (its filtered height), ``level_flow_g_s`` (its net mass flow, fill
        positive), ``air_mass_g`` and ``air_fed_g``."""
        import pandas as pd

        cols = {
            "time_s": self.time,
            "road_mm": self.road * 1e3,
            "body_mm": self.body * 1e3,
            "wheel_mm": self.wheel * 1e3,
            "stroke_mm": self.stroke * 1e3,
            "body_accel_m_s2": self.body_accel,
            "wheel_load_n": self.wheel_load,
            "tire_contact": self.tire_contact.astype(int),
        }
        for j, k in enumerate(self.controlled_valves):
            cols[f"valve{k}_area_mm2"] = self.valve_area[:, j] * 1e6
            cols[f"valve{k}_command_mm2"] = self.valve_command[:, j] * 1e6
        if self.air_mass is not None:
            cols["level_height_mm"] = self.level_height * 1e3
            cols["level_flow_g_s"] = self.level_flow * 1e3
            cols["air_mass_g"] = self.air_mass * 1e3
            cols["air_fed_g"] = self.air_fed * 1e3
        return pd.DataFrame(cols)

    def summary(self) -> dict:
        r"""Comfort and road holding of the ride, with the integrator's effort.

        ``body_accel_rms_m_s2``, ``body_accel_wk_rms_m_s2`` (ISO 2631-1 W_k weighted,
        :func:`airspring.vehicle.comfort.weighted_rms`), ``wheel_load_ratio_rms`` (standard deviation of
        the tire force over the static wheel load), ``stroke_rms_mm`` (the rms of the stroke from
        static equilibrium: the mean drift and the dynamic stroke together,
        :math:`\sqrt{\bar s^2 + \sigma_s^2}`), ``stroke_mean_drift_mm`` (:math:`\bar s`, the mean
        stroke from equilibrium: where the gas heats over the ride, the body lifts),
        ``stroke_dynamic_rms_mm`` (:math:`\sigma_s`, the standard deviation of the stroke about its
        mean), ``lift_off_fraction`` (of the samples), ``energy_residual_rel`` (energy balance closure); with a
        level controller ``air_mass_start_g``, ``air_mass_end_g`` (the LFD's air mass at the first and the last
        instant).
        """
        from .comfort import weighted_rms

        e = self.energy
        return {
            "speed_km_h": self.speed * 3.6,
            "duration_s": float(self.time[-1] - self.time[0]),
            "body_accel_rms_m_s2": float(np.sqrt(np.mean(self.body_accel**2))),
            "body_accel_wk_rms_m_s2": weighted_rms(self.body_accel, self.fs, "Wk"),
            "wheel_load_ratio_rms": float(np.std(self.wheel_load) / self.static_wheel_load),
            "stroke_rms_mm": float(np.sqrt(np.mean(self.stroke**2)) * 1e3),
            "stroke_mean_drift_mm": float(np.mean(self.stroke) * 1e3),
            "stroke_dynamic_rms_mm": float(np.std(self.stroke) * 1e3),
            "lift_off_fraction": float(np.mean(~self.tire_contact)),
            "energy_residual_rel": float(e.get("residual_j", np.nan) / max(abs(e.get("road_work_j", 0.0)), 1e-300)),
            "steps": self.steps,
            "rejected": self.rejected,
            "rhs_evaluations": self.rhs_evaluations,
            "seconds": self.seconds,
            **(
                {}
                if self.air_mass is None
                else {
                    "air_mass_start_g": float(self.air_mass[0] * 1e3),
                    "air_mass_end_g": float(self.air_mass[-1] * 1e3),
                }
            ),
        }

    def energy_balance(self) -> dict:
        r"""The energy balance of the ride [J] (exact up to the integration error):

        .. math:: W_{road} = \Delta E_{kin} + \Delta E_{grav} + W_{tire} + W_{LFD}

        ``road_work_j`` :math:`\int F_t\dot u\,dt`; ``kinetic_j``, ``gravity_j`` their changes;
        ``tire_work_j`` :math:`\int F_t(\dot u - \dot x_w)dt` (the change of the tire's spring energy
        plus its damping); ``lfd_work_j`` :math:`\int F\dot z\,dt` split into ``gas_work_j``
        (:math:`= \Delta U + p_a\Delta V - Q_{in}` when bearing and displacement areas agree) and
        ``elements_work_j``; ``gas_energy_change_j`` :math:`\Delta U`, ``heat_in_j`` :math:`Q_{in}`;
        ``residual_j`` the left side minus the right side. With a level controller ``enthalpy_in_j``, the
        enthalpy :math:`H_{fed}` its air carried in (then :math:`\Delta U = W_{pV} + Q_{in} + H_{fed}`), and
        ``air_fed_kg``.
        """
        return dict(self.energy)

    def plot(self, path=None, title=None):
        """Welch PSDs (scipy.signal.welch) of the body acceleration and the wheel load; returns the Figure."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from scipy import signal

        fs = self.fs
        nper = int(min(len(self.time), max(256, 2 ** int(np.log2(max(len(self.time) // 8, 2))))))
        fa, pa = signal.welch(self.body_accel, fs=fs, nperseg=nper)
        fw, pw = signal.welch(self.wheel_load, fs=fs, nperseg=nper)
        fig = Figure(figsize=(8, 6))
        FigureCanvasAgg(fig)
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        ax1.loglog(fa[1:], pa[1:])
        ax1.set_ylabel("body acceleration PSD [(m/s²)²/Hz]")
        ax2.loglog(fw[1:], pw[1:])
        ax2.set_ylabel("wheel load PSD [N²/Hz]")
        ax2.set_xlabel("frequency [Hz]")
        for ax in (ax1, ax2):
            ax.grid(True, which="both", alpha=0.3)
        fig.suptitle(title or f"quarter car ride at {self.speed * 3.6:.4g} km/h (Welch PSD)")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


class RideStopped(RuntimeError):
    """A ride the integrator could not carry to the end of the road (a chamber volume vanished, mostly).

    Attributes
    ----------
    message : str
        Why the ride stopped.
    time : float
        Where the ride stopped [s] (the last instant integrated).
    stroke : float
        The stroke from equilibrium there [m] (at the last output sample).
    result : RideResult or None
        The ride up to ``time`` (None when fewer than two output samples were reached).

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car_optimized.toml")
    >>> try:
    ...     asp.ride(car, asp.bump(0.5, 0.5), 30 / 3.6)                 # a 0.5 m high bump at 30 km/h
    ... except asp.RideStopped as e:
    ...     stopped = e
    >>> "a chamber volume vanishes" in str(stopped), bool(stopped.result.time[-1] <= stopped.time)   # the ride so far
    (True, True)
    >>> bool(stopped.stroke == stopped.result.stroke[-1])                # [m], at the last output sample
    True
    """

    def __init__(self, message: str, time: float, stroke: float, result: RideResult | None):
        super().__init__(message)
        self.time, self.stroke, self.result = float(time), float(stroke), result


def _road_excitation(road, speed):
    require_road(road)
    speed = real_number(speed, "speed", "m/s", minimum=0.0)
    exc = road.excitation(speed)
    duration = float(road.length) / speed
    if not duration > 0:
        raise ValueError(f"road length {road.length} m: expected a positive length")
    return exc, duration


def ride(
    car: QuarterCar,
    road: Road,
    speed: float,
    *,
    t_out: npt.ArrayLike | None = None,
    fs: float = RIDE_OUTPUT_RATE,
    progress: bool = False,
    rtol: float | None = None,
    chunks: int = 40,
) -> RideResult:
    r"""Ride ``car`` over ``road`` at ``speed`` [m/s] from static equilibrium.

    Parameters
    ----------
    car : QuarterCar
    road : object
        Anything with ``.excitation(speed_m_s)`` returning a :class:`~airspring.excitation.Harmonic`
        or :class:`~airspring.excitation.Sampled` of the road height [m] over time [s], and
        ``.length`` [m] (the roads of :mod:`airspring.vehicle.road`).
    speed : float
        [m/s], > 0.
    t_out : ndarray, optional
        Output instants [s], equally spaced from 0; default ``fs`` per second over the road.
    fs : float
        Output rate [Hz] when ``t_out`` is not given.
    progress : bool
        A progress bar on stderr (a terminal only); the ride is integrated in ``chunks`` calls
        of the compiled integrator (no Python per step).
    rtol : float, optional
        Relative tolerance of the integration, default :data:`RIDE_RTOL`; the absolute
        tolerances are ``rtol / 100`` of the state scales (as the LFD's 1e-8 / 1e-10).
    chunks : int
        Calls of the compiled integrator the ride is split into (the progress bar's steps).

    Returns
    -------
    RideResult
        The histories (SI) of the road, body and wheel [m], the body's acceleration [m/s^2] and the tire force [N],
        with the integrator's effort.

    Examples
    --------
    >>> import numpy as np
    >>> from airspring.excitation import Sampled
    >>> class Bump:                       # a 1-cos bump, 20 mm high and 0.5 m long, 10 m of road
    ...     length = 10.0
    ...     def excitation(self, v):
    ...         x = np.linspace(0, self.length, 2001)
    ...         h = np.where((x > 2) & (x < 2.5), 0.01 * (1 - np.cos(2 * np.pi * (x - 2) / 0.5)), 0.0)
    ...         return Sampled(x / v, h)
    >>> r = ride(load_quarter_car("examples/quarter_car.toml"), Bump(), 10.0)
    >>> bool(r.summary()["wheel_load_ratio_rms"] > 0)
    True
    """
    require_car(car)
    exc, duration = _road_excitation(road, speed)
    car = car.replace(lfd=car.lfd.at_speed(speed))  # walls cooled by the air stream of this speed
    if t_out is None:
        fs = real_number(fs, "fs", "Hz", minimum=0.0)
        n_out = duration * fs + 1
        if n_out > MAX_RIDE_SAMPLES:
            raise ValueError(
                f"fs = {fs:g} Hz over the {duration:.6g} s of the ride: {n_out:.4g} output samples, "
                f"more than the bound {MAX_RIDE_SAMPLES:.3g} (MAX_RIDE_SAMPLES); lower fs or shorten "
                f"the road"
            )
        t_out = np.arange(int(np.floor(duration * fs)) + 1) / fs
    t_out = np.asarray(t_out, float)
    if t_out.ndim != 1 or len(t_out) < 2 or np.any(np.diff(t_out) <= 0) or t_out[0] < 0:
        raise ValueError("t_out: expected at least 2 strictly increasing output instants >= 0 s")
    P = car.pack(exc)
    lfd, opts = car.lfd, ride_solver(car.lfd.solver)
    lay = P.layout
    lo, hi = exc.range
    scales = state_scales(lfd, P, max(hi - lo, 1e-3))
    rtol = RIDE_RTOL if rtol is None else float(rtol)
    if not 0 < rtol < 1:
        raise ValueError(f"rtol = {rtol}: expected a relative tolerance in (0, 1)")
    atol = rtol / 100 * scales
    z_eq = car.equilibrium_compression
    y = _rest(car, P, z_eq)
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = z_eq
    stats = Stats()
    t_end = float(t_out[-1])
    edges = np.linspace(0.0, t_end, max(1, int(chunks)) + 1)
    first = np.searchsorted(t_out, edges, side="right")  # t_out[:first[k]] <= edges[k]
    first[0] = 0
    # the steps land on the road's breakpoints (a spline's knots: its third derivative jumps there), not on
    # its turning points: those are no turning points of the stroke (which are not known in advance); the
    # Jenkins histories are updated exactly at the end of every accepted step
    stops = exc.breakpoints(0.0, t_end)
    out = np.empty((len(t_out), P.n_outputs))
    h = min(1e-3, t_end / 100)
    bar = ProgressBar(progress, len(edges) - 1, "ride")
    t0 = _time.perf_counter()
    y0 = y.copy()
    run = dict(P=P, hist=hist, rtol=rtol, atol=atol, stops=stops, opts=opts, stats=stats, t_out=t_out, out=out)
    stopped = None
    try:
        for k, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            st = stops[(stops > a) & (stops <= b)]
            saved_y, saved_hist = y.copy(), hist.copy()
            try:
                y, out[first[k] : first[k + 1]], h = advance(
                    P,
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
                )
            except IntegrationError as exc:  # find the last output sample it reaches, one sample at a time
                hist[:] = saved_hist
                rows, y, t_reached, h, failed = _sample_by_sample(run, saved_y, a, first[k], first[k + 1], h)
                if failed:
                    stopped = (exc, rows, t_reached)
                    break
            bar.advance(1)
    finally:
        bar.close()
    secs = _time.perf_counter() - t0
    n = len(t_out) if stopped is None else stopped[1]
    cols = output_fields(out[:n], P.n, P.mode, P.n_control, P.n_level)
    emptied, emptied_at = chamber_emptied(lfd, cols["z"], t_out[:n])
    result = (
        None
        if n < 2
        else RideResult(
            time=t_out[:n],
            road=cols["road"],
            body=cols["body"],
            wheel=cols["wheel"],
            stroke=cols["z"] - z_eq,
            body_accel=cols["body_accel"],
            wheel_load=cols["tire_force"],
            tire_contact=cols["tire_contact"] > 0.5,
            static_wheel_load=car.static_wheel_load,
            speed=float(speed),
            energy=_energy(car, lay, y0, y, cols, z_eq),
            steps=stats.accepted,
            rejected=stats.rejected,
            rhs_evaluations=stats.rhs_evaluations,
            seconds=secs,
            temperature=cols["temperature"],
            wall_temperature=cols["wall_temperature"],
            valve_area=cols.get("valve_area"),
            valve_command=cols.get("valve_command"),
            controlled_valves=tuple(c.valve for c in car.lfd.controls),
            body_velocity=cols["body_velocity"],
            wheel_velocity=cols["wheel_velocity"],
            air_mass=cols.get("air_mass"),
            level_height=cols.get("level_height"),
            level_flow=cols.get("level_flow"),
            air_fed=cols.get("air_fed"),
            emptied=emptied,
            emptied_at=emptied_at,
        )
    )
    if stopped is not None:
        raise _stopped(car, stopped, cols, z_eq, t_end, result)
    assert result is not None  # not stopped: every one of the >= 2 instants of t_out (checked above) is computed
    return result


#: a chamber below this share of its volume at z = 0 has left the model's range (its pressure is unbounded)
COLLAPSE_SHARE = 0.02


def chamber_emptied(lfd, z, time) -> tuple[str, float | None]:
    """Where a chamber's volume first fell below :data:`COLLAPSE_SHARE` of its volume at z = 0.

    Parameters
    ----------
    lfd : LFD
        The strut.
    z : ndarray
        Its compression [m] at the instants ``time``.
    time : ndarray
        [s].

    Returns
    -------
    message : str
        ``""`` when no chamber did, else which chamber, when and at what compression.
    time : float or None
        The first instant [s] it did (None: never).
    """
    z = np.asarray(z, float)
    first, name = None, ""
    for c in lfd.chambers:
        low = np.flatnonzero(c.volume_at(z) < COLLAPSE_SHARE * c.volume)
        if low.size and (first is None or low[0] < first):
            first, name = int(low[0]), c.name
    if first is None:
        return "", None
    return (
        f"chamber {name!r} down to less than {COLLAPSE_SHARE:.0%} of its volume at t = {time[first]:.6g} s "
        f"(compression {z[first] * 1e3:.4g} mm): the ride left the model's range there (a real strut meets its "
        "stop)"
    ), float(time[first])


def _sample_by_sample(run, y, a, lo, hi, h):
    """Integrate the output samples ``lo:hi`` from the state ``y`` at ``a``, one sample at a time.

    Returns (rows done, state, time reached, step, whether it failed): a chunk the integrator failed
    on is integrated again up to its last output sample it can reach.
    """
    t_out, out, P = run["t_out"], run["out"], run["P"]
    start, t_prev = lo, a
    for i in [i for i in range(lo, hi) if t_out[i] > a]:
        st = run["stops"][(run["stops"] > t_prev) & (run["stops"] <= t_out[i])]
        try:
            y_new, out[start : i + 1], h = advance(
                P,
                run["hist"],
                y.copy(),
                t_prev,
                t_out[i],
                run["rtol"],
                run["atol"],
                h,
                MAX_STEP,
                st,
                t_out=t_out[start : i + 1],
                max_steps=run["opts"].max_steps,
                method=run["opts"].method,
                stats=run["stats"],
            )
        except IntegrationError:
            return start, y, t_prev, h, True
        y, start, t_prev = y_new, i + 1, float(t_out[i])
    return start, y, t_prev, h, False


def _stopped(car, stopped, cols, z_eq, t_end, result) -> RideStopped:
    """The :class:`RideStopped` of a ride the integrator failed on: when, the stroke there, the emptiest chamber."""
    exc, rows, t_reached = stopped
    z = float(cols["z"][-1]) if rows else z_eq
    left = [(c.volume_at(z) / c.volume, c.name) for c in car.lfd.chambers]
    frac, name = min(left)
    why = (
        f"chamber {name!r} is down to {frac * 100:.3g} % of its volume there: a chamber volume vanishes "
        f"(reduce the road's height or the speed, or enlarge the chamber)"
        if frac < 0.05
        else f"the emptiest chamber, {name!r}, still has {frac * 100:.3g} % of its volume"
    )
    return RideStopped(
        f"the ride stopped at t = {t_reached:.6g} s of {t_end:.6g} s ({exc}): stroke "
        f"{(z - z_eq) * 1e3:.4g} mm from equilibrium (compression {z * 1e3:.4g} mm) at the last "
        f"output sample; {why}",
        t_reached,
        z - z_eq,
        result,
    )


def _rest(car, P, z_eq):
    """The state at static equilibrium: gas settled at z_eq (:func:`settled_masses`), bodies at rest, no stress."""
    y = rest_state(car.lfd, P)
    lay = P.layout
    m = settled_masses(car.lfd, z_eq)
    y[lay["mass"]] = m
    y[lay["energy"]] = m * car.lfd.gas.cv * car.lfd.initial_temperature
    if car.lfd.level_control is not None:
        y[lay["level"].start] = -z_eq  # the level controller's filtered height, settled at the static equilibrium
    return y


def _energy(car, lay, y0, y1, cols, z_eq) -> dict:
    """Terms of the energy balance between the states ``y0`` and ``y1`` (see :meth:`RideResult.energy_balance`)."""
    M, m, g = car.body_mass, car.wheel_mass, car.gravity
    xb0, vb0, xw0, vw0 = y0[lay["mechanics"]]
    xb1, vb1, xw1, vw1 = y1[lay["mechanics"]]
    kin = 0.5 * M * (vb1**2 - vb0**2) + 0.5 * m * (vw1**2 - vw0**2)
    grav = g * (M * (xb1 - xb0) + m * (xw1 - xw0))
    w_road, w_tire = float(y1[lay["w_road"]]), float(y1[lay["w_tire"]])
    w_gas, w_el = float(y1[lay["w_gas"]]), float(y1[lay["w_elements"]])
    du = float(y1[lay["energy"]].sum() - y0[lay["energy"]].sum())
    return {
        "road_work_j": w_road,
        "kinetic_j": float(kin),
        "gravity_j": float(grav),
        "tire_work_j": w_tire,
        "lfd_work_j": w_gas + w_el,
        "gas_work_j": w_gas,
        "elements_work_j": w_el,
        "gas_energy_change_j": du,
        "heat_in_j": float(y1[lay["q_in"]]),
        "volume_work_j": float(y1[lay["w_pv"]]),
        "residual_j": float(w_road - (kin + grav + w_tire + w_gas + w_el)),
        **_level_energy(lay, y1),
    }


def _level_energy(lay, y1) -> dict:
    """A level controller's enthalpy and air mass fed [J, kg] (none without one)."""
    level = lay["level"]
    if level.stop == level.start:
        return {}
    from ..numerics.blocks import LEVEL_STATES

    return {
        "enthalpy_in_j": float(y1[level.start + LEVEL_STATES.index("enthalpy_fed")]),
        "air_fed_kg": float(y1[level.start + LEVEL_STATES.index("air_fed")]),
    }


# -- harmonic road response ---------------------------------------------------------------------------
#: the columns every response table starts with
RESPONSE_COLUMNS = (
    "road_amplitude_mm",
    "frequency_hz",
    "body_gain",
    "wheel_gain",
    "stroke_gain",
    "wheel_load_ratio",
    "body_accel_m_s2",
    "converged",
)
#: convergence of the periodic state: largest residual of the period map relative to the state scales
#: (positions: the road amplitude). Measured on 2 x 13 points (0.3 and 1 mm, 0.5-30 Hz) against rtol
#: 1e-10: at 1e-6 the first harmonics scatter by up to 1.2e-5 with where Newton stops (the body moves
#: 0.4 % of the road at 30 Hz, so 1e-6 of the road is 2.5e-4 of it); at 3e-7 they are within 1.1e-6,
#: the floor of the integration at rtol 1e-8, for 20 % more time; 1e-7 is no better (1.06e-6) at twice it
#: The same with Jenkins (friction) elements in the bellows: it had to be 1e-6 there (the shooting stalled
#: at 3.5e-7 .. 8.3e-7) until the steps landed on the stroke's turning points and the elements' slip onsets;
#: since, three friction cars converge at the same points with 3e-7 as with 1e-6 (2 x 13 points each)
RESPONSE_SHOOTING_TOL = 3e-7
#: Jenkins elements: passes of (shooting, one period with the histories) until the forces at t = 0
#: repeat after a period to JENKINS_TOL of the largest force (or 1 N). A stroke error of
#: RESPONSE_SHOOTING_TOL x the amplitude moves a stuck element's force by k times that, ~1e-5 of its
#: slip force in the cases tested: 1e-4 sits above that noise
JENKINS_PASSES, JENKINS_TOL = 6, 1e-4
#: samples of the recorded period (first harmonics by the DFT of one period: exact for band-limited signals)
RESPONSE_SAMPLES = 128


def first_harmonic(x, axis=0):
    r"""Complex first-harmonic amplitude :math:`X_1 = \frac{2}{N}\sum_k x_k e^{-2\pi i k/N}` of one period of samples.

    For :math:`x = A\sin(\omega t + \varphi)` sampled at :math:`t_k = kT/N`, :math:`|X_1| = A`.
    """
    x = np.asarray(x, float)
    n = x.shape[axis]
    w = np.exp(-2j * np.pi * np.arange(n) / n)
    return 2.0 / n * np.tensordot(w, x, axes=([0], [axis]))


def _response_point(car, amplitude, f, x_guess=None, warmup=None, max_temperature=MAX_TEMPERATURE):
    """Periodic steady state of ``car`` under ``u = amplitude sin(2 pi f t)`` -> (row, state)."""
    exc = Harmonic(amplitude, f)
    P = car.pack(exc)
    lfd = car.lfd
    opts = replace(lfd.solver, shooting_tol=max(lfd.solver.shooting_tol, RESPONSE_SHOOTING_TOL))
    if warmup is not None:
        opts = replace(opts, warmup_cycles=int(warmup))
    lay = P.layout
    scales = state_scales(lfd, P, amplitude)
    z_eq = car.equilibrium_compression
    y_rest = _rest(car, P, z_eq)
    T = exc.period
    t_out = np.arange(RESPONSE_SAMPLES) * T / RESPONSE_SAMPLES
    stats = Stats()
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = z_eq
    im = lay["mechanics"].start
    origin = _Origin(z_eq, im)
    atol = opts.atol * scales
    stops = exc.stops(0.0, T)
    if P.nj and x_guess is None:
        # Jenkins histories near their periodic loop: run the warm-up cycles once with the histories
        nw = max(opts.warmup_cycles, 2)
        y_w, _, _ = advance(
            P,
            hist,
            y_rest,
            0.0,
            nw * T,
            opts.rtol,
            atol,
            T / 50,
            T / 4,
            exc.stops(0.0, nw * T),
            stats=stats,
            method=opts.method,
        )
        x_guess = y_w[: lay["n_dynamic"]]
    sh = periodic_steady_state(P, hist, y_rest, T, stops, scales, opts, t_out, x_guess, stats, origin)
    if not sh.converged and x_guess is not None and not P.nj:
        sh = periodic_steady_state(P, hist, y_rest, T, stops, scales, opts, t_out, stats=stats, origin=origin)
    hist_ok = True
    for _ in range(JENKINS_PASSES if P.nj else 0):  # the Jenkins forces at t = 0 must be those at t = T
        h_end = hist.copy()
        h_end[P.nj] = origin(sh.x)
        y = y_rest.copy()
        y[: lay["n_dynamic"]] = sh.x
        advance(P, h_end, y, 0.0, T, opts.rtol, atol, T / 50, T / 4, stops, stats=stats, method=opts.method)
        scale = max(1.0, float(np.max(np.abs(h_end[: P.nj]))))
        hist_ok = bool(np.max(np.abs(h_end[: P.nj] - hist[: P.nj])) <= JENKINS_TOL * scale)
        if hist_ok and sh.converged:
            break
        hist = h_end
        sh = periodic_steady_state(P, hist, y_rest, T, stops, scales, opts, t_out, sh.x, stats, origin)
    cols = output_fields(sh.out, P.n, P.mode, P.n_control)
    g = car.static_wheel_load
    fb, fw = first_harmonic(cols["body"]), first_harmonic(cols["wheel"])
    fz = first_harmonic(cols["z"])
    ft = first_harmonic(cols["tire_force"])
    fa = first_harmonic(cols["body_accel"])
    balance = period_balance(lfd, lay, sh.y_end, cols["z"], cols["pressure"], sh.residual)
    converged = bool(sh.converged and hist_ok and balance.ok)
    valid, validity = _validity(lfd, P, sh, cols, converged, max_temperature)
    if sh.converged and not hist_ok:
        validity = validity.replace("not a periodic state", "the Jenkins histories do not repeat after a period")
    elif sh.converged and not balance.ok:
        validity = validity.replace("not a periodic state", balance.text())
    row = {
        "road_amplitude_mm": amplitude * 1e3,
        "frequency_hz": float(f),
        "body_gain": abs(fb) / amplitude,
        "wheel_gain": abs(fw) / amplitude,
        "stroke_gain": abs(fz) / amplitude,
        "wheel_load_ratio": abs(ft) / g,
        "body_accel_m_s2": abs(fa),
        "converged": converged,
        "valid": valid,
        "validity": validity,
        **{f"t_mean_{name}_k": float(t) for name, t in zip(lfd.chamber_names, cols["temperature"].mean(axis=0))},
        "wd_lfd_j": float(sh.y_end[P.layout["w_gas"]] + sh.y_end[P.layout["w_elements"]]),
        "body_phase_deg": float(np.degrees(np.angle(fb / -1j))),
        "stroke_amplitude_mm": abs(fz) * 1e3,
        "wheel_load_min_n": float(cols["tire_force"].min()),
        "lift_off": bool(np.any(cols["tire_contact"] < 0.5)),
        "jenkins_repeat": hist_ok,
        "floquet_multiplier": (
            float(np.abs(floquet_multipliers(sh.jacobian, P.n, P.heat_exchange == 0.0)).max())
            if converged
            else float("nan")
        ),
        "residual": sh.residual,
        **balance.summary(),
        "iterations": sh.iterations,
        "periods": sh.periods,
        "steps": stats.accepted,
    }
    return row, (sh.x.copy() if converged else None)


def _validity(lfd, P, sh, cols, converged, max_temperature) -> tuple[bool, str]:
    """``(valid, reason)`` of a periodic state of the quarter car: converged, and physically possible by the
    checks of the rig (:func:`~airspring.analysis.thermal.check_validity`: positive temperatures, pressures and
    masses, the LFD dissipating, a mean gas temperature below ``max_temperature`` [K])."""
    from ..analysis.thermal import check_validity, wd_roundoff

    lay = P.layout
    wd_gas, wd_el = float(sh.y_end[lay["w_gas"]]), float(sh.y_end[lay["w_elements"]])
    stroke = 0.5 * float(np.ptp(cols["z"]))
    force = float(np.max(np.abs(cols["force"])))
    ok, why = check_validity(
        lfd,
        temperature=cols["temperature"],
        pressure=cols["pressure"],
        mean_temperature=cols["temperature"].mean(axis=0),
        masses=(sh.x[lay["mass"]], sh.y_end[lay["mass"]]),
        wd_parts={"": wd_gas + wd_el, "_gas": wd_gas, "_bellows": wd_el},
        roundoff=wd_roundoff(stroke, force),
        periodic=True,
        max_temperature=max_temperature,
    )
    if not converged:
        return False, "not converged: not a periodic state" + (f"; {why}" if why else "")
    return bool(ok), why


class _Origin:
    """Compression at t = 0 of the quarter car's periodic state ``x``: :math:`z_{eq} + x_w - x_b` (picklable)."""

    def __init__(self, z_eq, im):
        self.z_eq, self.im = z_eq, im

    def __call__(self, x):
        return self.z_eq + float(x[self.im + 2] - x[self.im])


def _warm(car):
    """Load the compiled kernels in this process (forked workers inherit them): a few steps of a ride."""
    exc = Harmonic(1e-4, 1.0)
    P = car.pack(exc)
    y = _rest(car, P, car.equilibrium_compression)
    advance(
        P,
        np.zeros(P.nj + 1),
        y,
        0.0,
        1e-3,
        1e-6,
        1e-6 * state_scales(car.lfd, P),
        1e-4,
        1e-3,
        np.zeros(0),
        t_out=np.array([0.0, 1e-3]),
    )


def _response_solve(car, amplitude, warmup, max_temperature, f, x_guess):
    return _response_point(car, amplitude, f, x_guess, warmup, max_temperature)


def _response_chain(car, amplitude, frequencies, warmup, max_temperature=MAX_TEMPERATURE):
    """Worker: one warm-started chain of frequencies (:func:`~airspring.analysis.sweep.warm_chain`)."""
    from functools import partial

    from ..analysis.sweep import warm_chain

    return warm_chain(
        partial(_response_solve, car, amplitude, warmup, max_temperature),
        frequencies,
        2 * car.lfd.n_chambers,
        partial(_response_base, amplitude),
    )


def _response_base(amplitude, f):
    return {"road_amplitude_mm": amplitude * 1e3, "frequency_hz": f}


@dataclass
class ResponseResult:
    """The harmonic road response table (one row per road amplitude and frequency) with its plot.

    Attributes
    ----------
    table : pandas.DataFrame
        The columns of :func:`response` (its Returns).

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")
    >>> r = asp.response(car, [1e-3], [0.5, 1.0, 12.0], workers=1, progress=False)
    >>> r.all_converged, r.table["body_gain"].round(2).tolist()    # |x_b / u| [-]: body mode, isolated at 12 Hz
    (True, [1.25, 1.43, 0.09])
    """

    table: pd.DataFrame

    def to_pandas(self):
        return self.table

    @property
    def all_converged(self) -> bool:
        return bool(self.table["converged"].all())

    def summary(self) -> dict:
        """Per road amplitude: the largest wheel-load ratio and body gain and their frequencies; convergence."""
        out: dict[str, int | dict[str, float]] = {
            "points": int(len(self.table)),
            "converged": int(self.table["converged"].sum()),
            "valid": int(self.table["valid"].sum()),
        }
        for a, g in self.table.groupby("road_amplitude_mm", sort=False):
            g = g[g["valid"]]
            if len(g):
                k, b = g["wheel_load_ratio"].idxmax(), g["body_gain"].idxmax()
                out[f"{a:g}mm"] = {
                    "wheel_load_ratio_max": float(g.loc[k, "wheel_load_ratio"]),
                    "wheel_load_ratio_max_hz": float(g.loc[k, "frequency_hz"]),
                    "body_gain_max": float(g.loc[b, "body_gain"]),
                    "body_gain_max_hz": float(g.loc[b, "frequency_hz"]),
                }
        return out

    def plot(self, path=None, title=None):
        """Body, wheel and stroke transmissibilities and the wheel-load ratio over log frequency, one curve per
        amplitude.

        Points that did not converge are drawn as open markers.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9, 7))
        FigureCanvasAgg(fig)
        axes = fig.subplots(2, 2, sharex=True).ravel()
        keys = (
            ("body_gain", "body / road"),
            ("wheel_gain", "wheel / road"),
            ("stroke_gain", "stroke / road"),
            ("wheel_load_ratio", "dynamic wheel load / static"),
        )
        for a, g in self.table.groupby("road_amplitude_mm", sort=False):
            for ax, (key, _) in zip(axes, keys):
                (line,) = ax.loglog(g["frequency_hz"], g[key], "-", label=f"road {a:g} mm")
                bad = ~g["converged"].astype(bool)
                if bad.any():
                    ax.loglog(g["frequency_hz"][bad], g[key][bad], "o", mfc="none", color=line.get_color())
        for ax, (_, label) in zip(axes, keys):
            ax.set_ylabel(label)
            ax.grid(True, which="both", alpha=0.3)
        for ax in axes[2:]:
            ax.set_xlabel("frequency [Hz]")
        axes[0].legend(fontsize=8)
        fig.suptitle(title or "quarter car: harmonic road response (periodic steady state; open: not converged)")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def response(
    car: QuarterCar,
    amplitudes: Sequence[float],
    frequencies: Sequence[float],
    *,
    cycles: int | None = None,
    executor: Executor | str | None = None,
    workers: int | None = None,
    progress: bool = True,
    max_temperature: float = MAX_TEMPERATURE,
    direction: str = "up",
) -> ResponseResult:
    r"""Periodic steady state of the whole quarter car under :math:`u = a\sin 2\pi f t` for every a, f.

    Gas, thermal balance, bellows elements and mechanics together, by Newton shooting on the
    one-period map (:func:`~airspring.numerics.shooting.periodic_steady_state`), warm-started
    along frequency (:func:`~airspring.analysis.sweep.warm_chain`) and run on the sweep executors
    (:func:`~airspring.analysis.sweep.run_tasks`).

    Parameters
    ----------
    car : QuarterCar
    amplitudes : sequence of float
        Road amplitudes :math:`a` [m].
    frequencies : sequence of float
        [Hz].
    cycles : int, optional
        Warm-up cycles from static equilibrium before the first shooting of a chain (default
        the LFD's ``solver.warmup_cycles``).
    executor, workers, progress :
        As :func:`~airspring.analysis.sweep.sweep`.
    max_temperature : float
        Largest plausible mean gas temperature [K] (default 150 degC): a point above it is not valid.
    direction : {"up", "down"}
        The order in which each chain of frequencies is warm-started. Where the nonlinear
        resonance has more than one periodic state (the wheel hop at 1 mm, docs/vehicle.md) a
        sweep up follows the upper branch and a sweep down the lower one, as on a test rig.

    Returns
    -------
    ResponseResult
        Columns :data:`RESPONSE_COLUMNS` (gains: first-harmonic amplitude over the road amplitude;
        ``wheel_load_ratio``: first-harmonic dynamic tire force over :math:`(M+m)g`;
        ``body_accel_m_s2``: first-harmonic body acceleration), then ``lift_off``,
        ``wheel_load_min_n``, ``floquet_multiplier`` (the largest modulus of the Floquet
        multipliers of a converged state, :func:`~airspring.numerics.shooting.floquet_multipliers`:
        below 1 the car settles into it; from the variational Jacobian, to about 1e-3),
        ``residual``, ``energy_balance_residual``, ``energy_gain_j``, ``work_on_gas_j``,
        ``heat_lost_j`` (:class:`~airspring.analysis.energy.CycleBalance`), ``iterations``,
        ``substeps``, ``error``, in the order given.

    Notes
    -----
    A point counts as converged when the residual of the period map is below
    :data:`RESPONSE_SHOOTING_TOL` of the state scales and the state closes its cycle energy
    balance (:func:`~airspring.analysis.energy.period_balance`: the work done on the gas over the
    period equals the heat it lost); with Jenkins elements their histories must also repeat.
    Where the LFD dissipates without a heat path no periodic state exists
    (:func:`~airspring.analysis.energy.no_periodic_state`): no point is shot, each row says why
    in ``error``.

    Examples
    --------
    >>> car = load_quarter_car("examples/quarter_car.toml")
    >>> r = response(car, [1e-3], [1.0, 12.0], workers=1, progress=False)
    >>> bool(r.all_converged), list(r.table.columns[:3])
    (True, ['road_amplitude_mm', 'frequency_hz', 'body_gain'])
    """

    from ..analysis.sweep import _chunks, default_workers, run_tasks

    require_car(car)
    if car.lfd.level_control is not None:
        raise ValueError(
            "level_control: a level controller integrates the air it feeds and bleeds, so the car has no periodic "
            "state to shoot; expected a ride (airspring.ride, airspring.drive) or no [level_control] table"
        )
    freqs = positive_numbers(frequencies, "frequencies", "Hz")
    amps = positive_numbers(amplitudes, "amplitudes", "m")
    if cycles is not None:
        whole_number(cycles, "cycles", 0)
    workers = optional_workers(workers)
    max_temperature = temperature_bound(max_temperature)
    _ = car.equilibrium_compression  # raises early if the LFD cannot carry the body
    if direction not in ("up", "down"):
        raise ValueError(f"direction = {direction!r}: expected 'up' or 'down'")
    sorted_f = sorted(freqs, reverse=direction == "down")
    workers = workers or default_workers()
    # chains per amplitude: with a pool about two per worker (load balance); one worker runs each amplitude as
    # one chain (a warm start is cheaper than a cold one and reaches more states)
    per = max(1, -(-workers * 2 // len(amps))) if workers > 1 else 1
    tasks = [(car, a, list(c), cycles, max_temperature) for a in amps for c in _chunks(sorted_f, per)]

    def failed(task, exc):
        return [
            {
                "road_amplitude_mm": task[1] * 1e3,
                "frequency_hz": f,
                "converged": False,
                "valid": False,
                "validity": "the point failed (see error)",
                "error": f"{type(exc).__name__}: {exc}",
            }
            for f in task[2]
        ]

    why = no_periodic_state(
        car.lfd,
        instead="a ride in time over a sine road (airspring road sine, then "
        "airspring vehicle ride; airspring.vehicle.ride)",
    )
    if why:  # no periodic state to look for: every point says so, none is shot
        results = [failed(t, NoPeriodicState(why)) for t in tasks]
    else:
        results = run_tasks(
            _response_chain,
            tasks,
            lambda t: len(t[2]),
            failed,
            executor=executor,
            workers=workers,
            progress=progress,
            warm=lambda: _warm(car),
            label="response",
        )
    return ResponseResult(response_table(results, RESPONSE_COLUMNS, amps, freqs))


def response_table(results, columns, amplitudes, frequencies):
    """The rows of every chain of a response as one table: ``columns`` first (NaN where no row has one), the
    rows by road amplitude [m] and frequency [Hz] in the order given, ``converged`` a bool."""
    import pandas as pd

    df = pd.DataFrame([r for chain in results for r in chain])
    for col in columns:
        if col not in df:
            df[col] = np.nan
    df["_f"] = df["frequency_hz"].map({f: k for k, f in enumerate(frequencies)})
    df["_a"] = df["road_amplitude_mm"].map({a * 1e3: k for k, a in enumerate(amplitudes)})
    df = df.sort_values(["_a", "_f"]).drop(columns=["_f", "_a"]).reset_index(drop=True)
    df["converged"] = df["converged"].fillna(False).astype(bool)
    rest = [c for c in df.columns if c not in columns]
    return df[list(columns) + rest]


def linear_response(car: QuarterCar, frequencies) -> dict:
    r"""Exact small-amplitude quarter-car response with the LFD's complex stiffness :math:`K(f)`.

    With :math:`K` from :func:`~airspring.analysis.linear.complex_stiffness` (gas and bellows,
    at :math:`z_{eq}`) and :math:`k_t^* = k_t + i\omega c_t`:

    .. math::
        X_b = \frac{K}{K - \omega^2 M} X_w, \qquad
        X_w\Big(k_t^* - \omega^2 m - \frac{\omega^2 M K}{K - \omega^2 M}\Big) = k_t^* U

    Returns complex transfer functions per unit road amplitude: ``body``, ``wheel``, ``stroke``
    (:math:`X_w - X_b`), ``tire_force`` [N/m] (:math:`k_t^*(U - X_w)`), and ``frequency``.
    """
    from ..analysis.linear import complex_stiffness

    f = np.atleast_1d(np.asarray(frequencies, float))
    w = 2 * np.pi * f
    K = np.asarray(complex_stiffness(car.lfd, f, car.equilibrium_compression))
    M, m = car.body_mass, car.wheel_mass
    kt = car.tire_stiffness + 1j * w * car.tire_damping
    body_per_wheel = K / (K - w**2 * M)
    xw = kt / (kt - w**2 * m - w**2 * M * body_per_wheel)
    xb = body_per_wheel * xw
    return {"frequency": f, "body": xb, "wheel": xw, "stroke": xw - xb, "tire_force": kt * (1 - xw)}
