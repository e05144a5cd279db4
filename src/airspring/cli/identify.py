"""``airspring analyze`` and ``airspring fit dma|pleat|lfd|figure8``: measured records and identification.

Same conventions as the other sub-commands: engineering units, results on stdout, one ``error:``
line and exit status 2 for a user mistake, output files written all or nothing. Plots of data
read from files whose header says "synthetic" say so in their titles.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import Out
from .support import (
    NOT_OK_EXIT,
    check_out_dir,
    console,
    counting,
    dumps,
    fail,
    note,
    num,
    positive,
    table,
    user_errors,
    write_outputs,
)

__all__ = ["register", "analyze", "fit_dma", "fit_pleat", "fit_lfd", "fit_figure8"]

#: the files ``fit lfd`` and ``fit figure8`` may write into --out DIR
CALIBRATION_FILES = (
    "figure8.png",
    "calibration.csv",
    "calibration_bellows.csv",
    "calibration_coulomb.csv",
    "calibrated.toml",
    "heat_laws.csv",
)

fit_app = typer.Typer(
    name="fit",
    no_args_is_help=True,
    rich_markup_mode=None,
    help="Identify the bellows (DMA, pleat test) and calibrate the whole LFD (rig records).",
)


def register(app: typer.Typer) -> None:
    """Add ``analyze`` and the ``fit`` group to ``app``."""
    app.command()(analyze)
    app.add_typer(fit_app, name="fit")


def _label(synthetic: bool, text: str) -> str:
    return f"{text} (synthetic data)" if synthetic else text


def _fragment_text(fragment: dict, source: str) -> str:
    from ..io.config import fragment_to_toml

    return f"# {source}\n" + fragment_to_toml(fragment)


# -- analyze ---------------------------------------------------------------------------------


def analyze(
    path: Annotated[
        Path,
        typer.Argument(
            metavar="FILE_OR_DIR",
            show_default=False,
            help="A rig record (CSV: time_s, displacement_mm, force_n) or a directory of them.",
        ),
    ],
    out: Out = None,
):
    """Characteristics of measured records: c_dyn, W_d and loss angle per cycle and per record.

    With --out DIR: for a file, cycles.csv and summary.json; for a directory, records.csv
    and records.png (Figure-6 style: c_dyn and W_d over frequency, one curve per amplitude).
    """
    with user_errors():
        check_out_dir(out, ("records.csv", "records.png", "cycles.csv", "summary.json"))
        if not path.exists():
            fail(f"{path}: no such file or directory")
        from ..analysis.records import analyze_record
        from ..io.records import read_record

        if path.is_dir():
            df, problems = _analyze_good_records(path)
            synthetic = bool(df["synthetic"].any()) if "synthetic" in df else False
            rows = [
                [
                    r["file"],
                    num(r["amplitude_mm"], 4),
                    num(r["frequency_hz"], 4),
                    num(r["cdyn_n_per_mm"], 5),
                    num(r["cdyn_se_n_per_mm"], 2),
                    num(r["wd_j"], 4),
                    num(r["loss_angle_deg"], 4),
                    int(r["cycles"]),
                    "yes" if r["drift"] else ("n/a (1 cycle)" if int(r["cycles"]) < 2 else ""),
                ]
                for _, r in df.iterrows()
            ]
            console().print(
                table(
                    _label(synthetic, f"{len(df)} records in {path}"),
                    [
                        "file",
                        "amplitude mm",
                        "f Hz",
                        "c_dyn N/mm",
                        "se N/mm",
                        "W_d J",
                        "loss angle deg",
                        "cycles",
                        "drift",
                    ],
                    rows,
                    right=(1, 2, 3, 4, 5, 6, 7),
                )
            )
            if out is not None:
                from ..plotting_records import plot_record_sweep

                title = _label(synthetic, f"measured records: {path.name}")
                files = write_outputs(
                    out,
                    {
                        "records.csv": lambda p: df.to_csv(p, index=False),
                        "records.png": lambda p: plot_record_sweep(df, p, title),
                    },
                )
                note("wrote " + ", ".join(map(str, files)))
            _exit_if_partial(problems)
            return
        rec = read_record(path)
        an = analyze_record(rec)
        for text in an.notes:
            note(f"note: {text}")
        s = an.summary()
        cyc = an.to_pandas()
        rows = [
            [int(r["cycle"]), num(r["cdyn_n_per_mm"], 5), num(r["wd_j"], 4), num(r["loss_angle_deg"], 4)]
            for _, r in cyc.iterrows()
        ]
        out_c = console()
        out_c.print(
            _label(
                rec.synthetic,
                f"{path}: {num(s['amplitude_mm'], 4)} mm at {num(s['frequency_hz'], 5)} Hz, {s['cycles']} cycles",
            )
        )
        out_c.print(table(None, ["cycle", "c_dyn N/mm (raw)", "W_d J", "loss angle deg"], rows, right=(0, 1, 2, 3)))
        out_c.print(
            f"record: c_dyn {num(s['cdyn_n_per_mm'], 5)} N/mm (standard error {num(s['cdyn_se_n_per_mm'], 2)}, "
            f"95 % interval {num(s['cdyn_ci_low_n_per_mm'], 5)}-{num(s['cdyn_ci_high_n_per_mm'], 5)}; "
            f"loop model of all cycles, noise bias removed), "
            f"W_d {num(s['wd_j'], 4)} J, loss angle {num(s['loss_angle_deg'], 4)} deg, "
            f"force noise {num(s['force_noise_n'], 3)} N"
            + (
                "; DRIFT between cycles"
                if s["drift"]
                else "; drift cannot be judged from one cycle"
                if s["cycles"] < 2
                else "; no drift between cycles"
            )
        )
        if out is not None:
            files = write_outputs(
                out,
                {
                    "cycles.csv": lambda p: cyc.to_csv(p, index=False),
                    "summary.json": lambda p: p.write_text(dumps(s) + "\n", encoding="utf-8"),
                },
            )
            note("wrote " + ", ".join(map(str, files)))


# -- fit -------------------------------------------------------------------------------------


@fit_app.command("dma")
def fit_dma(
    path: Annotated[
        Path,
        typer.Argument(
            metavar="FILE",
            show_default=False,
            help="DMA table: frequency_hz, storage_stiffness_n_per_mm, loss_angle_deg.",
        ),
    ],
    out: Out = None,
):
    """Generalized Maxwell model (Prony series) from a DMA by non-negative least squares.

    With --out DIR: maxwell.toml (a bellows fragment the configuration accepts) and dma_fit.png.
    """
    with user_errors():
        check_out_dir(out, ("maxwell.toml", "dma_fit.png"))
        from ..identification.dma import fit_maxwell_record
        from ..io.records import read_dma

        dma = read_dma(path)
        fit = fit_maxwell_record(dma)
        m = fit.maxwell
        rows = [[num(c * 1e-3, 5), num(t, 4)] for c, t in zip(m.stiffness, m.relaxation_time)]
        out_c = console()
        out_c.print(
            table(
                _label(dma.synthetic, f"Maxwell branches fitted to {path}"),
                ["stiffness N/mm", "relaxation time s"],
                rows,
                right=(0, 1),
            )
        )
        out_c.print(
            f"{fit.n_branches} branch{'' if fit.n_branches == 1 else 'es'} (corrected Akaike criterion), "
            f"elastic stiffness "
            f"{num(fit.elastic_stiffness * 1e-3, 5)} N/mm; fit error: storage stiffness "
            f"{num(100 * fit.storage_rms_error, 3)} % RMS, "
            f"loss angle {num(fit.loss_angle_rms_error_deg, 3)} deg RMS; "
            f"residual/noise {num(fit.noise_ratio, 3)} (stated noise {num(100 * fit.storage_noise, 2)} %, "
            f"{num(fit.loss_angle_noise_deg, 2)} deg)"
        )
        for text in fit.notes:
            note(f"note: {text}")
        if not fit.noise_ratio <= 1.3:
            note(
                f"warning: the fit does not reach the stated noise (residual/noise {num(fit.noise_ratio, 3)} > 1.3): "
                "the model cannot follow the data, or the noise is larger than stated"
            )
        if out is not None:
            frag = _fragment_text(fit.to_toml_fragment(), f"generalized Maxwell model fitted to {path}")
            files = write_outputs(
                out,
                {
                    "maxwell.toml": lambda p: p.write_text(frag, encoding="utf-8"),
                    "dma_fit.png": lambda p: fit.plot(p, title=_label(dma.synthetic, "DMA: generalized Maxwell fit")),
                },
            )
            note("wrote " + ", ".join(map(str, files)))


@fit_app.command("pleat")
def fit_pleat(
    path: Annotated[
        Path, typer.Argument(metavar="DIR", show_default=False, help="Directory of double rolling pleat test records.")
    ],
    dma: Annotated[
        Optional[Path],
        typer.Option(
            "--dma", metavar="FILE", show_default=False, help="DMA table: fit the Maxwell part first and subtract it."
        ),
    ] = None,
    out: Out = None,
):
    """Masing model (Jenkins elements in parallel) from pleat-test loops by non-negative least squares.

    With --out DIR: bellows.toml (spring + Masing [+ Maxwell]) and pleat_fit.png.
    """
    with user_errors():
        check_out_dir(out, ("bellows.toml", "pleat_fit.png"))
        fit, synthetic, _, problems = _pleat(path, dma)
        ms = fit.masing
        rows = [[num(k * 1e-3, 5), num(f, 4), num(f / k * 1e3, 4)] for k, f in zip(ms.stiffness, ms.slip_force)]
        out_c = console()
        out_c.print(
            table(
                _label(synthetic, f"Masing elements fitted to {path}"),
                ["stiffness N/mm", "slip force N", "slip at mm"],
                rows,
                right=(0, 1, 2),
            )
        )
        out_c.print(
            f"spring {num(fit.spring_stiffness * 1e-3, 5)} N/mm; "
            f"force residual {num(fit.residual_rms, 3)} N RMS "
            f"(noise {num(fit.noise, 3)} N)"
        )
        tb = fit.table
        out_c.print(
            table(
                "per record",
                ["amplitude mm", "c_dyn meas N/mm", "c_dyn fit N/mm", "W_d meas J", "W_d fit J"],
                [
                    [
                        num(r["amplitude_mm"], 4),
                        num(r["cdyn_measured_n_per_mm"], 5),
                        num(r["cdyn_fitted_n_per_mm"], 5),
                        num(r["wd_measured_j"], 4),
                        num(r["wd_fitted_j"], 4),
                    ]
                    for _, r in tb.iterrows()
                ],
                right=(0, 1, 2, 3, 4),
            )
        )
        if out is not None:
            frag = _fragment_text(fit.to_toml_fragment(), f"bellows fitted to the pleat test {path}")
            files = write_outputs(
                out,
                {
                    "bellows.toml": lambda p: p.write_text(frag, encoding="utf-8"),
                    "pleat_fit.png": lambda p: fit.plot(p, title=_label(synthetic, "pleat test: Masing fit")),
                },
            )
            note("wrote " + ", ".join(map(str, files)))
    _exit_if_partial(problems)


def _pleat(path: Path, dma: Optional[Path]):
    """Fit the pleat tests of ``path`` (the good ones; the bad ones named on stderr) -> (fit, synthetic, DMA fit,
    problems)."""
    from ..analysis.records import analyze_record
    from ..identification.dma import fit_maxwell_record
    from ..identification.pleat import fit_masing
    from ..io.records import RecordError, read_dma, read_record

    if not path.is_dir():
        fail(f"{path}: expected a directory of pleat test records")
    files = sorted(path.glob("*.csv"))
    if not files:
        fail(f"{path}: no *.csv records")
    records, problems = [], []
    for f in files:
        try:
            rec = read_record(f)
            for text in analyze_record(rec).notes:
                note(f"note: {f.name}: {text}")
            records.append(rec)
        except RecordError as exc:
            problems.append(str(exc))
            note(f"error: {exc}")
    if not records:
        fail(f"{path}: none of the {len(files)} pleat test records could be analyzed")
    dma_fit = fit_maxwell_record(read_dma(dma)) if dma is not None else None
    maxwell = dma_fit.maxwell if dma_fit is not None else None
    return fit_masing(records, maxwell=maxwell), any(r.synthetic for r in records), dma_fit, problems


Params = Annotated[
    list[str],
    typer.Option(
        "--param",
        "-p",
        metavar="NAME",
        show_default=False,
        help="Parameter to fit (repeatable): discharge_coefficient, "
        "heat_transfer_coefficient, heat_transfer.conductivity, "
        "coulomb.slip_force, spring.stiffness, "
        "masing.scale, maxwell.scale.",
    ),
]


@fit_app.command("lfd")
def fit_lfd(
    config: Annotated[
        Path,
        typer.Argument(
            metavar="CONFIG", show_default=False, help="TOML configuration of the LFD (with its bellows elements)."
        ),
    ],
    rig: Annotated[
        Path,
        typer.Argument(
            metavar="RIG_DIR", show_default=False, help="Directory of harmonic rig records of the whole LFD."
        ),
    ],
    param: Params,
    fmin: Annotated[
        Optional[float],
        typer.Option("--fmin", metavar="HZ", show_default=False, help="Use only records at or above this frequency."),
    ] = None,
    fmax: Annotated[
        Optional[float],
        typer.Option("--fmax", metavar="HZ", show_default=False, help="Use only records at or below this frequency."),
    ] = None,
    compare_heat_laws: Annotated[
        bool,
        typer.Option(
            "--compare-heat-laws",
            help="Also calibrate each heat-transfer law (constant: its coefficient, "
            "conduction: its conductivity) with the other parameters and rank "
            "them by AICc of the residuals (heat_laws.csv).",
        ),
    ] = False,
    out: Out = None,
):
    """Calibrate chosen parameters of the whole LFD against rig records (least squares on c_dyn and W_d).

    With --out DIR: calibrated.toml (the complete calibrated model: a configuration), calibration.csv
    and figure8.png (measured points and the model's c_dyn over a dense frequency grid, one panel per
    amplitude). Records that cannot be analyzed are named on stderr and left out; the results of
    the others are written and the exit status is 3. With --compare-heat-laws also heat_laws.csv
    (law, parameter, value, residual sum of squares, equations, AICc; best first).
    """
    with user_errors():
        for k, name in enumerate(param):
            if name in param[:k]:
                fail(f"--param {name} is given twice; expected each parameter once")
        _frequency_window(fmin, fmax)
        check_out_dir(out, CALIBRATION_FILES)
        from ..identification.calibration import calibrate
        from ..vehicle.config import load_config

        model = load_config(config)
        if not rig.is_dir():
            fail(f"{rig}: expected a directory of rig records")
        records, problems = _analyze_good_records(rig)
        _records_in_window(records, fmin, fmax)
        note(f"calibrating {', '.join(param)} on {len(records)} records ...")
        with counting("calibrating") as advance:
            res = calibrate(model, records, list(param), fmin=fmin, fmax=fmax, label=model.name, progress=advance)
        synthetic = bool(records["synthetic"].any())
        bad_fit = _print_calibration(res, synthetic)
        extra = {}
        if compare_heat_laws:
            extra["heat_laws.csv"] = _compare_heat_laws(model, records, list(param), fmin, fmax, synthetic)
        if out is not None:
            _write_calibrations(out, [res], synthetic, config, extra)
    if bad_fit:
        note(
            f"warning: {res.label}: the fit does not follow the records ({bad_fit[-1]}); "
            f"{_missing_hint(model)}; exit status {NOT_OK_EXIT}"
        )
    _exit_if_partial(problems)
    if bad_fit:
        raise typer.Exit(NOT_OK_EXIT)


def _frequency_window(fmin, fmax) -> None:
    """``--fmin`` and ``--fmax`` of ``fit lfd``: positive, and fmin <= fmax when both are given."""
    for name, value in (("--fmin", fmin), ("--fmax", fmax)):
        if value is not None:
            positive(name, value, "Hz")
    if fmin is not None and fmax is not None and fmin > fmax:
        fail(f"--fmin = {fmin:g} Hz, --fmax = {fmax:g} Hz: expected fmin <= fmax")


def _records_in_window(records, fmin, fmax) -> None:
    """Fail naming ``--fmin``/``--fmax`` when no record lies inside the window (with the records' range)."""
    f = records["frequency_hz"].to_numpy(float)
    inside = (f >= (fmin if fmin is not None else -math.inf)) & (f <= (fmax if fmax is not None else math.inf))
    if not inside.any():
        given = " ".join(f"{k} {v:g} Hz" for k, v in (("--fmin", fmin), ("--fmax", fmax)) if v is not None)
        fail(
            f"{given}: no record inside (the {len(f)} records lie at {num(f.min(), 3)} .. {num(f.max(), 3)} Hz); "
            f"expected a window that keeps at least one record"
        )


def _analyze_good_records(directory: Path):
    """Analyze the good records of ``directory``; name the bad ones on stderr -> (table, problems).

    Fails (exit 2) when none is good.
    """
    from ..analysis.records import analyze_directory_partial

    records, problems = analyze_directory_partial(directory)
    for text in problems:
        note(f"error: {text}")
    for _, r in records.iterrows():
        if r.get("notes"):
            note(f"note: {r['file']}: {r['notes']}")
    if records.empty:
        fail(f"{directory}: none of the {len(problems)} records could be analyzed")
    return records, problems


def _exit_if_partial(problems) -> None:
    if problems:
        note(
            f"{len(problems)} record(s) left out (named above); the results of the others were written: "
            f"exit status {NOT_OK_EXIT}"
        )
        raise typer.Exit(NOT_OK_EXIT)


@fit_app.command("figure8")
def fit_figure8(
    config: Annotated[
        Path, typer.Argument(metavar="CONFIG", show_default=False, help="TOML configuration of the LFD (gas only).")
    ],
    rig: Annotated[Path, typer.Option("--rig", metavar="DIR", show_default=False, help="Directory of rig records.")],
    dma: Annotated[Path, typer.Option("--dma", metavar="FILE", show_default=False, help="DMA table.")],
    pleat: Annotated[
        Path, typer.Option("--pleat", metavar="DIR", show_default=False, help="Directory of pleat test records.")
    ],
    fmin: Annotated[
        float, typer.Option("--coulomb-fmin", metavar="HZ", help="Fit window of the Coulomb model (the paper: 0.8 Hz).")
    ] = 0.8,
    out: Out = None,
):
    """The paper's Figure 8 and its remedy: gas + Coulomb friction calibrated above 0.8 Hz, against gas +
    Maxwell (DMA) + Masing (pleat test) calibrated on all records.

    The discharge and heat transfer coefficients of the second are fitted with the bellows held at
    its identification, whose uncertainty is carried into their 95 % intervals; each record is
    weighted by its measurement error and the bellows' relative error in quadrature.

    With --out DIR: figure8.png, calibration_coulomb.csv, calibration_bellows.csv and
    calibrated.toml (the complete gas + Maxwell + Masing model: a configuration).
    """
    with user_errors():
        check_out_dir(out, CALIBRATION_FILES)
        from ..identification.calibration import bellows_nuisance, calibrate
        from ..physics.elements import Coulomb, Spring
        from ..vehicle.config import load_config

        model = load_config(config).replace(elements=())
        records, problems = _analyze_good_records(rig)
        fit, _, dma_fit, bad_pleat = _pleat(pleat, dma)
        problems = problems + bad_pleat
        bellows = [Spring(fit.spring_stiffness)] + [e for e in (fit.masing, fit.maxwell) if e is not None]
        start = model.replace(elements=tuple(bellows))
        nuisance = bellows_nuisance(start, dma_fit, fit)
        note(
            "calibrating gas + Coulomb friction above "
            f"{num(fmin)} Hz, then gas + Maxwell + Masing on all {len(records)} records ..."
        )
        with counting("gas + Coulomb") as advance:
            coul = calibrate(
                model.replace(elements=(Coulomb(20.0),)),
                records,
                ["discharge_coefficient", "heat_transfer_coefficient", "coulomb.slip_force"],
                fmin=fmin,
                label=f"gas + Coulomb (fitted > {fmin:g} Hz)",
                progress=advance,
            )
        with counting("gas + Maxwell + Masing") as advance:
            full = calibrate(
                start,
                records,
                ["discharge_coefficient", "heat_transfer_coefficient"],
                label="gas + Maxwell + Masing",
                progress=advance,
                nuisance=nuisance,
                model_error=max(nuisance.values(), default=None),
            )
        synthetic = bool(records["synthetic"].any())
        for res in (coul, full):
            _print_calibration(res, synthetic)
        if out is not None:
            _write_calibrations(out, [full, coul], synthetic, config)
    _exit_if_partial(problems)


def _print_calibration(res, synthetic):
    out_c = console()
    rows = [[n, num(v, 5), num(lo, 5), num(hi, 5)] for n, (v, lo, hi) in res.parameters().items()]
    out_c.print(
        table(
            _label(synthetic, f"{res.label}: fitted parameters (SI) with 95 % confidence intervals"),
            ["parameter", "value", "low", "high"],
            rows,
            right=(1, 2, 3),
        )
    )
    if res.nuisance:
        out_c.print(
            "intervals include the identified bellows' uncertainty (relative 1 sigma: "
            + ", ".join(f"{k} {num(100 * v, 2)} %" for k, v in res.nuisance.items())
            + ")"
        )
    t = res.table
    out_c.print(
        table(
            None,
            [
                "amplitude mm",
                "f Hz",
                "fitted",
                "c_dyn meas N/mm",
                "c_dyn sim N/mm",
                "error %",
                "W_d meas J",
                "W_d sim J",
                "error %",
            ],
            [
                [
                    num(r["amplitude_mm"], 3),
                    num(r["frequency_hz"], 3),
                    "yes" if r["fitted"] else "",
                    num(r["cdyn_measured_n_per_mm"], 5),
                    num(r["cdyn_simulated_n_per_mm"], 5),
                    num(r["cdyn_error_pct"], 3),
                    num(r["wd_measured_j"], 4),
                    num(r["wd_simulated_j"], 4),
                    num(r["wd_error_pct"], 3),
                ]
                for _, r in t.iterrows()
            ],
            right=tuple(range(9)),
            key=2,
        )
    )
    problems = res.problems()
    noise = (
        ""
        if res.noise_ratio != res.noise_ratio
        else f"; residuals {num(res.noise_ratio, 3)} times the records' noise (RMS over their standard errors)"
    )
    if not problems:
        out_c.print(f"{res.label}: converged after {res.evaluations} model evaluations ({res.message}){noise}")
    else:
        out_c.print(
            f"{res.label}: NOT A GOOD FIT after {res.evaluations} model evaluations ({res.message}): "
            + "; ".join(problems)
        )
        out_c.print("WARNING: the fitted values above do not describe the records; do not use them as they are")
    return problems


def _missing_hint(model) -> str:
    """What a fit that does not follow its records most likely lacks."""
    if not model.elements:
        return (
            "the configuration has no bellows elements, while rig records of a whole LFD carry the bellows' "
            "force too: add them ([[element]] or [bellows]; `airspring fit dma` and `airspring fit pleat` "
            "identify them), or fit a parameter that stands in for them"
        )
    return "fit more parameters (--param), or check the configuration's chambers and valves against the rig"


def _compare_heat_laws(model, records, param, fmin, fmax, synthetic):
    """Rank the heat-transfer laws by AICc (:func:`~airspring.identification.calibration.compare_heat_laws`);
    prints the ranking, returns the writer of heat_laws.csv."""
    import pandas as pd

    from ..identification.calibration import compare_heat_laws

    note("calibrating each heat-transfer law for --compare-heat-laws ...")
    with counting("comparing heat laws") as advance:
        try:
            rows = compare_heat_laws(model, records, param, fmin=fmin, fmax=fmax, progress=advance)
        except ValueError as exc:
            fail(f"--compare-heat-laws: {exc}")
    best = rows[0]["aicc"]
    console().print(
        table(
            _label(synthetic, "heat-transfer laws ranked by AICc (lower is better)"),
            ["law", "parameter", "value (SI)", "RSS", "AICc", "dAICc", "converged"],
            [
                [
                    r["law"],
                    r["parameter"],
                    num(r["value"], 5),
                    num(r["rss"], 4),
                    num(r["aicc"], 5),
                    num(r["aicc"] - best, 3),
                    "yes" if r["result"].converged else "NO",
                ]
                for r in rows
            ],
            right=(2, 3, 4, 5),
        )
    )
    console().print(f"better: the {rows[0]['law']} law (dAICc {num(rows[1]['aicc'] - best, 3)})")
    frame = pd.DataFrame(
        [
            {k: r[k] for k in ("law", "parameter", "value", "rss", "equations", "aicc")}
            | {"converged": r["result"].converged}
            for r in rows
        ]
    )
    return lambda p: frame.to_csv(p, index=False)


def _write_calibrations(out, results, synthetic, config, extra=None):
    """figure8.png (dense curves, computed first), the tables and calibrated.toml (the first result's complete
    model); ``extra`` more writers by file name."""
    from ..identification.calibration import simulated_curves
    from ..plotting_records import plot_calibration

    title = _label(synthetic, "Figure 8: measured and simulated dynamic stiffness")
    curves = [simulated_curves(r) for r in results]
    writers = {"figure8.png": lambda p: plot_calibration(results, p, title=title, curves=curves)}
    names = ["calibration.csv"] if len(results) == 1 else ["calibration_bellows.csv", "calibration_coulomb.csv"]
    for name, res in zip(names, results):
        writers[name] = (lambda r: lambda p: r.table.to_csv(p, index=False))(res)
    model_text = (
        f"# {results[0].label}, calibrated from {config}"
        + (" on synthetic records" if synthetic else "")
        + "\n"
        + results[0].to_toml()
    )
    writers["calibrated.toml"] = lambda p: p.write_text(model_text, encoding="utf-8")
    writers.update(extra or {})
    files = write_outputs(out, writers)
    note("wrote " + ", ".join(map(str, files)))
