"""``airspring study sensitivity``: global (Sobol') sensitivity of the rig's or a quarter car's metrics."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import (
    Config,
    JudderAmplitude,
    JudderPoints,
    Scheduler,
    Workers,
    _opt,
    dask_executor,
    load_design,
    out_path,
    vary_options,
    workers_option,
)
from .support import (
    NOT_OK_EXIT,
    check_out_dir,
    console,
    dumps,
    fail,
    note,
    num,
    positive,
    table,
    user_errors,
    write_outputs,
)

__all__ = ["register", "sensitivity", "FILES"]

#: the files ``study sensitivity`` writes into --out DIR
FILES = ("sensitivity.csv", "sensitivity.png", "evaluations.csv", "summary.json")


def register(app: typer.Typer) -> None:
    """Add the ``study`` command group (``sensitivity``) to ``app``."""
    group = typer.Typer(
        name="study",
        no_args_is_help=True,
        add_completion=False,
        rich_markup_mode=None,
        help="Studies over configuration values varied together: global (Sobol') sensitivity.",
    )
    group.command()(sensitivity)
    app.add_typer(group, name="study")


def sensitivity(
    config: Config,
    vary: Annotated[
        list[str],
        _opt(
            "--vary",
            metavar="PATH=LOW:HIGH",
            help="A configuration value and its bounds with units, uniform "
            "between them, e.g. valve[0].area=1mm^2:20mm^2 (repeatable).",
        ),
    ],
    out: Annotated[Path, _opt("--out", "-o", metavar="DIR", parser=out_path, help="Directory for the output files.")],
    metric: Annotated[
        Optional[list[str]],
        _opt(
            "--metric",
            metavar="NAME",
            help="cdyn, cdyn_gas, wd, wd_gas, loss_angle (the rig, at --amplitude and --frequency), c0, "
            "c_inf (linear theory), comfort, road_holding, judder (a quarter car; repeatable; "
            "default cdyn, wd and loss_angle).",
        ),
    ] = None,
    amplitude: Annotated[
        Optional[float], _opt("--amplitude", "-a", metavar="MM", help="Rig amplitude in mm (the rig metrics).")
    ] = None,
    frequency: Annotated[
        Optional[float], _opt("--frequency", "-f", metavar="HZ", help="Rig frequency in Hz (the rig metrics).")
    ] = None,
    road: Annotated[
        Optional[Path],
        _opt(
            "--road",
            metavar="FILE.csv",
            help="Road profile of comfort and road_holding (CSV distance_m, height_mm; see airspring road).",
        ),
    ] = None,
    speed: Annotated[
        Optional[float], _opt("--speed", metavar="KMH", help="Driving speed in km/h (comfort, road_holding).")
    ] = None,
    judder_amplitude: JudderAmplitude = 0.3,
    judder_points: JudderPoints = 11,
    samples: Annotated[
        str,
        _opt(
            "--samples",
            metavar="N",
            help="Base sample size N, a power of two (default 64): N x (parameters + 2) evaluations.",
        ),
    ] = "64",
    seed: Annotated[
        str, _opt("--seed", metavar="S", help="Seed of the Sobol' sequence and the bootstrap (default 1).")
    ] = "1",
    workers: Workers = None,
    scheduler: Scheduler = None,
):
    """Sobol' first-order and total indices of metrics over configuration values varied together (SALib).

    Each --vary value is uniform between its bounds; Saltelli's sampling (second order off) with
    base sample size N gives N x (D + 2) evaluations for D varied values. Writes sensitivity.csv
    (metric, parameter, S1, S1_conf, ST, ST_conf; the conf columns the half-widths of the 95 %
    bootstrap intervals), sensitivity.png (the indices as bars with their intervals),
    evaluations.csv (every evaluation, its varied values and metrics) and summary.json. Exit
    status 3 when an evaluation did not converge, is not physically valid or failed: the indices
    of its metric are then not computed (NaN) and the count is printed.
    """
    with user_errors(), contextlib.ExitStack() as stack:
        args = _checked(
            config,
            vary,
            out,
            metric,
            amplitude,
            frequency,
            road,
            speed,
            judder_amplitude,
            judder_points,
            samples,
            seed,
            workers,
            scheduler,
        )
        executor = dask_executor(stack, scheduler)
        from ..vehicle.sensitivity import sensitivity as run

        d, n = len(args["variables"]), args["samples"]
        note(
            f"sensitivity: {d} parameter(s), N = {n}: {n * (d + 2)} evaluations (N x (D + 2)), metrics "
            f"{', '.join(args['metrics'])} ..."
        )
        result = run(
            args["data"],
            args["variables"],
            metrics=args["metrics"],
            amplitude=args["amplitude"],
            frequency=args["frequency"],
            road=args["road"],
            speed=args["speed"],
            judder_amplitude=judder_amplitude * 1e-3,
            judder_frequencies=args["judder_frequencies"],
            samples=n,
            seed=args["seed"],
            executor=executor,
            workers=args["workers"],
            progress=True,
            source=str(config),
        )
        _report(result)
        summary = {
            "command": "airspring study sensitivity",
            "config": str(config),
            "vary": list(vary),
            **result.summary(),
        }
        files = write_outputs(
            out,
            {
                "sensitivity.csv": lambda p: result.to_pandas().to_csv(p, index=False),
                "sensitivity.png": lambda p: result.plot(
                    p,
                    title=f"{args['data'].get('name', config)}: Sobol' indices, "
                    f"N = {n} ({len(result.evaluations)} evaluations)",
                ),
                "evaluations.csv": lambda p: result.evaluations.to_csv(p, index=False),
                "summary.json": lambda p: Path(p).write_text(dumps(summary) + "\n", encoding="utf-8"),
            },
        )
        note("wrote " + ", ".join(map(str, files)))
    if not result.ok:
        raise typer.Exit(NOT_OK_EXIT)


def _integer(name: str, text: str) -> int:
    try:
        return int(str(text).strip())
    except ValueError:
        fail(f"{name} = {text}: expected a whole number")


def _checked(
    config,
    vary,
    out,
    metric,
    amplitude,
    frequency,
    road,
    speed,
    judder_amplitude,
    judder_points,
    samples,
    seed,
    workers,
    scheduler,
) -> dict:
    """All options checked and the inputs loaded, before any computation."""
    import numpy as np

    from ..vehicle.optimize import JUDDER_BAND_HZ
    from ..vehicle.sensitivity import DEFAULT_METRICS, _metrics, check_samples
    from .options import MAX_POINTS

    try:
        metrics = _metrics(metric or DEFAULT_METRICS)
    except ValueError as exc:
        fail(f"--metric: {exc}")
    try:
        n = check_samples(_integer("--samples", samples))
    except ValueError as exc:
        fail(f"--samples {samples}: {str(exc).removeprefix('samples = ' + str(samples).strip() + ': ')}")
    s = _integer("--seed", seed)
    if s < 0:
        fail(f"--seed = {s}: expected a non-negative integer")
    n_workers = workers_option(workers, scheduler)
    needs = {m.needs for m in metrics}
    rig = [m.name for m in metrics if m.needs == "rig"]
    ride = [m.name for m in metrics if m.needs == "ride"]
    _used("--amplitude", amplitude, rig, "mm", "the rig metrics (cdyn, wd, loss_angle, ...)")
    _used("--frequency", frequency, rig, "Hz", "the rig metrics (cdyn, wd, loss_angle, ...)")
    _used("--road", road, ride, "", "comfort and road_holding")
    _used("--speed", speed, ride, "km/h", "comfort and road_holding")
    a = positive("--amplitude", amplitude, "mm") * 1e-3 if rig else None
    f = positive("--frequency", frequency, "Hz") if rig else None
    v = positive("--speed", speed, "km/h") / 3.6 if ride else None
    positive("--judder-amplitude", judder_amplitude, "mm")
    if not 2 <= judder_points <= MAX_POINTS:
        fail(f"--judder-points = {judder_points}: expected 2 to {MAX_POINTS} frequencies")
    check_out_dir(out, FILES)
    data = load_design(config)
    vehicle = [m.name for m in metrics if m.vehicle]
    if vehicle and not (isinstance(data, dict) and isinstance(data.get("vehicle"), dict)):
        fail(
            f"--metric {vehicle[0]}: a vehicle metric needs a quarter car's configuration (a [vehicle] table); "
            f"{config} is an LFD: give a rig metric ({', '.join(rig or ['cdyn', 'wd', 'loss_angle'])}) or a "
            f"quarter car"
        )
    variables = vary_options(vary, data)
    from ..vehicle.road import read_road
    from ..vehicle.sensitivity import prepare

    args = {
        "data": data,
        "variables": variables,
        "metrics": [m.name for m in metrics],
        "samples": n,
        "seed": s,
        "amplitude": a,
        "frequency": f,
        "speed": v,
        "road": read_road(road) if ride else None,
        "judder_frequencies": [float(x) for x in np.geomspace(*JUDDER_BAND_HZ, judder_points)]
        if "judder" in needs
        else None,
        "workers": n_workers,
    }
    # the configuration and every bound can be evaluated (a ConfigError naming them), before anything is computed
    prepare(
        data,
        variables,
        metrics,
        a,
        f,
        args["road"],
        v,
        judder_amplitude * 1e-3,
        args["judder_frequencies"],
        str(config),
    )
    return args


def _used(name, value, metrics, unit, what) -> None:
    """An option that the chosen metrics need must be given, and one they do not use must not be."""
    if metrics and value is None:
        verb = "needs" if len(metrics) == 1 else "need"
        fail(
            f"missing {name}: the metric{'s' * (len(metrics) > 1)} {', '.join(metrics)} {verb} it"
            + (f" (in {unit})" if unit else "")
        )
    if not metrics and value is not None:
        fail(f"{name} {value}: only {what} use it, and no such --metric is given")


def _report(result) -> None:
    rows = []
    for r in result.to_pandas().itertuples(index=False):
        rows.append([r.metric, r.parameter, num(r.S1, 3), num(r.S1_conf, 2), num(r.ST, 3), num(r.ST_conf, 2)])
    n_ev = len(result.evaluations)
    console().print(
        table(
            f"Sobol' indices, N = {result.samples} ({n_ev} evaluations), +- the 95 % bootstrap "
            f"interval's half-width, {num(result.seconds, 3)} s",
            ["metric", "parameter", "S1", "+-", "ST", "+-"],
            rows,
            right=(2, 3, 4, 5),
            key=2,
        )
    )
    for m in result.metrics:
        if m.name in result.notes:
            note(f"warning: {m.name}: indices not computed: {result.notes[m.name]}")
    bad = result.evaluations[result.evaluations["note"] != ""]
    for r in bad.head(5).itertuples(index=False):
        note(f"evaluation {r.design}: {r.note}")
    if len(bad) > 5:
        note(f"... and {len(bad) - 5} more evaluations with a note (see evaluations.csv)")
