"""``airspring harmonic``, ``sweep`` and ``simulate``: the virtual test rig."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import (
    Amplitudes,
    Config,
    Cycles,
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
    load_model,
    workers_option,
)
from .support import (
    NOT_OK_EXIT,
    check_out_dir,
    check_stroke,
    console,
    cycles_option,
    distinct,
    dumps,
    fail,
    finite,
    integration_text,
    note,
    num,
    positive,
    protocol_text,
    table,
    user_errors,
    write_outputs,
)

__all__ = ["harmonic", "sweep", "simulate", "register"]


MaxTemperature = Annotated[
    float,
    _opt(
        "--max-temperature",
        metavar="DEGC",
        show_default=True,
        help="Largest plausible mean gas temperature in degC: a result above it is flagged not valid (exit status 3).",
    ),
]


def register(app: typer.Typer) -> None:
    """Add ``harmonic``, ``sweep`` and ``simulate`` to ``app``."""
    app.command()(harmonic)
    app.command()(sweep)
    app.command()(simulate)


# -- harmonic --------------------------------------------------------------------------------


def harmonic(
    config: Config,
    amplitude: Annotated[float, _opt("--amplitude", "-a", metavar="MM", help="Amplitude in mm.")],
    frequency: Annotated[float, _opt("--frequency", "-f", metavar="HZ", help="Frequency in Hz.")],
    offset: Annotated[float, _opt("--offset", metavar="MM", help="Static compression in mm.", show_default=True)] = 0.0,
    cycles: Cycles = None,
    max_temperature: MaxTemperature = 150.0,
    duration: Annotated[
        Optional[float],
        _opt(
            "--duration",
            metavar="S",
            show_default=False,
            help="Rig protocol from rest for this long (as --cycles, by time): cycles.csv and duty.png, one "
            "row per cycle (or per --every S).",
        ),
    ] = None,
    every: Annotated[
        Optional[float],
        _opt("--every", metavar="S", show_default=False, help="With --duration: one recorded cycle per S seconds."),
    ] = None,
    out: Out = None,
):
    """One harmonic operating point: c_dyn, W_d, loss angle (eq. (18), Figure 5).

    With --out DIR: loop.csv (the recorded period), loop.png (Figure 5) and summary.json.
    Exit status 3 when the result is not converged or not physically valid (the reason and
    the thermal balance are printed beside it). With --duration S the duty of a long run from
    rest instead: cycles.csv (cycle, time_s, cdyn_n_per_mm, wd_j, power_w, t_mean_<chamber>_k and
    t_wall_<chamber>_k of the walls that store heat), duty.png and summary.json; exit status 3
    when a mean gas temperature exceeds --max-temperature (the time it was crossed is printed).
    """
    if duration is not None or every is not None:
        return _duty(config, amplitude, frequency, offset, cycles, max_temperature, duration, every, out)
    with user_errors():
        a = positive("--amplitude", amplitude, "mm")
        f = positive("--frequency", frequency, "Hz")
        off = finite("--offset", offset, "mm")
        t_max = _max_temperature(max_temperature)
        cycles = cycles_option(cycles)
        check_out_dir(out, ("loop.csv", "loop.png", "summary.json"))
        model = load_model(config, rig=True)
        check_stroke(model, [a], off)
        from ..analysis.harmonic import characterize

        what = protocol_text(cycles)
        note(f"computing {num(a)} mm at {num(f)} Hz ({what}) ...")
        kw = {"protocol": "periodic"} if cycles is None else {"protocol": "cycles", "cycles": cycles}
        try:
            r = characterize(model, a * 1e-3, f, offset=off * 1e-3, max_temperature=t_max, **kw)
        except RuntimeError as exc:  # the integration left the physical range: nothing to show
            print(f"no result: {integration_text(exc, model.solver)}", file=sys.stderr)
            raise typer.Exit(NOT_OK_EXIT) from None
        s = r.summary()
        summary = {
            "model": model.name,
            "config": str(config),
            "offset_mm": off,
            **s,
            "cycles": cycles,
            "newton_iterations": r.iterations,
            "periods_integrated": r.periods,
        }
        _print_harmonic(model, r, s, what, off)
        if out is not None:
            loop = r.to_pandas()
            files = write_outputs(
                out,
                {
                    "loop.csv": lambda p: loop.to_csv(p, index=False),
                    "loop.png": lambda p: r.plot(p),
                    "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8"),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
    if not r.ok:
        note(f"warning: {r.warning()}")
        raise typer.Exit(NOT_OK_EXIT)


def _duty(config, amplitude, frequency, offset, cycles, max_temperature, duration, every, out):
    """``harmonic --duration``: a long run from rest, cycle by cycle (:func:`~airspring.analysis.duty.duty`)."""
    with user_errors():
        if cycles is not None:
            fail("--duration with --cycles: expected one of them (both give the rig protocol from rest)")
        if duration is None:
            fail(f"--every {every:g} s without --duration: expected --duration S with it")
        a = positive("--amplitude", amplitude, "mm")
        f = positive("--frequency", frequency, "Hz")
        off = finite("--offset", offset, "mm")
        d = positive("--duration", duration, "s")
        if d * f < 1:
            fail(f"--duration = {d:g} s is shorter than one cycle at {f:g} Hz; expected at least {num(1 / f, 4)} s")
        if every is not None:
            positive("--every", every, "s")
        t_max = _max_temperature(max_temperature)
        check_out_dir(out, ("cycles.csv", "duty.png", "summary.json"))
        model = load_model(config, rig=True)
        check_stroke(model, [a], off)
        from ..analysis.duty import duty
        from ..analysis.progress import ProgressBar

        n = max(1, int(round(d * f)))
        note(f"running {num(a)} mm at {num(f)} Hz from rest for {num(d)} s ({n} cycles) ...")
        bar = ProgressBar(True, n, "cycles")
        seen = [0]

        def advance(k):
            bar.advance(k - seen[0])
            seen[0] = k

        try:
            r = duty(model, a * 1e-3, f, d, offset=off * 1e-3, every=every, max_temperature=t_max, progress=advance)
        except RuntimeError as exc:
            print(f"no result: {integration_text(exc, model.solver)}", file=sys.stderr)
            raise typer.Exit(NOT_OK_EXIT) from None
        finally:
            bar.close()
        table_ = r.to_pandas()
        summary = {"model": model.name, "config": str(config), "offset_mm": off, **r.summary()}
        _print_duty(model, r, table_)
        if out is not None:
            files = write_outputs(
                out,
                {
                    "cycles.csv": lambda p: table_.to_csv(p, index=False),
                    "duty.png": lambda p: r.plot(p, title=f"{model.name}: {num(a)} mm at {num(f)} Hz from rest"),
                    "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8"),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
    if not r.valid:
        note(f"warning: not valid: {r.validity}")
        raise typer.Exit(NOT_OK_EXIT)


def _print_duty(model, r, frame):
    """A few rows of the duty (start, quarters, end) and its validity."""
    picks = sorted({0, len(frame) // 4, len(frame) // 2, 3 * len(frame) // 4, len(frame) - 1})
    cols = [c for c in frame.columns if c.startswith("t_")]
    rows = [
        [
            int(frame["cycle"][k]),
            num(frame["time_s"][k], 5),
            num(frame["cdyn_n_per_mm"][k], 5),
            num(frame["wd_j"][k], 4),
            num(frame["power_w"][k], 4),
            *(num(frame[c][k], 5) for c in cols),
        ]
        for k in picks
    ]
    console().print(
        table(
            f"{model.name}: {num(r.amplitude * 1e3)} mm at {num(r.frequency)} Hz from rest, "
            f"{len(frame)} recorded cycles",
            ["cycle", "t s", "c_dyn N/mm", "W_d J", "power W", *cols],
            rows,
            right=tuple(range(5 + len(cols))),
        )
    )
    console().print(
        f"valid: yes (mean gas temperatures below {num(r.max_temperature - 273.15, 4)} degC)"
        if r.valid
        else f"valid: NO ({r.validity})"
    )


def _max_temperature(degc: float) -> float:
    """--max-temperature in degC -> K, above absolute zero."""
    if not (math.isfinite(degc) and degc > -273.15):
        fail(f"--max-temperature = {degc:g} degC: expected a finite temperature above -273.15 degC")
    return degc + 273.15


def _print_harmonic(model, r, s, what, off):
    out = console()
    rows = [
        ["c_dyn", num(s["cdyn_n_per_mm"]), num(s["cdyn_gas_n_per_mm"]), num(s["cdyn_elements_n_per_mm"]), "N/mm"],
        ["W_d", num(s["wd_j"]), num(s["wd_gas_j"]), num(s["wd_elements_j"]), "J"],
        ["loss angle", num(s["loss_angle_deg"]), num(math.degrees(r.loss_angle_gas)), "", "deg"],
    ]
    title = f"{model.name}: {num(s['amplitude_mm'])} mm at {num(s['frequency_hz'])} Hz"
    title += f" about {num(off)} mm" if off else ""
    flags = [t for t, bad in (("NOT CONVERGED", not r.converged), ("NOT VALID", not r.valid)) if bad]
    title += f" [{', '.join(flags)}: see below]" if flags else ""
    out.print(table(title + f", {what}", ["", "total", "gas", "bellows", "unit"], rows, right=(1, 2, 3)))
    out.print(
        table(
            "Mean gas temperature over the cycle",
            ["chamber", "K", "degC"],
            [[n, num(t), num(t - 273.15, 4)] for n, t in zip(r.chamber_names, r.mean_temperature)],
            right=(1, 2),
        )
    )
    measure = (
        "relative residual of the periodic map"
        if r.protocol == "periodic"
        else "relative change of c_dyn over the last cycle"
    )
    out.print(f"converged: {'yes' if r.converged else 'NO'} ({measure} {num(r.residual, 3)}; {what})")
    if r.balance is not None:
        out.print(
            r.balance.text()
            + ("" if r.protocol == "periodic" else "; cycles from rest are not a periodic state: for information")
        )
    out.print(
        f"valid: yes (mean gas temperatures below {num(r.max_temperature - 273.15, 4)} degC, positive "
        f"temperatures, pressures and masses, W_d >= 0)"
        if r.valid
        else f"valid: NO ({r.validity})"
    )
    if r.continuation:
        out.print(f"found by {r.continuation}")
    if not r.ok:
        out.print("WARNING: the numbers above are not a periodic state of plausible temperature; do not use them")
        if r.thermal is not None:
            out.print(r.thermal.text())


# -- sweep -----------------------------------------------------------------------------------


def sweep(
    config: Config,
    amplitude: Amplitudes = None,
    fmin: Fmin = None,
    fmax: Fmax = None,
    points: Points = None,
    frequency: Frequencies = None,
    offset: Annotated[float, _opt("--offset", metavar="MM", help="Static compression in mm.", show_default=True)] = 0.0,
    cycles: Cycles = None,
    workers: Workers = None,
    executor: Executor = None,
    scheduler: Scheduler = None,
    valve_area: Annotated[
        Optional[list[float]],
        _opt("--valve-area", metavar="MM2", help="Orifice valve area in mm^2 (repeatable; one amplitude): Figure 6b."),
    ] = None,
    max_temperature: MaxTemperature = 150.0,
    out: Out = None,
):
    """c_dyn and W_d over amplitude x frequency (Figure 6), or valve area x frequency (Figure 6b).

    With --out DIR: sweep.csv (one row per point) and sweep.png (Figure 6). Exit status 3 when
    a point did not converge, is not physically valid or failed (the table marks and counts them).
    """
    import contextlib

    with user_errors(), contextlib.ExitStack() as stack:
        amps = amplitudes(amplitude)
        if not amps:
            fail("missing --amplitude: give at least one amplitude in mm")
        freqs = frequencies(frequency, fmin, fmax, points)
        off = finite("--offset", offset, "mm")
        t_max = _max_temperature(max_temperature)
        cycles = cycles_option(cycles)
        n_workers = workers_option(workers, scheduler)
        kind = executor_option(executor, scheduler)
        if valve_area:
            areas = distinct("--valve-area", [positive("--valve-area", a, "mm^2") for a in valve_area], "mm^2")
            if len(amps) != 1:
                fail(f"--valve-area sweeps one amplitude; got {len(amps)} (--amplitude {', '.join(map(num, amps))})")
        check_out_dir(out, ("sweep.csv", "sweep.png"))
        model = load_model(config, rig=True)
        if valve_area and not any(v.sized_by_area for v in model.valves):
            kinds = ", ".join(f"valve[{k}] {v.kind}" for k, v in enumerate(model.valves)) or "no valve"
            fail(
                f"--valve-area sets the area of the orifice valves, but {config} has none ({kinds}); expected a "
                f'configuration with a valve sized by its area (kind = "orifice")'
            )
        check_stroke(model, amps, off)
        executor = dask_executor(stack, scheduler) or kind
        from ..analysis.sweep import SweepResult
        from ..analysis.sweep import sweep as run_sweep

        what = protocol_text(cycles)
        note(
            f"sweeping {len(amps)} amplitude{'s' * (len(amps) > 1)} x {len(freqs)} "
            f"frequenc{'ies' if len(freqs) > 1 else 'y'} ({what}) ..."
        )
        kw = {"protocol": "periodic"} if cycles is None else {"protocol": "cycles", "cycles": cycles}
        if valve_area:
            from ..analysis.sweep import valve_area_sweep

            result = valve_area_sweep(
                model,
                [a * 1e-6 for a in areas],
                amps[0] * 1e-3,
                freqs,
                offset=off * 1e-3,
                executor=executor,
                workers=n_workers,
                progress=True,
                max_temperature=t_max,
                **kw,
            )
            df = result.table.drop(columns=["set"])
            _print_sweep(df, areas, freqs, what, model.solver, group=("valve_area_mm2", "mm^2"))
        else:
            result = run_sweep(
                model,
                [a * 1e-3 for a in amps],
                freqs,
                offset=off * 1e-3,
                executor=executor,
                workers=n_workers,
                progress=True,
                max_temperature=t_max,
                **kw,
            )
            df = _sweep_table(result.table, amps, freqs)
            _print_sweep(df, amps, freqs, what, model.solver)
        if out is not None:
            title = f"{model.name}: {what}"
            files = write_outputs(
                out,
                {
                    "sweep.csv": lambda p: df.to_csv(p, index=False),
                    "sweep.png": lambda p: SweepResult(df, result.group).plot(p, title=title),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
    if not result.ok:
        raise typer.Exit(NOT_OK_EXIT)


def _sweep_table(df, amps, freqs):
    """The sweep table of one model: without the ``set`` column, amplitudes exactly as given (mm)."""
    import numpy as np

    nf = len(freqs)
    given_a = np.repeat(amps, nf)
    if (
        len(df) != len(amps) * nf
        or not np.allclose(df["amplitude_mm"], given_a, rtol=1e-9)
        or not np.allclose(df["frequency_hz"], np.tile(freqs, len(amps)), rtol=1e-12)
    ):
        raise RuntimeError("sweep table is not ordered by amplitude, then frequency")  # a bug, not user input
    df = df.drop(columns=["set"]).copy()
    df["amplitude_mm"] = given_a
    return df


def _print_sweep(df, amps, freqs, what, solver, group=("amplitude_mm", "mm")):
    """The c_dyn / W_d table, one column pair per value of ``amps`` (amplitudes, or valve areas with ``group``)."""
    nf, rows = len(freqs), []
    failed = df["error"].notna() if "error" in df else df["converged"] & False
    for j, f in enumerate(freqs):
        row = [num(f, 4)]
        for k in range(len(amps)):
            r = df.iloc[k * nf + j]
            if failed.iloc[k * nf + j]:
                row += ["failed", "failed"]
                continue
            mark = ("" if r["converged"] else " *") + ("" if r["valid"] else " !")
            row += [num(r["cdyn_n_per_mm"], 5) + mark, num(r["wd_j"], 4) + mark]
        rows.append(row)
    unit = group[1]
    cols = ["f Hz"] + [c for a in amps for c in (f"c_dyn N/mm {num(a)} {unit}", f"W_d J {num(a)} {unit}")]
    out = console()
    out.print(table(None, cols, rows, right=tuple(range(len(cols))), group=2))
    n_conv, n_valid, n = int(df["converged"].sum()), int(df["valid"].sum()), len(df)
    n_failed = int(failed.sum())
    line = (
        f"{n_conv} of {n} points converged, {n_valid} of {n} valid"
        + (f", {n_failed} failed" if n_failed else "")
        + f" ({what})"
    )
    marks = [
        m
        for m, bad in (
            ("* marks points that did not converge", n_conv < n),
            ("! points that are not physically valid", n_valid < n),
        )
        if bad
    ]
    if marks:
        line += "; " + ", ".join(marks)
    out.print(line)
    if "energy_balance_residual" in df and df["energy_balance_residual"].notna().any():
        from ..analysis.energy import BALANCE_TOL

        worst = float(df["energy_balance_residual"].max())
        rig = "; cycles from rest: for information" if "cycles" in what else ""
        out.print(
            f"cycle energy balance (work done on the gas = heat it lost): largest residual {num(worst, 3)} "
            f"(tolerance {num(BALANCE_TOL, 3)}{rig})"
        )
    if n_conv < n or n_valid < n:
        out.print("WARNING: marked points are not periodic states of plausible temperature; do not use their numbers")
    for k in [k for k in range(n) if failed.iloc[k]][:10]:
        r = df.iloc[k]
        note(
            f"point {num(r[group[0]])} {unit}, {num(r['frequency_hz'])} Hz failed: "
            f"{integration_text(r['error'], solver)}"
        )
    bad = [k for k in range(n) if not failed.iloc[k] and not (df["converged"].iloc[k] and df["valid"].iloc[k])]
    for k in bad[:10]:
        r = df.iloc[k]
        why = [w for w, c in (("not converged", not r["converged"]), (r["validity"], not r["valid"])) if c]
        if isinstance(r.get("thermal_case"), str):
            t_eq = r["thermal_equilibrium_k"]
            eq = "no equilibrium" if not math.isfinite(t_eq) else f"equilibrium {num(t_eq, 4)} K"
            why.append(
                f"thermal balance: {r['thermal_case']}, {eq}, "
                f"rising {num(r['thermal_rise_k_per_cycle'], 3)} K per cycle from rest"
            )
        note(f"point {num(r[group[0]])} {unit}, {num(r['frequency_hz'])} Hz: {'; '.join(why)}")
    if len(bad) > 10:
        note(f"... and {len(bad) - 10} more points not converged or not valid (see the table)")


# -- simulate --------------------------------------------------------------------------------


def simulate(
    config: Config,
    displacement: Annotated[
        Path, _opt("--displacement", "-d", metavar="CSV", help="Displacement history: columns time_s, displacement_mm.")
    ],
    out: Out = None,
):
    """Response to a measured or designed displacement history, from rest (cubic-spline interpolated).

    With --out DIR: history.csv (time_s, displacement_mm, force_n, gas and bellows forces,
    pressures, temperatures) and history.png.
    """
    with user_errors():
        check_out_dir(out, ("history.csv", "history.png"))
        model = load_model(config, rig=True)
        from ..analysis.history import simulate as run
        from ..excitation import Sampled
        from ..io.records import read_displacement

        t, z = read_displacement(displacement)
        note(f"simulating {len(t)} samples over {num(t[-1] - t[0])} s ...")
        r = run(model, Sampled(t, z))
        df = r.to_pandas()
        console().print(
            f"{displacement}: force {num(df['force_n'].min(), 6)} .. {num(df['force_n'].max(), 6)} N "
            f"(gas {num(df['force_gas_n'].min(), 6)} .. {num(df['force_gas_n'].max(), 6)} N), "
            f"{r.steps} integrator steps"
        )
        if out is not None:
            files = write_outputs(
                out,
                {
                    "history.csv": lambda p: df.to_csv(p, index=False),
                    "history.png": lambda p: r.plot(p, title=f"{model.name}: {displacement.name}"),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
