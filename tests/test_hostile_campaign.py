"""A hostile user's campaign: every command and the Python API given what they should refuse or report.

Each CLI case asserts the exit status, the key or option named in the one ``error:`` line (or the
warning / note where the command goes on), no traceback, and that files already in ``--out``
survive a failed command unchanged. Each API case asserts the exception type and the argument it
names, raised before any computation.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import airspring as asp
from airspring.cli import support
from airspring.io.quantities import format_toml, load_toml

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT / "examples" / "lfd_2chamber.toml"
CAR = ROOT / "examples" / "quarter_car.toml"
CAR_OPT = ROOT / "examples" / "quarter_car_optimized.toml"
DATA = Path(__file__).resolve().parent / "data"
RIG, DMA, PLEAT = DATA / "rig", DATA / "dma" / "bellows_dma.csv", DATA / "pleat"
OLD = "an older file, which a failed command must leave as it is\n"


# -- fixtures and checks ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Inputs the cases need: a displacement history, a road, configurations with a flaw each."""
    d = tmp_path_factory.mktemp("inputs")
    t = np.linspace(0.0, 1.0, 201)
    (d / "disp.csv").write_text(
        "time_s,displacement_mm\n" + "".join(f"{a:.6f},{b:.6f}\n" for a, b in zip(t, np.sin(2 * np.pi * 2 * t)))
    )
    asp.write_road(asp.bump(0.5, 0.01, start=1.0, run_out=1.0), d / "road.csv")
    asp.write_road(asp.bump(0.5, 0.5), d / "bump500.csv")
    data = load_toml(REF)
    data["valve"] = [{"between": ["upper", "lower"], "kind": "linear", "conductance": "1e-9 kg/(s*Pa)"}]
    (d / "linear_valve.toml").write_text(format_toml(data))
    data = load_toml(REF)
    data["chamber"][0]["volume"] = "0.03 L"  # 0.03 L / 200 cm^2: the upper chamber empties at 1.5 mm
    (d / "small.toml").write_text(format_toml(data))
    data = load_toml(REF)
    data["gas"]["kappa"] = 100
    (d / "kappa100.toml").write_text(format_toml(data))
    (d / "a_file").write_text("not a directory\n")
    return d


@pytest.fixture
def read_only(tmp_path):
    """A directory this process cannot write into (a mode 555 directory; as root, /sys/kernel)."""
    d = tmp_path / "ro"
    d.mkdir()
    d.chmod(0o555)
    if not _writable(d):
        yield d
        d.chmod(0o755)
        return
    d.chmod(0o755)
    for cand in (Path("/sys/kernel"),):
        if cand.is_dir() and not _writable(cand) and not _writable(cand.parent):
            yield cand
            return
    pytest.skip("no directory this process cannot write into")


def _writable(d: Path) -> bool:
    try:
        (d / ".probe").write_text("")
        (d / ".probe").unlink()
        return True
    except OSError:
        return False


def _seed_out(out: Path, names) -> dict:
    """``out`` with an old file under each name and one unrelated file -> {path: content}."""
    out.mkdir(parents=True, exist_ok=True)
    kept = {out / "unrelated.txt": OLD}
    for n in names:
        if not (out / n).exists():
            (out / n).write_text(OLD)
            kept[out / n] = OLD
    for p, text in kept.items():
        p.write_text(text)
    return kept


def _check(r, status, *words, kept=None, stream="stderr"):
    """Exit ``status``, no traceback, each of ``words`` in ``stream``; with status 2 one ``error:`` line."""
    text = getattr(r, stream)
    assert r.exit_code == status, (r.exit_code, r.stdout[-2000:], r.stderr[-2000:])
    assert "Traceback" not in r.stdout + r.stderr
    for w in words:
        assert w in text, (w, text)
    if status == 2 and "Usage:" not in r.stderr:
        errors = [ln for ln in r.stderr.splitlines() if ln.startswith("error: ")]
        assert len(errors) == 1, r.stderr
    for p, content in (kept or {}).items():
        assert p.is_file() and p.read_text() == content, p
    return text


