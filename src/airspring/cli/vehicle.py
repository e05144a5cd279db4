"""``airspring vehicle response`` and ``airspring vehicle ride``: the LFD in a quarter car."""

from __future__ import annotations

import contextlib
import math
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import (
    Amplitudes,
    Config,
    Executor,
    Fmax,
    Fmin,
    Frequencies,
    Out,
    Points,
    Scheduler,
    Workers,
    _opt,
    amplitudes,
    dask_executor,
    executor_option,
    frequencies,
    seat_point,
    workers_option,
)
from .support import (
    NOT_OK_EXIT,
    check_out_dir,
    console,
    dumps,
    fail,
    integration_text,
    note,
    num,
    positive,
    table,
    user_errors,
    write_outputs,
)

__all__ = ["response", "ride", "register", "read_road_csv"]


def register(app: typer.Typer) -> None:
    """Add the ``vehicle`` command group (``response``, ``ride``) to ``app``."""
    group = typer.Typer(
        name="vehicle",
        no_args_is_help=True,
        add_completion=False,
        rich_markup_mode=None,
        help="The LFD in a quarter car ([vehicle] table): harmonic road response and rides.",
    )
    group.command()(response)
    group.command()(ride)
    from .vehicle_optimize import add_to

    add_to(group)  # vehicle optimize (the design search)
    app.add_typer(group, name="vehicle")


def _load_car(config: Path, periodic: bool = False):
    """The quarter car of ``config``; reports its static equilibrium on stderr. ``periodic``: for a periodic
    response, which a level controller has not (ConfigError naming ``level_control``)."""
    from ..io.errors import ConfigError
    from ..vehicle.config import load_quarter_car

    car = load_quarter_car(config)
    if periodic and car.lfd.level_control is not None:
        raise ConfigError(
            f"{config}: a level controller integrates the air it feeds and bleeds, so the car has no periodic "
            "state; expected airspring vehicle ride (with --duration for a long drive) or no [level_control] table",
            key="level_control",
        )
    z = car.equilibrium_compression
    note(
        f"static equilibrium: compression {num(z * 1e3, 4)} mm, p0 = {num(car.lfd.initial_pressure * 1e-5, 5)} bar"
        + (" (levelled on the body)" if z == 0.0 else "")
        + f", wheel load {num(car.static_wheel_load)} N"
    )
    return car


# -- response --------------------------------------------------------------------------------


