"""``airspring vehicle optimize``: the design search (NSGA-II) of a quarter or full car, comfort against judder.

Registered on the ``vehicle`` group by :func:`add_to` (``cli/vehicle.py`` calls it).
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import (
    MAX_POINTS,
    Config,
    Executor,
    JudderAmplitude,
    JudderPoints,
    Scheduler,
    Workers,
    _opt,
    dask_executor,
    executor_option,
    load_design,
    out_path,
    seat_point,
    vary_options,
    workers_option,
)
from .support import check_out_dir, console, dumps, fail, note, num, positive, table, user_errors, write_outputs

__all__ = ["add_to", "optimize"]


def add_to(vehicle_app: typer.Typer) -> None:
    """Register ``optimize`` on the ``vehicle`` typer group."""
    vehicle_app.command("optimize")(optimize)


def optimize(
    config: Config,
    vary: Annotated[
        list[str],
        _opt(
            "--vary",
            metavar="PATH=LOW:HIGH",
            help="A configuration value and its bounds with units, e.g. valve[0].area=1mm^2:20mm^2 (repeatable).",
        ),
    ],
    road: Annotated[
        Path, _opt("--road", metavar="FILE.csv", help="Road profile (CSV distance_m, height_mm; see airspring road).")
    ],
    speed: Annotated[float, _opt("--speed", metavar="KMH", help="Driving speed in km/h.")],
    out: Annotated[Path, _opt("--out", "-o", metavar="DIR", parser=out_path, help="Directory for the output files.")],
    objective: Annotated[
        Optional[list[str]],
        _opt(
            "--objective",
            metavar="NAME",
            help="comfort, road_holding or judder (repeatable, at least two; default comfort and judder); "
            "a full car also total_vibration, road_holding_front, road_holding_rear, judder_front, "
            "judder_rear.",
        ),
    ] = None,
    population: Annotated[int, _opt("--population", metavar="N", help="NSGA-II population (default 12).")] = 12,
    generations: Annotated[
        int, _opt("--generations", metavar="N", help="Generations (default 5): population x generations designs.")
    ] = 5,
    judder_amplitude: JudderAmplitude = 0.3,
    judder_points: JudderPoints = 11,
    seed: Annotated[int, _opt("--seed", metavar="N", help="Seed of the search (default 1).")] = 1,
    seat: Annotated[
        Optional[str],
        _opt(
            "--seat",
            metavar="X,Y",
            help="Full car: seat point in m from the centre of gravity (X ahead, Y left) of the comfort objectives.",
        ),
    ] = None,
    workers: Workers = None,
    executor: Executor = None,
    scheduler: Scheduler = None,
):
    """Search the designs of a vehicle: comfort against road holding / micro juddering (NSGA-II).

    A full car ([vehicle] kind = "full") varies its front and rear designs: front.valve[0].area,
    rear.chamber[lower].volume (paths in that axle's LFD file), vehicle.front.tire_damping; its
    comfort is taken at the seat point (--seat), road holding and judder at its worst corner (or
    axle: road_holding_front, judder_rear, ...). Its best_<objective>.toml and knee.toml hold the
    axles' LFDs as tables ([vehicle.front.lfd]): each stands alone.

    Writes pareto.csv (one row per non-dominated design: varied values with units, objectives),
    evaluations.csv (every design), pareto.png (the conflict diagram of the paper's Figure 1, the
    starting design marked), best_<objective>.toml and knee.toml (complete configurations for
    airspring vehicle response) and summary.json.
    """
    with user_errors(), contextlib.ExitStack() as stack:
        args = _checked(
            config,
            vary,
            road,
            speed,
            out,
            objective,
            population,
            generations,
            judder_amplitude,
            seed,
            workers,
            scheduler,
            seat,
        )
        if not 2 <= judder_points <= MAX_POINTS:
            fail(f"--judder-points = {judder_points}: expected 2 to {MAX_POINTS} frequencies")
        import numpy as np

        from ..vehicle.optimize import JUDDER_BAND_HZ

        freqs = [float(f) for f in np.geomspace(*JUDDER_BAND_HZ, judder_points)]
        executor = dask_executor(stack, scheduler) or executor_option(executor, scheduler)
        from ..vehicle.optimize import optimize as run

        note(
            f"design search: {len(args['variables'])} variable(s), {population} x {generations} designs, "
            f"objectives {', '.join(args['objectives'])} ..."
        )
        result = run(
            args["base"],
            args["variables"],
            args["road"],
            speed / 3.6,
            objectives=args["objectives"],
            population=population,
            generations=generations,
            judder_amplitude=judder_amplitude * 1e-3,
            judder_frequencies=freqs,
            seed=seed,
            executor=executor,
            workers=args["workers"],
            progress=True,
            source=str(config),
            seat=args["seat"],
        )
        _report(result)
        write_outputs(out, _writers(result, config))
        note(
            f"wrote {out}/pareto.csv, evaluations.csv, pareto.png, summary.json and "
            f"{', '.join(f'{n}.toml' for n in result.chosen())}"
        )


def _checked(
    config,
    vary,
    road,
    speed,
    out,
    objective,
    population,
    generations,
    judder_amplitude,
    seed,
    workers,
    scheduler,
    seat=None,
) -> dict:
    """All options checked and the inputs loaded, before any computation."""
    from ..vehicle.config import build_vehicle, inline_lfds, vehicle_kind_of
    from ..vehicle.optimize import DEFAULT_OBJECTIVES, _objectives
    from ..vehicle.road import read_road

    positive("--speed", speed, "km/h")
    positive("--judder-amplitude", judder_amplitude, "mm")
    if population < 2:
        fail(f"--population = {population}: expected at least 2")
    if generations < 1:
        fail(f"--generations = {generations}: expected at least 1")
    workers = workers_option(workers, scheduler)
    if seed < 0:
        fail(f"--seed = {seed}: expected a non-negative integer")
    if not vary:
        fail("missing --vary: give at least one PATH=LOW:HIGH, e.g. valve[0].area=1mm^2:20mm^2")
    kind = vehicle_kind_of(config)
    if kind != "full" and seat is not None:
        fail(f'--seat {seat}: a seat point is for a full car ([vehicle] kind = "full"); {config} is a quarter car')
    try:
        objectives = [o.name for o in _objectives(objective or DEFAULT_OBJECTIVES, kind)]
    except ValueError as exc:
        fail(f"--objective: {exc}")
    check_out_dir(out, ("pareto.csv", "evaluations.csv", "pareto.png", "summary.json"))
    base = inline_lfds(load_design(config), Path(config).parent, str(config))
    build_vehicle(base, str(config))
    variables = vary_options(vary, base)
    return {
        "base": base,
        "variables": variables,
        "road": read_road(road),
        "objectives": objectives,
        "seat": seat_point(seat),
        "workers": workers,
    }


def _report(result) -> None:
    s = result.summary()
    cols = [v.column for v in result.variables] + [o.column for o in result.objectives]
    rows = []
    start = result.start
    rows.append(["start"] + [num(start[c], 5) for c in cols] + ["" if start["valid"] else f"invalid: {start['note']}"])
    for name, r in result.chosen().items():
        rows.append([name] + [num(r[c], 5) for c in cols] + [f"design {int(r['design'])}"])
    out = console()
    out.print(
        table(
            f"{s['designs_evaluated']} designs ({s['valid']} valid), {s['pareto_designs']} non-dominated, "
            f"{num(result.seconds, 3)} s",
            ["design"] + cols + ["note"],
            rows,
            right=tuple(range(1, len(cols) + 1)),
        )
    )
    invalid = s["designs_evaluated"] - s["valid"]
    if invalid:
        note(f"warning: {invalid} design(s) invalid (not in the Pareto set): see the note column of evaluations.csv")
    if not s["pareto_designs"]:
        note("warning: no valid design: no Pareto set")


def _writers(result, config) -> dict:
    name = result.base.get("name", Path(config).stem)  # the model's name (the file's stem when it has none)
    writers = {
        "pareto.csv": lambda p: result.to_pandas().to_csv(p, index=False),
        "evaluations.csv": lambda p: result.evaluations.to_csv(p, index=False),
        "pareto.png": lambda p: result.plot(p, title=f"{name}: design search (NSGA-II)"),
        "summary.json": lambda p: Path(p).write_text(dumps(result.summary()) + "\n"),
    }
    for name, row in result.chosen().items():
        writers[f"{name}.toml"] = (lambda r: lambda p: Path(p).write_text(result.to_toml(r)))(row)
    return writers