#: command -> (arguments before --out, the files it writes into --out DIR)
def _commands(f):
    return {
        "harmonic": (["harmonic", REF, "-a", 1, "-f", 2], ("loop.csv", "loop.png", "summary.json")),
        "sweep": (["sweep", REF, "-a", 1, "-f", 2, "--workers", 1], ("sweep.csv", "sweep.png")),
        "simulate": (["simulate", REF, "-d", f / "disp.csv"], ("history.csv", "history.png")),
        "analyze-file": (["analyze", RIG / "a1mm_f2hz.csv"], ("cycles.csv", "summary.json")),
        "analyze-dir": (["analyze", RIG], ("records.csv", "records.png")),
        "fit-dma": (["fit", "dma", DMA], ("maxwell.toml", "dma_fit.png")),
        "fit-pleat": (["fit", "pleat", PLEAT, "--dma", DMA], ("bellows.toml", "pleat_fit.png")),
        "fit-lfd": (
            ["fit", "lfd", REF, RIG, "-p", "discharge_coefficient"],
            ("calibration.csv", "figure8.png", "calibrated.toml"),
        ),
        "fit-figure8": (
            ["fit", "figure8", REF, "--rig", RIG, "--dma", DMA, "--pleat", PLEAT],
            ("figure8.png", "calibrated.toml"),
        ),
        "vehicle-response": (
            ["vehicle", "response", CAR, "-a", 1, "-f", 2, "--workers", 1],
            ("response.csv", "response.png"),
        ),
        "vehicle-ride": (
            ["vehicle", "ride", CAR, "--road", f / "road.csv", "--speed", 30],
            ("ride.csv", "summary.json", "ride_psd.png"),
        ),
        "study-sensitivity": (
            [
                "study",
                "sensitivity",
                REF,
                "--vary",
                "valve[0].area=2mm^2:8mm^2",
                "-a",
                1,
                "-f",
                2,
                "--samples",
                2,
                "--workers",
                1,
            ],
            ("sensitivity.csv", "sensitivity.png", "evaluations.csv", "summary.json"),
        ),
    }


COMMANDS = [
    "harmonic",
    "sweep",
    "simulate",
    "analyze-file",
    "analyze-dir",
    "fit-dma",
    "fit-pleat",
    "fit-lfd",
    "fit-figure8",
    "vehicle-response",
    "vehicle-ride",
    "study-sensitivity",
]
FILE_COMMANDS = {
    "road-iso8608": ["road", "iso8608", "--class", "C", "--length", 100],
    "road-sine": ["road", "sine", "--wavelength", 2, "--amplitude", 5, "--length", 50],
    "road-bump": ["road", "bump", "--length", 0.5, "--height", 20],
    "fmu": ["fmu", REF],
}


# -- output that is lost or lies -------------------------------------------------------------------


@pytest.mark.parametrize("command", COMMANDS)
def test_an_output_name_taken_by_a_directory_fails_before_computing(cli, files, tmp_path, command):
    args, names = _commands(files)[command]
    out = tmp_path / "out"
    kept = _seed_out(out, names[:-1])
    (out / names[-1]).mkdir()
    r = cli(*args, "--out", out)
    _check(r, 2, f"--out {out}", names[-1], "directory", kept=kept)
    assert "computing" not in r.stderr and "sweeping" not in r.stderr and "riding" not in r.stderr


@pytest.mark.parametrize("command", COMMANDS)
def test_out_below_a_regular_file(cli, files, command):
    args, _ = _commands(files)[command]
    r = cli(*args, "--out", files / "a_file" / "out")
    _check(r, 2, "--out", "a_file", "not a directory", kept={files / "a_file": "not a directory\n"})


@pytest.mark.parametrize("command", COMMANDS)
def test_out_that_is_a_regular_file(cli, files, command):
    args, _ = _commands(files)[command]
    r = cli(*args, "--out", files / "a_file")
    _check(r, 2, "--out", "is not a directory", kept={files / "a_file": "not a directory\n"})


@pytest.mark.parametrize("command", COMMANDS)
def test_out_read_only_fails_before_computing(cli, files, read_only, command):
    args, _ = _commands(files)[command]
    r = cli(*args, "--out", read_only)
    _check(r, 2, f"--out {read_only}", "cannot be created or written")


@pytest.mark.parametrize("command", COMMANDS)
def test_out_missing_below_a_read_only_directory(cli, files, read_only, command):
    args, _ = _commands(files)[command]
    r = cli(*args, "--out", read_only / "new")
    _check(r, 2, f"--out {read_only / 'new'}", "cannot be created or written")
    assert not (read_only / "new").exists()


@pytest.mark.parametrize("command", COMMANDS + list(FILE_COMMANDS) + ["vehicle-optimize"])
def test_empty_out_is_rejected_naming_it(cli, files, tmp_path, command, monkeypatch):
    monkeypatch.chdir(tmp_path)  # an empty --out must not write into the working directory
    if command in FILE_COMMANDS:
        args = FILE_COMMANDS[command]
    elif command == "vehicle-optimize":
        args = [
            "vehicle",
            "optimize",
            CAR,
            "--vary",
            "valve[0].area=1mm^2:20mm^2",
            "--road",
            files / "road.csv",
            "--speed",
            30,
        ]
    else:
        args = _commands(files)[command][0]
    r = cli(*args, "--out", "")
    _check(r, 2, "--out")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["sweep", "vehicle-response", "vehicle-optimize"])
