"""The ``airspring`` command: check a configuration, linear theory, one harmonic point, sweeps.

Amplitudes in mm, frequencies in Hz, forces in N, stiffnesses in N/mm, energies in J, as
engineers write them; the library underneath works in SI. Results go to stdout, progress and
bookkeeping to stderr. Every user mistake prints one ``error: <message>`` line on stderr and
exits with status 2, and a command that fails writes no output files: everything is computed
first, then the ``--out`` directory is written in one go.
"""
from __future__ import annotations

import atexit
import gc
import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from .cli_support import (check_out_dir, check_stroke, console, cycles_option, describe_model, distinct, dumps,
                          fail, finite, note, num, positive, protocol_text, table, user_errors, write_outputs)

# A process that has loaded numba's compiled code spends 0.2-0.5 s in the final garbage collection
# at exit; frozen objects are left out of it.
atexit.register(gc.freeze)

app = typer.Typer(name="airspring", add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Thermo-fluid-dynamic simulation of air spring air damping systems (LFD). "
                       "Amplitudes in mm, frequencies in Hz; pressures absolute.")


def _opt(*names, metavar, help, **kw):
    """A typer option with a metavar in engineering units and no default shown."""
    return typer.Option(*names, metavar=metavar, help=help, show_default=kw.pop("show_default", False), **kw)


Config = Annotated[Path, typer.Argument(metavar="CONFIG", show_default=False,
                                        help="TOML configuration of the LFD (see examples/lfd_2chamber.toml).")]
Amplitudes = Annotated[Optional[list[float]], _opt("--amplitude", "-a", metavar="MM",
                                                    help="Amplitude in mm (repeatable).")]
Cycles = Annotated[Optional[int], _opt("--cycles", metavar="N",
                                       help="Rig protocol: N cycles from rest (default: the periodic steady state).")]
Out = Annotated[Optional[Path], _opt("--out", "-o", metavar="DIR", help="Directory for the output files.")]
#: amplitudes of ``check`` and ``linear`` when none is given [mm]
DEFAULT_AMPLITUDES_MM = (1.0, 2.0, 3.0)