def response(
    config: Config,
    amplitude: Amplitudes = None,
    fmin: Fmin = None,
    fmax: Fmax = None,
    points: Points = None,
    frequency: Frequencies = None,
    cycles: Annotated[
        Optional[int],
        _opt(
            "--cycles",
            metavar="N",
            help="Warm-up cycles before the shooting (default: the configuration's solver.warmup_cycles).",
        ),
    ] = None,
    down: Annotated[
        bool,
        typer.Option(
            "--down",
            help="Warm-start the frequencies from the highest down "
            "(a sweep down: where the resonance has two periodic states, "
            "the lower branch).",
        ),
    ] = False,
    workers: Workers = None,
    executor: Executor = None,
    scheduler: Scheduler = None,
    speed: Annotated[
        Optional[float],
        _opt(
            "--speed",
            metavar="KMH",
            help="Full car: driving speed in km/h (the rear wheels meet the road a wheelbase later).",
        ),
    ] = None,
    tracks: Annotated[
        Optional[str],
        _opt(
            "--tracks",
            metavar="parallel|opposite",
            help="Full car: the right track equal to the left (heave, pitch) or opposite (roll).",
        ),
    ] = None,
    out: Out = None,
):
    """Periodic steady state of the quarter car under a harmonic road u = a sin(2 pi f t).

    Body, wheel and stroke transmissibilities, the wheel-load ratio (dynamic tire force over the
    static wheel load) and the body acceleration, first harmonics, and the largest Floquet
    multiplier (below 1: a stable state). With --out DIR: response.csv and response.png.
    A full car ([vehicle] kind = "full") takes --speed and --tracks (and --down, --cycles, --workers,
    --scheduler as the quarter car): its response.csv has the body's heave, pitch and roll gains and
    each corner's wheel-load ratio and stroke gain; response.png draws them.
    """
    with user_errors(), contextlib.ExitStack() as stack:
        amps = amplitudes(amplitude)
        if not amps:
            fail("missing --amplitude: give at least one road amplitude in mm")
        freqs = frequencies(frequency, fmin, fmax, points)
        from ..vehicle.config import vehicle_kind_of

        if vehicle_kind_of(config) == "full":
            _cycles_option(cycles)
            n_workers = workers_option(workers, scheduler)
            kind = executor_option(executor, scheduler)
            return _response_full(
                config,
                amps,
                freqs,
                speed,
                tracks,
                down,
                cycles,
                n_workers,
                lambda: dask_executor(stack, scheduler) or kind,
                out,
            )
        for name, value in (("--speed", speed), ("--tracks", tracks)):
            if value is not None:
                fail(
                    f'{name} {value}: for a full car ([vehicle] kind = "full"); {config} is a quarter car '
                    "(one track, no wheelbase)"
                )
        _cycles_option(cycles)
        n_workers = workers_option(workers, scheduler)
        kind = executor_option(executor, scheduler)
        check_out_dir(out, ("response.csv", "response.png"))
        car = _load_car(config, periodic=True)
        executor = dask_executor(stack, scheduler) or kind
        from ..vehicle.dynamics import response as run_response

        note(
            f"harmonic road response: {len(amps)} amplitude{'s' * (len(amps) > 1)} x {len(freqs)} "
            f"frequenc{'ies' if len(freqs) > 1 else 'y'} (periodic steady state) ..."
        )
        result = run_response(
            car,
            [a * 1e-3 for a in amps],
            freqs,
            cycles=cycles,
            executor=executor,
            workers=n_workers,
            progress=True,
            direction="down" if down else "up",
        )
        df = result.table.copy()
        df["road_amplitude_mm"] = [a for a in amps for _ in freqs]  # exactly as given
        not_ok = _print_response(df, car)
        if out is not None:
            title = f"{car.lfd.name}: quarter car, harmonic road (periodic steady state)"
            files = write_outputs(
                out,
                {
                    "response.csv": lambda p: df.to_csv(p, index=False),
                    "response.png": lambda p: type(result)(df).plot(p, title=title),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
        if not_ok:
            raise typer.Exit(NOT_OK_EXIT)


def _cycles_option(cycles) -> None:
    if cycles is not None and cycles < 0:
        fail(f"--cycles = {cycles}: expected a non-negative number of warm-up cycles")


#: the files ``vehicle response --out DIR`` writes for a full car
FULL_RESPONSE_FILES = ("response.csv", "response.png")


def _response_full(config, amps, freqs, speed, tracks, down, cycles, workers, executor, out):
    """``vehicle response`` of a full car: the table per body and corner, response.csv and response.png.

    ``executor()`` opens the executor (a dask scheduler's client, or None for a local pool).
    """
    from ..vehicle.config import load_full_car
    from ..vehicle.full_car import CORNERS, TRACK_MODES
    from ..vehicle.full_response import FullResponseResult, full_response

    if speed is None:
        fail("missing --speed: a full car's response needs the driving speed in km/h (the rear wheels' delay)")
    v = positive("--speed", speed, "km/h") / 3.6
    tracks = "parallel" if tracks is None else tracks
    if tracks not in TRACK_MODES:
        fail(f"--tracks {tracks}: expected one of {', '.join(TRACK_MODES)}")
    check_out_dir(out, FULL_RESPONSE_FILES)
    car = load_full_car(config)
    note(f"full car, {tracks} tracks at {num(speed)} km/h: {len(amps)} x {len(freqs)} periodic states ...")
    result = full_response(
        car,
        [a * 1e-3 for a in amps],
        freqs,
        speed=v,
        tracks=tracks,
        executor=executor(),
        workers=workers,
        progress=True,
        direction="down" if down else "up",
        cycles=cycles,
    )
    df = result.table
    df["road_amplitude_mm"] = [a for a in amps for _ in freqs]
    rows = []
    for _, r in df.iterrows():
        ok = bool(r["converged"]) and bool(r["valid"])
        why = r["error"] if isinstance(r.get("error"), str) else r["validity"]
        flag = "yes" if ok else ("NO  NOT VALID: " if r["converged"] else "NO  NOT CONVERGED: ") + str(why)
        rows.append(
            [
                num(r["road_amplitude_mm"], 4),
                num(r["frequency_hz"], 4),
                num(r["body_heave_gain"], 4),
                num(r["body_pitch_gain_rad_per_m"], 4),
                num(r["body_roll_gain_rad_per_m"], 4),
                num(r["body_accel_m_s2"], 4),
                *(num(r[f"wheel_load_ratio_{c}"], 4) for c in CORNERS),
                flag,
            ]
        )
    title = f"{car.name}: {tracks} tracks at {num(speed)} km/h"
    console().print(
        table(
            title,
            [
                "road mm",
                "f Hz",
                "heave/road",
                "pitch rad/m",
                "roll rad/m",
                "body accel m/s^2",
                *(f"wheel load ratio {c}" for c in CORNERS),
                "converged, valid",
            ],
            rows,
            right=range(10),
            key=2,
        )
    )
    if out is not None:
        shown = FullResponseResult(df, result.speed, tracks, car.name)
        files = write_outputs(
            out,
            {
                "response.csv": lambda p: df.to_csv(p, index=False),
                "response.png": lambda p: shown.plot(p, title=f"{title} (periodic steady state; open: not converged)"),
            },
        )
        note("wrote " + ", ".join(map(str, files)))
    if not (df["converged"] & df["valid"].astype(bool)).all():
        raise typer.Exit(NOT_OK_EXIT)


def _print_response(df, car):
    rows = []
    for _, r in df.iterrows():
        ok = bool(r["converged"]) and bool(r["valid"])
        mark = (
            ""
            if ok
            else ("  NOT VALID: " if r["converged"] else "  NOT CONVERGED: ")
            + (integration_text(r["error"], car.lfd.solver) if isinstance(r.get("error"), str) else str(r["validity"]))
        )
        rows.append(
            [
                num(r["road_amplitude_mm"], 4),
                num(r["frequency_hz"], 4),
                num(r["body_gain"], 4),
                num(r["wheel_gain"], 4),
                num(r["stroke_gain"], 4),
                num(r["wheel_load_ratio"], 4),
                num(r["body_accel_m_s2"], 4),
                num(r.get("energy_balance_residual", math.nan), 2),
                ("yes" if ok else "NO") + mark,
            ]
        )
    out = console()
    out.print(
        table(
            f"{car.lfd.name}: M = {num(car.body_mass)} kg, m = {num(car.wheel_mass)} kg, "
            f"k_t = {num(car.tire_stiffness * 1e-3)} kN/m",
            [
                "road mm",
                "f Hz",
                "body/road",
                "wheel/road",
                "stroke/road",
                "wheel load ratio",
                "body accel m/s^2",
                "energy balance",
                "converged, valid",
            ],
            rows,
            right=range(8),
            key=2,
        )
    )
    bad = int((~df["converged"]).sum())
    if bad:
        out.print(f"warning: {bad} of {len(df)} points did not converge; their numbers are not a periodic state")
    invalid = int((df["converged"] & ~df["valid"].astype(bool)).sum())
    if invalid:
        out.print(f"warning: {invalid} of {len(df)} points are not physically valid (reasons beside them)")
    if "lift_off" in df and df["lift_off"].fillna(False).astype(bool).any():
        out.print("note: the tire lifts off at some points (wheel_load_min_n = 0); the response is not linear there")
    return bad + invalid


# -- ride ------------------------------------------------------------------------------------


def read_road_csv(path: Path):
    """A road from a CSV file (:func:`airspring.vehicle.road.read_road`: ``distance_m, height_mm`` or
    ``distance_m, left_mm, right_mm``); ValueError naming the file for a bad one."""
    from ..vehicle.road import read_road

    return read_road(path)


def ride(
    config: Config,
    road: Annotated[
        Path, _opt("--road", metavar="FILE.csv", help="Road profile: CSV with the columns distance_m, height_mm.")
    ],
    speed: Annotated[float, _opt("--speed", metavar="KMH", help="Driving speed in km/h.")],
    seat: Annotated[
        Optional[str],
        _opt(
            "--seat",
            metavar="X,Y",
            help="Full car: seat point in m from the centre of gravity (X ahead, Y left) for the ISO 2631-1 values.",
        ),
    ] = None,
    tracks: Annotated[
        Optional[str],
        _opt(
            "--tracks",
            metavar="parallel",
            help="Full car: parallel drives both sides on the road's left "
            "track (default: the road's own tracks; a one-track road "
            "drives both sides alike).",
        ),
    ] = None,
    duration: Annotated[
        Optional[float],
        _opt(
            "--duration",
            metavar="MIN",
            show_default=False,
            help="A long drive of this many minutes (the road repeated back and forth where shorter): "
            "duty.csv per window, the final thermal state in summary.json.",
        ),
    ] = None,
    every: Annotated[
        Optional[float],
        _opt("--every", metavar="S", show_default=False, help="With --duration: window length in s (default 60)."),
    ] = None,
    out: Out = None,
):
    """A ride over a road profile from static equilibrium: comfort (ISO 2631-1 W_k) and road holding.

    With --duration MIN a long drive instead: per window of --every S seconds the
    W_k rms, the wheel-load ratio rms, the ride height change, the dynamic stroke and the mean gas
    (and wall) temperatures, in duty.csv, duty.png and summary.json (the final thermal state); exit
    status 3 when a mean gas temperature exceeds 150 degC on the way (the time it did is printed).
    A full car's long drive gives the seat's W_k rms and total vibration value (--seat) and, per
    corner, the wheel-load ratio, the ride height change and the temperatures of each chamber.

    A full car ([vehicle] kind = "full") rides on both tracks of the road (a one-track road drives
    both sides alike), the rear wheels a wheelbase later; its summary gives heave, pitch and roll
    accelerations, the ISO 2631-1 values at the seat point (--seat) and each corner's wheel load and stroke.

    With --out DIR: ride.csv (time series), summary.json and ride_psd.png (Welch PSDs of the
    body acceleration and the wheel load). Exit status 3 when the ride stopped before the end of
    the road (a chamber volume vanished): the time and stroke where it stopped are printed, and
    the ride up to there is written (summary.json: ``complete`` false, ``stopped_at_s``). Exit status 3 too
    when a chamber went below 2 % of its volume on the way (summary.json: ``valid`` false,
    ``chamber_emptied_at_s``): the ride left the model's range there.
    """
    if duration is not None or every is not None:
        return _drive(config, road, speed, seat, tracks, duration, every, out)
    with user_errors():
        v = positive("--speed", speed, "km/h") / 3.6
        check_out_dir(out, RIDE_FILES)
        profile = read_road_csv(road)
        from ..vehicle.config import vehicle_kind_of

        if vehicle_kind_of(config) == "full":
            return _ride_full(
                config, road, profile, speed, v, seat_point(seat), _ride_tracks(tracks, road, profile), out
            )
        for name, value in (("--seat", seat), ("--tracks", tracks)):
            if value is not None:
                fail(
                    f'{name} {value}: for a full car ([vehicle] kind = "full"); {config} is a quarter car '
                    "(one track, no seat point)"
                )
        from ..vehicle.dynamics import RIDE_OUTPUT_RATE, RideStopped
        from ..vehicle.dynamics import ride as run_ride

        duration = profile.length / v
        if duration * RIDE_OUTPUT_RATE < 1:  # the ride needs two output samples at least
            fail(
                f"--road {road} ({num(profile.length, 4)} m) at --speed {num(speed)} km/h: the ride lasts "
                f"{num(duration * 1e3, 3)} ms, shorter than one output interval ({num(1e3 / RIDE_OUTPUT_RATE)} ms "
                f"at {num(RIDE_OUTPUT_RATE)} Hz); expected a road of at least {num(v / RIDE_OUTPUT_RATE, 3)} m "
                f"at this speed, or a lower --speed"
            )
        car = _load_car(config)
        note(f"riding {num(profile.length)} m at {num(speed)} km/h ({num(duration, 4)} s) ...")
        try:
            r, stopped = run_ride(car, profile, v, progress=True), None
        except RideStopped as exc:
            note(f"warning: {integration_text(exc, car.lfd.solver)}")
            if exc.result is None:
                note("no result: the ride stopped before two output samples")
                raise typer.Exit(NOT_OK_EXIT) from None
            r, stopped = exc.result, exc
        except RuntimeError as exc:  # the integration could not go on: nothing to show
            print(f"no result: {integration_text(exc, car.lfd.solver)}", file=sys.stderr)
            raise typer.Exit(NOT_OK_EXIT) from None
        s = r.summary()
        summary = {
            "config": str(config),
            "road": str(road),
            "speed_km_h": float(speed),
            "complete": stopped is None,
            "stopped_at_s": None if stopped is None else stopped.time,
            "valid": r.valid,
            "chamber_emptied_at_s": r.emptied_at,
            **s,
            "static_wheel_load_n": car.static_wheel_load,
            "equilibrium_compression_mm": car.equilibrium_compression * 1e3,
            "energy_balance_j": r.energy_balance(),
        }
        title = f"{car.lfd.name} on {Path(road).name} at {num(speed)} km/h"
        _print_ride(s, title, stopped)
        if r.emptied:
            note(f"warning: not valid: {r.emptied}")
        if out is not None:
            df = r.to_pandas()
            files = write_outputs(
                out,
                {
                    "ride.csv": lambda p: df.to_csv(p, index=False),
                    "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8"),
                    "ride_psd.png": lambda p: r.plot(p, title=f"{title} (Welch PSD)"),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
    if stopped is not None or r.emptied:
        raise typer.Exit(NOT_OK_EXIT)


#: the files ``vehicle ride --out DIR`` writes (a quarter car's and a full car's)
RIDE_FILES = ("ride.csv", "summary.json", "ride_psd.png")


def _ride_tracks(tracks, road, profile):
    """``--tracks`` of a full car's ride -> None (the road's own tracks) or ``"parallel"``."""
    if tracks is None or tracks == "parallel":
        return tracks
    two = getattr(profile, "n_tracks", 1) > 1
    if tracks == "opposite":
        fail(
            f"--tracks opposite: the ride follows --road {road} ("
            + (
                "its two tracks; give no --tracks, or parallel for both sides on its left track)"
                if two
                else "one track: it drives both sides alike; an opposite right track is for a harmonic road, "
                "airspring vehicle response --tracks opposite)"
            )
        )
    fail(
        f"--tracks {tracks}: expected parallel (both sides on the road's left track), or no --tracks for the "
        "road's own tracks"
    )


def _drive(config, road, speed, seat, tracks, duration, every, out):
    """``vehicle ride --duration``: a long drive of a quarter car, window by window
    (:func:`~airspring.vehicle.duty.drive`)."""
    with user_errors():
        if duration is None:
            fail(f"--every {every:g} s without --duration: expected --duration MIN with it")
        v = positive("--speed", speed, "km/h") / 3.6
        minutes = positive("--duration", duration, "min")
        window = 60.0 if every is None else positive("--every", every, "s")
        if minutes * 60.0 < window:
            fail(f"--duration = {minutes:g} min is shorter than one window (--every {window:g} s)")
        check_out_dir(out, ("duty.csv", "duty.png", "summary.json"))
        profile = read_road_csv(road)
        from ..vehicle.config import vehicle_kind_of

        if vehicle_kind_of(config) == "full":
            return _drive_full(config, road, profile, speed, v, seat, tracks, minutes, window, out)
        for name, value in (("--seat", seat), ("--tracks", tracks)):
            if value is not None:
                fail(f'{name} {value}: for a full car ([vehicle] kind = "full"); {config} is a quarter car')
        car = _load_car(config)
        from ..vehicle.duty import drive

        note(f"driving {num(minutes)} min at {num(speed)} km/h on {road} (repeated back and forth) ...")
        try:
            r = drive(car, profile, v, minutes * 60.0, every=window, progress=True)
        except RuntimeError as exc:  # the integration could not go on (a chamber emptied): nothing to show
            print(f"no result: {integration_text(exc, car.lfd.solver)}", file=sys.stderr)
            raise typer.Exit(NOT_OK_EXIT) from None
        frame = r.to_pandas()
        summary = {"config": str(config), "road": str(road), **r.summary()}
        picks = sorted({0, len(frame) // 2, len(frame) - 1})
        cols = [c for c in frame.columns if c.startswith("t_") or c == "air_mass_g"]
        console().print(
            table(
                f"{car.lfd.name}: {num(minutes)} min at {num(speed)} km/h",
                ["t min", "W_k rms m/s^2", "wheel-load ratio rms", "ride height mm", *cols],
                [
                    [
                        num(frame["time_min"][k], 4),
                        num(frame["body_accel_wk_rms_m_s2"][k], 4),
                        num(frame["wheel_load_ratio_rms"][k], 4),
                        num(frame["ride_height_mm"][k], 4),
                        *(num(frame[c][k], 5) for c in cols),
                    ]
                    for k in picks
                ],
                right=tuple(range(4 + len(cols))),
            )
        )
        _report_drive(r, frame, summary, out, f"{car.lfd.name}: {num(minutes)} min at {num(speed)} km/h")


def _report_drive(r, frame, summary, out, title):
    """A long drive's validity line, its files (duty.csv, duty.png, summary.json) and exit status 3 when not
    valid (the warning names why)."""
    console().print(
        f"valid: yes (mean gas temperatures below {num(r.max_temperature - 273.15, 4)} degC)"
        if r.valid
        else f"valid: NO ({r.validity})"
    )
    if out is not None:
        files = write_outputs(
            out,
            {
                "duty.csv": lambda p: frame.to_csv(p, index=False),
                "duty.png": lambda p: r.plot(p, title=title),
                "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8"),
            },
        )
        note("wrote " + ", ".join(map(str, files)))
    if not r.valid:
        note(f"warning: not valid: {r.validity}")
        raise typer.Exit(NOT_OK_EXIT)


def _drive_full(config, road, profile, speed, v, seat, tracks, minutes, window, out):
    """``vehicle ride --duration`` of a full car (:func:`~airspring.vehicle.full_duty.full_drive`): per window the
    seat's comfort, and per corner the wheel-load ratio, the ride height change and the temperatures."""
    from ..vehicle.config import load_full_car
    from ..vehicle.full_car import CORNERS
    from ..vehicle.full_duty import full_drive

    car = load_full_car(config)
    tracks = _ride_tracks(tracks, road, profile)
    note(f"driving the full car {num(minutes)} min at {num(speed)} km/h on {road} (repeated back and forth) ...")
    try:
        r = full_drive(
            car, profile, v, minutes * 60.0, every=window, seat=seat_point(seat), tracks=tracks, progress=True
        )
    except RuntimeError as exc:  # the integration could not go on (a chamber emptied): nothing to show
        print(f"no result: {integration_text(exc, car.front.lfd.solver)}", file=sys.stderr)
        raise typer.Exit(NOT_OK_EXIT) from None
    frame = r.to_pandas()
    summary = {"config": str(config), "road": str(road), **r.summary()}
    picks = sorted({0, len(frame) // 2, len(frame) - 1})
    heights = [f"ride_height_{c}_mm" for c in CORNERS]
    console().print(
        table(
            f"{car.name}: {num(minutes)} min at {num(speed)} km/h",
            ["t min", "seat W_k rms m/s^2", *(f"ride height {c} mm" for c in CORNERS), "max t_mean K"],
            [
                [
                    num(frame["time_min"][k], 4),
                    num(frame["seat_accel_wk_rms_m_s2"][k], 4),
                    *(num(frame[h][k], 4) for h in heights),
                    num(float(r.mean_temperature[k].max()), 5),
                ]
                for k in picks
            ],
            right=tuple(range(6 + 1)),
        )
    )
    _report_drive(r, frame, summary, out, f"{car.name}: {num(minutes)} min at {num(speed)} km/h")


def _ride_full(config, road, profile, speed, v, seat, tracks, out):
    """``vehicle ride`` of a full car: the summary table per body and corner, ride.csv and summary.json."""
    from ..vehicle.config import load_full_car
    from ..vehicle.full_car import CORNERS
    from ..vehicle.full_ride import full_ride

    car = load_full_car(config)
    note(
        f"full car: corner loads {num(car.corner_loads[0])} N front, {num(car.corner_loads[1])} N rear (levelled); "
        f"riding {num(profile.length)} m at {num(speed)} km/h ({num(profile.length / v, 4)} s) ..."
    )
    try:
        r = full_ride(car, profile, v, seat=seat, tracks=tracks)
    except RuntimeError as exc:
        print(f"no result: {integration_text(exc, car.front.lfd.solver)}", file=sys.stderr)
        raise typer.Exit(NOT_OK_EXIT) from None
    s = r.summary()
    rows = [
        ["heave acceleration rms", num(s["heave_accel_rms_m_s2"], 4), "m/s^2"],
        ["pitch acceleration rms", num(s["pitch_accel_rms_rad_s2"], 4), "rad/s^2"],
        ["roll acceleration rms", num(s["roll_accel_rms_rad_s2"], 4), "rad/s^2"],
        [f"seat ({num(seat[0])}, {num(seat[1])}) m: W_k rms", num(s["seat_accel_wk_rms_m_s2"], 4), "m/s^2"],
        ["pitch W_e rms", num(s["pitch_accel_we_rms_rad_s2"], 4), "rad/s^2"],
        ["roll W_e rms", num(s["roll_accel_we_rms_rad_s2"], 4), "rad/s^2"],
        ["total vibration value", num(s["total_vibration_value_m_s2"], 4), "m/s^2"],
        ["lift-off fraction", num(s["lift_off_fraction"], 4), ""],
    ]
    for c in CORNERS:
        rows += [
            [f"{c}: wheel load ratio rms", num(s[f"wheel_load_ratio_rms_{c}"], 4), ""],
            [f"{c}: mean stroke drift", num(s[f"stroke_mean_drift_mm_{c}"], 4), "mm"],
            [f"{c}: dynamic stroke rms", num(s[f"stroke_dynamic_rms_mm_{c}"], 4), "mm"],
        ]
    title = f"{car.name} on {Path(road).name} at {num(speed)} km/h"
    console().print(table(title, ["", "value", "unit"], rows, right=(1,)))
    summary = {
        "config": str(config),
        "road": str(road),
        "speed_km_h": float(speed),
        "complete": True,
        "tracks": tracks or "road",
        **s,
        "static_wheel_loads_n": dict(zip(CORNERS, map(float, car.static_wheel_loads))),
    }
    if out is not None:
        df = r.to_pandas()
        files = write_outputs(
            out,
            {
                "ride.csv": lambda p: df.to_csv(p, index=False),
                "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8"),
                "ride_psd.png": lambda p: r.plot(p, title=f"{title} (Welch PSD)"),
            },
        )
        note("wrote " + ", ".join(map(str, files)))


def _print_ride(s, title, stopped):
    """The ride's summary table (with a warning line when the ride stopped early)."""
    rows = [
        ["body acceleration rms", num(s["body_accel_rms_m_s2"], 4), "m/s^2"],
        ["body acceleration W_k rms", num(s["body_accel_wk_rms_m_s2"], 4), "m/s^2"],
        ["wheel load ratio rms", num(s["wheel_load_ratio_rms"], 4), ""],
        ["stroke rms from equilibrium", num(s["stroke_rms_mm"], 4), "mm"],
        ["  mean stroke drift", num(s["stroke_mean_drift_mm"], 4), "mm"],
        ["  dynamic stroke rms", num(s["stroke_dynamic_rms_mm"], 4), "mm"],
        ["lift-off fraction", num(s["lift_off_fraction"], 4), ""],
    ]
    if stopped is not None:
        title += f" [STOPPED at {num(stopped.time, 5)} s: the ride up to there]"
    out = console()
    out.print(table(title, ["", "value", "unit"], rows, right=(1,)))
    if stopped is not None:
        out.print(
            f"WARNING: the ride did not reach the end of the road; the numbers cover 0 .. {num(stopped.time, 5)} s only"
        )