def test_empty_scheduler_is_rejected_naming_it(cli, files, tmp_path, command):
    if command == "vehicle-optimize":
        args = [
            "vehicle",
            "optimize",
            CAR,
            "--vary",
            "valve[0].area=1mm^2:20mm^2",
            "--road",
            files / "road.csv",
            "--speed",
            30,
            "--out",
            tmp_path / "o",
        ]
    elif command == "sweep":
        args = ["sweep", REF, "-a", 1, "-f", 2]
    else:
        args = ["vehicle", "response", CAR, "-a", 1, "-f", 2]
    r = cli(*args, "--scheduler", "")
    _check(r, 2, "--scheduler")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", list(FILE_COMMANDS))
def test_file_out_below_a_regular_file(cli, files, command):
    r = cli(*FILE_COMMANDS[command], "--out", files / "a_file" / ("x.fmu" if command == "fmu" else "r.csv"))
    _check(r, 2, "--out", "a_file", "is not a directory", kept={files / "a_file": "not a directory\n"})


@pytest.mark.parametrize("command", list(FILE_COMMANDS))
def test_file_out_in_a_read_only_directory(cli, files, read_only, command):
    target = read_only / ("x.fmu" if command == "fmu" else "r.csv")
    r = cli(*FILE_COMMANDS[command], "--out", target)
    _check(r, 2, f"--out {target}", "cannot be written")
    assert not target.exists()


@pytest.mark.parametrize("command", list(FILE_COMMANDS))
def test_file_out_that_is_a_directory(cli, files, tmp_path, command):
    target = tmp_path / ("x.fmu" if command == "fmu" else "r.csv")
    target.mkdir()
    r = cli(*FILE_COMMANDS[command], "--out", target)
    _check(r, 2, f"--out {target}", "is a directory")


def test_a_failing_move_puts_every_old_file_back(tmp_path, monkeypatch):
    """The second new file cannot be moved in: the first is taken out again and both old files are back."""
    out = tmp_path / "out"
    kept = _seed_out(out, ["a.csv", "b.png"])
    real = os.replace

    def replace(src, dst):
        if Path(dst) == out / "b.png" and Path(src).parent.name != ".old":  # the new file, not the old one back
            raise PermissionError(13, "Permission denied", str(dst))
        return real(src, dst)

    monkeypatch.setattr(support.os, "replace", replace)
    with pytest.raises(support.UserError, match=r"--out .*nothing was written"):
        support.write_outputs(out, {"a.csv": lambda p: p.write_text("new"), "b.png": lambda p: p.write_text("new")})
    for p, text in kept.items():
        assert p.read_text() == text
    assert sorted(q.name for q in tmp_path.iterdir()) == ["out"]  # no temporary directory left


def test_a_complete_set_replaces_the_old_files_and_keeps_the_others(tmp_path):
    out = tmp_path / "out"
    _seed_out(out, ["a.csv"])
    support.write_outputs(out, {"a.csv": lambda p: p.write_text("new"), "b.png": lambda p: p.write_text("new")})
    assert (out / "a.csv").read_text() == "new" and (out / "b.png").read_text() == "new"
    assert (out / "unrelated.txt").read_text() == OLD
    assert sorted(q.name for q in tmp_path.iterdir()) == ["out"]


# -- values that mean nothing, bounds ---------------------------------------------------------------


@pytest.mark.parametrize("points", [10_001, 1_000_000_000])
@pytest.mark.parametrize("command", ["sweep", "vehicle-response"])
def test_points_bounded(cli, files, tmp_path, command, points):
    args = [a for a in _commands(files)[command][0] if a not in ("-f", 2)]
    kept = _seed_out(tmp_path / "o", [])
    t0 = time.perf_counter()
    r = cli(*args, "--fmin", 1, "--fmax", 10, "--points", points, "--out", tmp_path / "o")
    _check(r, 2, "--points", "10000", kept=kept)
    assert time.perf_counter() - t0 < 30  # refused at once, not after building the grid


def test_judder_points_bounded(cli, files, tmp_path):
    r = cli(
        "vehicle",
        "optimize",
        CAR,
        "--vary",
        "valve[0].area=1mm^2:20mm^2",
        "--road",
        files / "road.csv",
        "--speed",
        30,
        "--out",
        tmp_path / "o",
        "--judder-points",
        1_000_000,
    )
    _check(r, 2, "--judder-points")