def _version(value: bool):
    if value:
        from . import __version__
        typer.echo(f"airspring {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                               help="Print the version and exit.")] = False):
    """Thermo-fluid-dynamic simulation of air spring air damping systems (LFD)."""


def _load(config: Path):
    from .io.config import load_config
    return load_config(config)


def _amplitudes(values, default=None) -> list[float]:
    values = list(values or default or [])
    return distinct("--amplitude", [positive("--amplitude", a, "mm") for a in values], "mm")


# -- check -----------------------------------------------------------------------------------

@app.command()
def check(config: Config, amplitude: Amplitudes = None):
    """Validate a configuration and print the model with its linear-theory figures.

    f0_equivalent (nonlinear valves) is given for each --amplitude (default 1, 2, 3 mm).
    """
    with user_errors():
        amps = _amplitudes(amplitude, DEFAULT_AMPLITUDES_MM)
        model = _load(config)
        from .analysis.linear import linear_summary
        lin = linear_summary(model, [a * 1e-3 for a in amps])
        out = console()
        for part in describe_model(model, str(config), lin, amps):
            out.print(part)
        out.print("configuration OK")


# -- linear ----------------------------------------------------------------------------------

@app.command()
def linear(config: Config, amplitude: Amplitudes = None,
           json_: Annotated[bool, typer.Option("--json", help="Print one JSON object (keys carry units).")] = False):
    """Linear theory: c0, c_inf, tau, f0 and W_d,max per amplitude (default 1, 2, 3 mm).

    tau and f0 are those of the linearized valve (small-amplitude laminar limit); f0_equivalent
    is the amplitude-dependent tuning frequency of a nonlinear valve (describing function).
    """
    with user_errors():
        amps = _amplitudes(amplitude, DEFAULT_AMPLITUDES_MM)
        model = _load(config)
        from .analysis.linear import linear_summary
        lin = linear_summary(model, [a * 1e-3 for a in amps])
        data = {"model": model.name, "config": str(config),
                "c0_n_per_mm": lin["c0"] * 1e-3, "c_inf_n_per_mm": lin["c_inf"] * 1e-3,
                "tau_s": lin["tau"], "f0_hz": lin["f0"],
                "relaxation_frequencies_hz": lin["relaxation_frequencies"],
                "amplitude_mm": amps, "wd_max_j": lin["wd_max"], "f0_equivalent_hz": lin["f0_equivalent"]}
        if json_:
            typer.echo(dumps(data))
            return
        small = "linearized valve, small-amplitude laminar limit"
        rows = [["c0 (valve open)", num(data["c0_n_per_mm"]), "N/mm", "eq. (1), adiabatic, gas only"],
                ["c_inf (valve closed)", num(data["c_inf_n_per_mm"]), "N/mm", "eq. (5), adiabatic, gas only"],
                ["tau", num(data["tau_s"]), "s", small], ["f0", num(data["f0_hz"]), "Hz", small]]
        out = console()
        out.print(table(f"Linear theory of {model.name}", ["quantity", "value", "unit", "note"], rows, right=(1,)))
        how = ("Zener value (pi/2)(c_inf - c0) a^2, eq. (6)" if model.n_chambers == 2 and model.valves
               else "pi a^2 max Im K of the adiabatic network")
        f0e = lin["f0_equivalent"] or [None] * len(amps)
        out.print(table("Per amplitude", ["amplitude mm", "W_d,max J", "f0_equivalent Hz"],
                        [[num(a), num(w), num(f)] for a, w, f in zip(amps, lin["wd_max"], f0e)], right=(0, 1, 2)))
        out.print(f"W_d,max: {how}; f0_equivalent: describing function of the nonlinear valve (adiabatic)")


# -- harmonic --------------------------------------------------------------------------------

@app.command()
def harmonic(config: Config,
             amplitude: Annotated[float, _opt("--amplitude", "-a", metavar="MM", help="Amplitude in mm.")],
             frequency: Annotated[float, _opt("--frequency", "-f", metavar="HZ", help="Frequency in Hz.")],
             offset: Annotated[float, _opt("--offset", metavar="MM", help="Static compression in mm.",
                                           show_default=True)] = 0.0,
             cycles: Cycles = None, out: Out = None):
    """One harmonic operating point: c_dyn, W_d, loss angle (eq. (18), Figure 5).

    With --out DIR: loop.csv (the recorded period), loop.png (Figure 5) and summary.json.
    """
    with user_errors():
        a = positive("--amplitude", amplitude, "mm")
        f = positive("--frequency", frequency, "Hz")
        off = finite("--offset", offset, "mm")
        cycles = cycles_option(cycles)
        check_out_dir(out)
        model = _load(config)
        check_stroke(model, [a], off)
        from .analysis.harmonic import characterize
        what = protocol_text(cycles)
        note(f"computing {num(a)} mm at {num(f)} Hz ({what}) ...")
        kw = {"protocol": "periodic"} if cycles is None else {"protocol": "cycles", "cycles": cycles}
        r = characterize(model, a * 1e-3, f, offset=off * 1e-3, **kw)
        s = r.summary()
        summary = {"model": model.name, "config": str(config), "offset_mm": off, **s,
                   "cycles": cycles, "newton_iterations": r.iterations, "periods_integrated": r.periods}
        _print_harmonic(model, r, s, what, off)
        if out is not None:
            loop = r.to_pandas()
            files = write_outputs(out, {
                "loop.csv": lambda p: loop.to_csv(p, index=False),
                "loop.png": lambda p: r.plot(p),
                "summary.json": lambda p: p.write_text(dumps(summary) + "\n", encoding="utf-8")})
            note("wrote " + ", ".join(map(str, files)))


def _print_harmonic(model, r, s, what, off):
    out = console()
    rows = [["c_dyn", num(s["cdyn_n_per_mm"]), num(s["cdyn_gas_n_per_mm"]), num(s["cdyn_elements_n_per_mm"]),
             "N/mm"],
            ["W_d", num(s["wd_j"]), num(s["wd_gas_j"]), num(s["wd_elements_j"]), "J"],
            ["loss angle", num(s["loss_angle_deg"]), num(math.degrees(r.loss_angle_gas)), "", "deg"]]
    title = f"{model.name}: {num(s['amplitude_mm'])} mm at {num(s['frequency_hz'])} Hz"
    title += f" about {num(off)} mm" if off else ""
    out.print(table(title + f", {what}", ["", "total", "gas", "bellows", "unit"], rows, right=(1, 2, 3)))
    out.print(table("Mean gas temperature over the cycle", ["chamber", "K", "degC"],
                    [[n, num(t), num(t - 273.15, 4)] for n, t in zip(r.chamber_names, r.mean_temperature)],
                    right=(1, 2)))
    measure = ("relative residual of the periodic map" if r.protocol == "periodic"
               else "relative change of c_dyn over the last cycle")
    out.print(f"converged: {'yes' if r.converged else 'NO'} ({measure} {num(r.residual, 3)}; {what})")


# -- sweep -----------------------------------------------------------------------------------

def _frequencies(frequency, fmin, fmax, points) -> list[float]:
    grid = {"--fmin": fmin, "--fmax": fmax, "--points": points}
    given = [k for k, v in grid.items() if v is not None]
    if frequency and given:
        fail(f"give either --frequency or --fmin/--fmax/--points, not both (got --frequency and {given[0]})")
    if frequency:
        return distinct("--frequency", [positive("--frequency", f, "Hz") for f in frequency], "Hz")
    if not given:
        fail("missing frequencies: give --fmin HZ --fmax HZ --points N, or --frequency HZ (repeatable)")
    missing = [k for k in grid if grid[k] is None]
    if missing:
        fail(f"missing {', '.join(missing)}: a frequency grid needs --fmin, --fmax and --points")
    lo, hi = positive("--fmin", fmin, "Hz"), positive("--fmax", fmax, "Hz")
    if not lo < hi:
        fail(f"--fmin = {lo:g} Hz, --fmax = {hi:g} Hz: expected fmin < fmax")
    if points < 2:
        fail(f"--points = {points}: expected at least 2 points")
    import numpy as np
    return [float(x) for x in np.logspace(np.log10(lo), np.log10(hi), points)]


def _dask_executor(stack, address: str):
    try:
        from dask.distributed import Client
    except ImportError:
        fail("--scheduler needs dask.distributed, which is not installed: pip install 'airspring[dask]'")
    note(f"connecting to the dask scheduler at {address} ...")
    try:
        client = stack.enter_context(Client(address))
    except (OSError, ValueError) as exc:
        fail(f"--scheduler {address}: cannot connect to the dask scheduler ({exc})")
    return client.get_executor()


@app.command()
def sweep(config: Config, amplitude: Amplitudes = None,
          fmin: Annotated[Optional[float], _opt("--fmin", metavar="HZ", help="Lowest frequency in Hz.")] = None,
          fmax: Annotated[Optional[float], _opt("--fmax", metavar="HZ",
                                                help="Highest frequency in Hz (included).")] = None,
          points: Annotated[Optional[int], _opt("--points", metavar="N",
                                                help="Log-spaced frequencies from fmin to fmax.")] = None,
          frequency: Annotated[Optional[list[float]], _opt(
              "--frequency", "-f", metavar="HZ",
              help="Frequency in Hz (repeatable; instead of --fmin/--fmax/--points).")] = None,
          offset: Annotated[float, _opt("--offset", metavar="MM", help="Static compression in mm.",
                                        show_default=True)] = 0.0,
          cycles: Cycles = None,
          workers: Annotated[Optional[int], _opt("--workers", metavar="N",
                                                 help="Local worker processes (default: all cores).")] = None,
          scheduler: Annotated[Optional[str], _opt("--scheduler", metavar="ADDRESS",
                                                   help="Address of a dask.distributed scheduler to run on.")] = None,
          valve_area: Annotated[Optional[list[float]], _opt(
              "--valve-area", metavar="MM2",
              help="Orifice valve area in mm^2 (repeatable; one amplitude): Figure 6b.")] = None,
          out: Out = None):
    """c_dyn and W_d over amplitude x frequency (Figure 6), or valve area x frequency (Figure 6b).

    With --out DIR: sweep.csv (one row per point) and sweep.png (Figure 6).
    """
    import contextlib
    with user_errors(), contextlib.ExitStack() as stack:
        amps = _amplitudes(amplitude)
        if not amps:
            fail("missing --amplitude: give at least one amplitude in mm")
        freqs = _frequencies(frequency, fmin, fmax, points)
        off = finite("--offset", offset, "mm")
        cycles = cycles_option(cycles)
        if workers is not None and workers < 1:
            fail(f"--workers = {workers}: expected at least 1")
        if valve_area:
            areas = distinct("--valve-area", [positive("--valve-area", a, "mm^2") for a in valve_area], "mm^2")
            if len(amps) != 1:
                fail(f"--valve-area sweeps one amplitude; got {len(amps)} (--amplitude {', '.join(map(num, amps))})")
        check_out_dir(out)
        model = _load(config)
        check_stroke(model, amps, off)
        executor = _dask_executor(stack, scheduler) if scheduler else None
        from .analysis.sweep import SweepResult, sweep as run_sweep
        what = protocol_text(cycles)
        note(f"sweeping {len(amps)} amplitude{'s' * (len(amps) > 1)} x {len(freqs)} "
             f"frequenc{'ies' if len(freqs) > 1 else 'y'} ({what}) ...")
        kw = {"protocol": "periodic"} if cycles is None else {"protocol": "cycles", "cycles": cycles}
        if valve_area:
            from .analysis.sweep import valve_area_sweep
            result = valve_area_sweep(model, [a * 1e-6 for a in areas], amps[0] * 1e-3, freqs, offset=off * 1e-3,
                                      executor=executor, workers=workers, progress=True, **kw)
            df = result.table.drop(columns=["set"])
            _print_sweep(df, areas, freqs, what, group=("valve_area_mm2", "mm^2"))
        else:
            result = run_sweep(model, [a * 1e-3 for a in amps], freqs, offset=off * 1e-3, executor=executor,
                               workers=workers, progress=True, **kw)
            df = _sweep_table(result.table, amps, freqs)
            _print_sweep(df, amps, freqs, what)
        if out is not None:
            title = f"{model.name}: {what}"
            files = write_outputs(out, {"sweep.csv": lambda p: df.to_csv(p, index=False),
                                        "sweep.png": lambda p: SweepResult(df, result.group).plot(p, title=title)})
            note("wrote " + ", ".join(map(str, files)))


def _sweep_table(df, amps, freqs):
    """The sweep table of one model: without the ``set`` column, amplitudes exactly as given (mm)."""
    import numpy as np
    nf = len(freqs)
    given_a = np.repeat(amps, nf)
    if len(df) != len(amps) * nf or not np.allclose(df["amplitude_mm"], given_a, rtol=1e-9) \
            or not np.allclose(df["frequency_hz"], np.tile(freqs, len(amps)), rtol=1e-12):
        raise RuntimeError("sweep table is not ordered by amplitude, then frequency")  # a bug, not user input
    df = df.drop(columns=["set"]).copy()
    df["amplitude_mm"] = given_a
    return df


def _print_sweep(df, amps, freqs, what, group=("amplitude_mm", "mm")):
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
            mark = "" if r["converged"] else " *"
            row += [num(r["cdyn_n_per_mm"], 5) + mark, num(r["wd_j"], 4) + mark]
        rows.append(row)
    unit = group[1]
    cols = ["f Hz"] + [c for a in amps for c in (f"c_dyn N/mm {num(a)} {unit}", f"W_d J {num(a)} {unit}")]
    out = console()
    out.print(table(None, cols, rows, right=tuple(range(len(cols)))))
    n_conv, n = int(df["converged"].sum()), len(df)
    line = f"{n_conv} of {n} points converged ({what})"
    if n_conv < n:
        line += "; * marks points that did not converge"
    out.print(line)
    for k in [k for k in range(n) if failed.iloc[k]][:10]:
        r = df.iloc[k]
        note(f"point {num(r[group[0]])} {unit}, {num(r['frequency_hz'])} Hz failed: {r['error']}")


# -- simulate --------------------------------------------------------------------------------

@app.command()
def simulate(config: Config,
             displacement: Annotated[Path, _opt("--displacement", "-d", metavar="CSV",
                                                help="Displacement history: columns time_s, displacement_mm.")],
             out: Out = None):
    """Response to a measured or designed displacement history, from rest (cubic-spline interpolated).

    With --out DIR: history.csv (time_s, displacement_mm, force_n, gas and bellows forces,
    pressures, temperatures) and history.png.
    """
    with user_errors():
        check_out_dir(out)
        model = _load(config)
        from .analysis.history import simulate as run
        from .excitation import Sampled
        from .io.records import read_displacement
        t, z = read_displacement(displacement)
        note(f"simulating {len(t)} samples over {num(t[-1] - t[0])} s ...")
        r = run(model, Sampled(t, z))
        df = r.to_pandas()
        console().print(f"{displacement}: force {num(df['force_n'].min(), 6)} .. {num(df['force_n'].max(), 6)} N "
                        f"(gas {num(df['force_gas_n'].min(), 6)} .. {num(df['force_gas_n'].max(), 6)} N), "
                        f"{r.steps} integrator steps")
        if out is not None:
            files = write_outputs(out, {"history.csv": lambda p: df.to_csv(p, index=False),
                                        "history.png": lambda p: r.plot(p, title=f"{model.name}: {displacement.name}")})
            note("wrote " + ", ".join(map(str, files)))


from . import cli_identify  # noqa: E402,F401  (registers the analyze and fit commands)