@pytest.mark.parametrize(
    "length, step, words",
    [
        (1e12, None, ["--length", "bound"]),
        (1e9, 0.05, ["--length", "bound"]),
        (1e6, 1e-5, ["--step", "bound"]),
        (math.inf, None, ["--length"]),
        (-5, None, ["--length"]),
        (100, 0, ["--step"]),
    ],
)
def test_iso8608_length_bounded_and_named(cli, tmp_path, length, step, words):
    extra = [] if step is None else ["--step", step]
    t0 = time.perf_counter()
    r = cli("road", "iso8608", "--class", "C", "--length", length, *extra, "--out", tmp_path / "r.csv")
    _check(r, 2, *words)
    assert not (tmp_path / "r.csv").exists() and time.perf_counter() - t0 < 30


def test_iso8608_negative_seed(cli, tmp_path):
    _check(
        cli("road", "iso8608", "--class", "C", "--length", 10, "--seed", -1, "--out", tmp_path / "r.csv"), 2, "--seed"
    )


def test_bump_too_many_samples(cli, tmp_path):
    r = cli("road", "bump", "--length", 1, "--height", 20, "--run-out", 1e9, "--out", tmp_path / "r.csv")
    _check(r, 2, "bound")


@pytest.mark.parametrize(
    "extra, words",
    [
        (["-p", "discharge_coefficient", "-p", "discharge_coefficient"], ["--param discharge_coefficient", "twice"]),
        (
            ["-p", "discharge_coefficient", "-p", "heat_transfer_coefficient", "-p", "heat_transfer_coefficient"],
            ["--param heat_transfer_coefficient", "twice"],
        ),
        (["-p", "discharge_coefficient", "--fmin", 10, "--fmax", 1], ["--fmin = 10 Hz", "--fmax = 1 Hz"]),
        (["-p", "discharge_coefficient", "--fmin", 1000], ["--fmin 1000 Hz", "no record", "0.1 .. 15 Hz"]),
        (["-p", "discharge_coefficient", "--fmax", 0.01], ["--fmax 0.01 Hz", "no record"]),
        (["-p", "discharge_coefficient", "--fmin", 3, "--fmax", 4], ["--fmin 3 Hz --fmax 4 Hz", "no record"]),
        (["-p", "discharge_coefficient", "--fmin", -1], ["--fmin"]),
        (["-p", "discharge_coefficient", "--fmax", math.nan], ["--fmax"]),
    ],
)
def test_fit_lfd_options(cli, tmp_path, extra, words):
    kept = _seed_out(tmp_path / "o", ["calibration.csv"])
    r = cli("fit", "lfd", REF, RIG, *extra, "--out", tmp_path / "o")
    _check(r, 2, *words, kept=kept)
    assert "calibrating" not in r.stderr


def test_valve_area_without_an_orifice(cli, files, tmp_path):
    kept = _seed_out(tmp_path / "o", ["sweep.csv"])
    r = cli(
        "sweep",
        files / "linear_valve.toml",
        "-a",
        1,
        "-f",
        2,
        "--valve-area",
        3,
        "--workers",
        1,
        "--out",
        tmp_path / "o",
    )
    _check(r, 2, "--valve-area", "orifice", "valve[0] linear", kept=kept)


def test_check_without_amplitude_uses_the_defaults_that_apply(cli, files):
    """A chamber that empties at 1.5 mm: check says which defaults it used instead of failing on 2 mm."""
    r = cli("check", files / "small.toml")
    _check(r, 0, "default amplitudes 1, 2, 3 mm", "left out: 2 mm", "1.5 mm")
    assert "configuration OK" in r.stdout and "f0_equivalent at 1 mm" in r.stdout
    assert "f0_equivalent at 2 mm" not in r.stdout


@pytest.mark.parametrize("command", ["check", "linear"])
def test_a_given_amplitude_beyond_the_stroke_gets_a_note(cli, files, command):
    r = cli(command, files / "small.toml", "-a", 2)
    _check(r, 0, "note: --amplitude = 2 mm", "beyond the stroke", "1.5 mm")


def test_linear_without_amplitude_on_a_short_stroke(cli, files):
    r = cli("linear", files / "small.toml", "--json")
    _check(r, 0, "left out: 2 mm")
    assert json.loads(r.stdout)["amplitude_mm"] == [1.0]


@pytest.mark.parametrize("args", [("-a", 2), ()], ids=["amplitude", "defaults"])
def test_kappa_outside_an_ideal_gas_is_named_when_the_file_is_read(cli, files, args):
    # kappa = 100 is no ideal gas (1 < kappa <= 5/3): refused when the configuration is read, naming gas.kappa,
    # whether or not an amplitude is asked for
    _check(cli("check", files / "kappa100.toml", *args), 2, "gas.kappa = 100", "1 < kappa <= 5/3")


# -- analyze: records that cannot be judged or no passive element gives ----------------------------


def _record(path, t, z_mm, force, header="# synthetic record made by the tests\n"):
    path.write_text(
        header
        + "time_s,displacement_mm,force_n\n"
        + "".join(f"{a:.7f},{b:.7f},{c:.5f}\n" for a, b, c in zip(t, z_mm, force))
    )
    return path


def _sine_record(path, delta_deg, sign=1.0, cycles=3, n=200, f=2.0):
    """z = 1 mm sin(wt); F = 6000 N + sign 200 N/mm z shifted by delta_deg (a force leading by delta)."""
    t = np.arange(cycles * n) / (n * f)
    w = 2 * np.pi * f
    return _record(path, t, np.sin(w * t), 6000 + sign * 200 * np.sin(w * t + np.radians(delta_deg)))


def test_one_cycle_says_drift_cannot_be_judged(cli, tmp_path):
    lines = (RIG / "a1mm_f2hz.csv").read_text().splitlines()
    one = tmp_path / "one.csv"
    one.write_text("\n".join(lines[: 2 + 205]) + "\n")  # header, columns, one cycle of 200 samples and a few
    r = cli("analyze", one)
    _check(r, 0, "drift cannot be judged from one cycle", stream="stdout")
    assert "no drift" not in r.stdout and "cannot be judged" in r.stderr


def test_one_cycle_in_a_directory_table(cli, tmp_path):
    d = tmp_path / "rig"
    d.mkdir()
    lines = (RIG / "a1mm_f2hz.csv").read_text().splitlines()
    (d / "one.csv").write_text("\n".join(lines[: 2 + 205]) + "\n")
    (d / "three.csv").write_text((RIG / "a1mm_f5hz.csv").read_text())
    r = cli("analyze", d)
    _check(r, 0, "n/a (1 cycle)", stream="stdout")


@pytest.mark.parametrize(
    "delta, sign, words",
    [
        (30.0, -1.0, ["tension-positive", "W_d"]),  # the loop of a spring with its force sign reversed
        (10.0, -1.0, ["tension-positive"]),
        (-30.0, 1.0, ["W_d", "delay of the force channel"]),  # the force lags the displacement
        (120.0, 1.0, ["leads the displacement", "delay of the displacement channel"]),
        (170.0, 1.0, ["leads the displacement"]),
    ],
)
def test_a_loop_no_passive_element_gives_is_noted(cli, tmp_path, delta, sign, words):
    r = cli("analyze", _sine_record(tmp_path / "r.csv", delta, sign))
    _check(r, 0, "note:", *words)


@pytest.mark.parametrize("delta", [0.0, 30.0, 89.0, 90.0])
def test_a_passive_loop_gets_no_passivity_note(tmp_path, delta):
    """0 <= delta <= 90 deg is what springs and dampers give: no note (a pure damper sits at 90 deg)."""
    an = asp.analyze_record(asp.read_record(_sine_record(tmp_path / "r.csv", delta)))
    assert abs(np.degrees(np.mean(an.loss_angle)) - delta) < 0.01  # the record's own phase, to 0.01 deg
    assert not [n for n in an.notes if "passive" in n or "tension" in n]


def test_the_bundled_records_get_no_passivity_note():
    from airspring.analysis.records import analyze_directory

    df = analyze_directory(RIG)
    assert not df["notes"].str.contains("passive|tension|delay").any()


# -- vehicle ride: a bump that empties a chamber, and its summary ------------------------------------


def test_ride_over_a_bump_that_empties_a_chamber(cli, files, tmp_path):
    out = tmp_path / "o"
    kept = {**_seed_out(out, [])}
    r = cli("vehicle", "ride", CAR_OPT, "--road", files / "bump500.csv", "--speed", 30, "--out", out)
    err = _check(r, 3, "the ride stopped at t =", "stroke", "chamber 'lower'", "a chamber volume vanishes", kept=kept)
    assert "STOPPED" in r.stdout and "WARNING" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and 0 < s["stopped_at_s"] < 3.06
    t_stop = float(err.split("stopped at t = ")[1].split(" s")[0])
    assert s["stopped_at_s"] == pytest.approx(t_stop, rel=1e-5)  # the printed time (6 digits)
    import pandas as pd

    df = pd.read_csv(out / "ride.csv")
    assert df["time_s"].iloc[-1] == pytest.approx(s["stopped_at_s"], abs=1.5e-3)  # the last sample (1 kHz)


def test_ride_stopped_in_python_holds_the_ride_so_far():
    car = asp.load_quarter_car(CAR_OPT)
    with pytest.raises(asp.RideStopped) as info:
        asp.ride(car, asp.bump(0.5, 0.5), 30 / 3.6)
    e = info.value
    assert e.result is not None and e.result.time[-1] <= e.time + 1e-12
    z = car.equilibrium_compression + e.stroke
    left = min(c.volume_at(z) / c.volume for c in car.lfd.chambers)
    assert 0 < left < 0.05  # the emptiest chamber is nearly empty where the ride stopped
    assert e.stroke == pytest.approx(e.result.stroke[-1], abs=1e-12)


def test_ride_summary_separates_the_drift_from_the_dynamic_stroke(files):
    car = asp.load_quarter_car(CAR)
    r = asp.ride(car, asp.iso8608("B", 60.0, seed=3), 60 / 3.6)
    s = r.summary()
    # rms^2 = mean^2 + (population) variance, an identity: to round-off
    assert s["stroke_rms_mm"] ** 2 == pytest.approx(
        s["stroke_mean_drift_mm"] ** 2 + s["stroke_dynamic_rms_mm"] ** 2, rel=1e-12
    )
    assert s["stroke_mean_drift_mm"] == pytest.approx(np.mean(r.stroke) * 1e3, rel=1e-12)
    assert s["stroke_dynamic_rms_mm"] == pytest.approx(np.std(r.stroke) * 1e3, rel=1e-12)


def test_ride_cli_prints_both_stroke_numbers(cli, files, tmp_path):
    r = cli("vehicle", "ride", CAR, "--road", files / "road.csv", "--speed", 30, "--out", tmp_path / "o")
    _check(r, 0, "mean stroke drift", "dynamic stroke rms", stream="stdout")
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["complete"] is True and s["stopped_at_s"] is None
    assert {"stroke_rms_mm", "stroke_mean_drift_mm", "stroke_dynamic_rms_mm"} <= set(s)


# -- dask scheduler without workers, signals --------------------------------------------------------


def test_scheduler_without_workers_waits_then_exits_2(cli, monkeypatch, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    from airspring.cli import options

    monkeypatch.setattr(options, "SCHEDULER_WAIT_S", 1.0)
    kept = _seed_out(tmp_path / "o", ["sweep.csv"])
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=":0") as cluster:
        t0 = time.perf_counter()
        r = cli("sweep", REF, "-a", 1, "-f", 2, "--scheduler", cluster.scheduler_address, "--out", tmp_path / "o")
        waited = time.perf_counter() - t0
    _check(r, 2, "--scheduler", "no dask worker joined", "within 1 s", "waiting up to 1 s", kept=kept)
    assert waited < 20


def _children(pid):
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(c) for c in text.split()]


def _alive(pid):
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs /proc (Linux)")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT, signal.SIGHUP, signal.SIGKILL], ids=lambda s: s.name)
def test_workers_end_with_their_parent(tmp_path, sig):
    """2000 frequencies on 2 workers: chains of minutes; the command and its workers end within seconds."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "airspring",
            "sweep",
            str(REF),
            "-a",
            "1",
            "-a",
            "2",
            "--fmin",
            "0.1",
            "--fmax",
            "50",
            "--points",
            "2000",
            "--workers",
            "2",
            "--executor",
            "processes",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.time() + 240
        kids = []
        while time.time() < deadline and len(kids) < 2 and p.poll() is None:
            time.sleep(0.2)
            kids = [k for k in _children(p.pid) if _alive(k)]
        assert len(kids) >= 2, "the pool did not start"
        time.sleep(1.0)
        os.kill(p.pid, sig)
        t_sig = time.time()
        p.wait(timeout=120)
        assert time.time() - t_sig < 10.0, "the command did not end at once"  # not after its workers' chains
        t_end = time.time() + 3.0
        while time.time() < t_end and any(_alive(k) for k in kids):
            time.sleep(0.1)
        assert not [k for k in kids if _alive(k)], "workers outlived their parent by 3 s"
    finally:
        if p.poll() is None:
            p.kill()
        for k in _children(p.pid):
            try:
                os.kill(k, signal.SIGKILL)
            except OSError:
                pass


# -- the Python API: arguments checked before any computation ---------------------------------------


@pytest.fixture(scope="module")
def model():
    return asp.load_config(REF)


@pytest.fixture(scope="module")
def car():
    return asp.load_quarter_car(CAR)


ROAD = asp.bump(0.5, 0.01, start=1.0, run_out=1.0)

API_CASES = [
    ("characterize(path)", lambda m, c: asp.characterize(str(REF), 1e-3, 2.0), TypeError, "model = .*LFD.*load_config"),
    ("characterize(Path)", lambda m, c: asp.characterize(REF, 1e-3, 2.0), TypeError, "model = .*load_config"),
    ("characterize(car)", lambda m, c: asp.characterize(c, 1e-3, 2.0), TypeError, r"model = .*\.lfd"),
    ("sweep(path)", lambda m, c: asp.sweep("lfd.toml", [1e-3], [2.0], workers=1), TypeError, "model = "),
    (
        "valve_area_sweep(path)",
        lambda m, c: asp.valve_area_sweep("lfd.toml", [1e-6], 1e-3, [2.0]),
        TypeError,
        "model = ",
    ),
    ("c0(path)", lambda m, c: asp.c0("lfd.toml"), TypeError, "model = "),
    ("c_inf(path)", lambda m, c: asp.c_inf("lfd.toml"), TypeError, "model = "),
    ("zener(path)", lambda m, c: asp.zener("lfd.toml"), TypeError, "model = "),
    ("state_space(path)", lambda m, c: asp.state_space("lfd.toml"), TypeError, "model = "),
    ("complex_stiffness(path)", lambda m, c: asp.complex_stiffness("lfd.toml", 2.0), TypeError, "model = "),
    ("relaxation_frequencies(path)", lambda m, c: asp.relaxation_frequencies("lfd.toml"), TypeError, "model = "),
    ("simulate(path)", lambda m, c: asp.simulate("lfd.toml", asp.Harmonic(1e-3, 2.0)), TypeError, "model = "),
    (
        "sweep(models=[path])",
        lambda m, c: asp.sweep(m, [1e-3], [2.0], models=[m, "x.toml"]),
        TypeError,
        r"models\[1\] = ",
    ),
    ("ride(road path)", lambda m, c: asp.ride(c, "road.csv", 10.0), TypeError, "road = .*read_road"),
    ("ride(lfd)", lambda m, c: asp.ride(m, ROAD, 10.0), TypeError, "car = .*QuarterCar"),
    ("ride(car path)", lambda m, c: asp.ride(str(CAR), ROAD, 10.0), TypeError, "car = .*load_quarter_car"),
    ("response(lfd)", lambda m, c: asp.response(m, [1e-3], [2.0], workers=1), TypeError, "car = "),
    (
        "Chamber(str area)",
        lambda m, c: asp.Chamber("u", 1.5e-3, "200 cm^2", 0.02, 0.08),
        TypeError,
        "displacement_area",
    ),
    ("Chamber(str volume)", lambda m, c: asp.Chamber("u", "1.5 L", 0.02, 0.02, 0.08), TypeError, "volume"),
    ("Chamber(None wall)", lambda m, c: asp.Chamber("u", 1.5e-3, 0.02, 0.02, None), TypeError, "wall_area"),
    ("samples=12.5", lambda m, c: asp.characterize(m, 1e-3, 2.0, samples=12.5), TypeError, "samples = 12.5"),
    ("samples=4", lambda m, c: asp.characterize(m, 1e-3, 2.0, samples=4), ValueError, "samples = 4"),
    ("samples='200'", lambda m, c: asp.characterize(m, 1e-3, 2.0, samples="200"), TypeError, "samples = "),
    (
        "max_temperature=nan",
        lambda m, c: asp.characterize(m, 1e-3, 2.0, max_temperature=math.nan),
        ValueError,
        "max_temperature",
    ),
    (
        "max_temperature=-5",
        lambda m, c: asp.characterize(m, 1e-3, 2.0, max_temperature=-5.0),
        ValueError,
        "max_temperature",
    ),
    (
        "max_temperature='-5 K'",
        lambda m, c: asp.characterize(m, 1e-3, 2.0, max_temperature="-5 K"),
        ValueError,
        "max_temperature",
    ),
    (
        "max_temperature='150 bar'",
        lambda m, c: asp.characterize(m, 1e-3, 2.0, max_temperature="150 bar"),
        ValueError,
        "max_temperature",
    ),
    (
        "max_temperature=None",
        lambda m, c: asp.characterize(m, 1e-3, 2.0, max_temperature=None),
        TypeError,
        "max_temperature",
    ),
    (
        "sweep max_temperature=nan",
        lambda m, c: asp.sweep(m, [1e-3], [2.0], workers=1, max_temperature=math.nan),
        ValueError,
        "max_temperature",
    ),
    ("workers=0", lambda m, c: asp.sweep(m, [1e-3], [2.0], workers=0), ValueError, "workers = 0"),
    ("workers=-2", lambda m, c: asp.sweep(m, [1e-3], [2.0], workers=-2), ValueError, "workers"),
    ("workers=1.5", lambda m, c: asp.sweep(m, [1e-3], [2.0], workers=1.5), TypeError, "workers"),
    ("amplitudes=[-1e-3]", lambda m, c: asp.sweep(m, [-1e-3], [2.0], workers=1), ValueError, r"amplitudes\[0\]"),
    ("amplitudes=[]", lambda m, c: asp.sweep(m, [], [2.0], workers=1), ValueError, "amplitudes"),
    ("amplitudes=1e-3", lambda m, c: asp.sweep(m, 1e-3, [2.0], workers=1), TypeError, "amplitudes"),
    ("frequencies=[0, 1]", lambda m, c: asp.sweep(m, [1e-3], [0, 1], workers=1), ValueError, r"frequencies\[0\]"),
    (
        "frequencies=[1, nan]",
        lambda m, c: asp.sweep(m, [1e-3], [1, math.nan], workers=1),
        ValueError,
        r"frequencies\[1\]",
    ),
    ("frequencies=[inf]", lambda m, c: asp.sweep(m, [1e-3], [math.inf], workers=1), ValueError, "frequencies"),
    ("frequencies='2 Hz'", lambda m, c: asp.sweep(m, [1e-3], "2 Hz", workers=1), TypeError, "frequencies"),
    ("valve areas [0]", lambda m, c: asp.valve_area_sweep(m, [0.0], 1e-3, [2.0], workers=1), ValueError, r"areas\[0\]"),
    (
        "valve amplitude nan",
        lambda m, c: asp.valve_area_sweep(m, [1e-6], math.nan, [2.0], workers=1),
        ValueError,
        "amplitude",
    ),
    ("sweep offset nan", lambda m, c: asp.sweep(m, [1e-3], [2.0], offset=math.nan, workers=1), ValueError, "offset"),
    (
        "response frequencies [0]",
        lambda m, c: asp.response(c, [1e-3], [0.0], workers=1),
        ValueError,
        r"frequencies\[0\]",
    ),
    ("response workers 0", lambda m, c: asp.response(c, [1e-3], [2.0], workers=0), ValueError, "workers"),
    ("response cycles -1", lambda m, c: asp.response(c, [1e-3], [2.0], cycles=-1, workers=1), ValueError, "cycles"),
    ("ride fs=0", lambda m, c: asp.ride(c, ROAD, 10.0, fs=0), ValueError, "fs = 0"),
    ("ride fs=nan", lambda m, c: asp.ride(c, ROAD, 10.0, fs=math.nan), ValueError, "fs = nan"),
    ("ride fs=-1", lambda m, c: asp.ride(c, ROAD, 10.0, fs=-1.0), ValueError, "fs"),
    ("ride fs='1 kHz'", lambda m, c: asp.ride(c, ROAD, 10.0, fs="1 kHz"), TypeError, "fs"),
    ("ride fs=1e9", lambda m, c: asp.ride(c, ROAD, 10.0, fs=1e9), ValueError, "fs = .*MAX_RIDE_SAMPLES"),
    ("ride speed='60 km/h'", lambda m, c: asp.ride(c, ROAD, "60 km/h"), TypeError, "speed"),
    ("ride speed=0", lambda m, c: asp.ride(c, ROAD, 0.0), ValueError, "speed"),
    ("ride speed=nan", lambda m, c: asp.ride(c, ROAD, math.nan), ValueError, "speed"),
    ("iso8608 seed=-1", lambda m, c: asp.iso8608("C", 100.0, seed=-1), ValueError, "seed = -1"),
    ("iso8608 seed=1.5", lambda m, c: asp.iso8608("C", 100.0, seed=1.5), ValueError, "seed"),
    ("iso8608 length=1e12", lambda m, c: asp.iso8608("C", 1e12), ValueError, "length = 1e.12 m.*bound"),
    ("bump run_out=1e12", lambda m, c: asp.bump(1.0, 0.02, run_out=1e12), ValueError, "bound"),
]


@pytest.mark.parametrize("case, call, error, match", API_CASES, ids=[c[0] for c in API_CASES])
def test_api_arguments(model, car, case, call, error, match):
    t0 = time.perf_counter()
    with pytest.raises(error, match=match):
        call(model, car)
    assert time.perf_counter() - t0 < 5.0  # refused before any computation


def test_chamber_accepts_numbers_as_constant_areas(model):
    """What a user means by a float area: the same model as with AreaTable.constant, the same c0 and c_inf."""
    area = asp.AreaTable.constant
    built = [
        asp.LFD(
            chambers=[
                asp.Chamber("upper", 1.5e-3, a(0.02), a(0.02), 0.08),
                asp.Chamber("lower", 1.5e-3, a(-0.012), a(-0.012), 0.08),
            ],
            valves=[asp.OrificeValve(between=("upper", "lower"), area=4e-6)],
            initial_pressure=9e5,
            ambient_pressure=1e5,
            heat_transfer_coefficient=20.0,
        )
        for a in (area, float)
    ]
    assert asp.c0(built[1]) == asp.c0(built[0]) and asp.c_inf(built[1]) == asp.c_inf(built[0])


def test_max_temperature_as_a_quantity(model):
    """ "150 degC" is 423.15 K: the same bound as the number (the default)."""
    r = asp.characterize(model, 1e-3, 2.0, max_temperature="150 degC")
    assert r.max_temperature == pytest.approx(423.15, abs=1e-9) and r.ok
