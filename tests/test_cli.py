"""The ``airspring`` command line: results on stdout, files under --out, and clean user errors.

Every user mistake must exit with status 2 and one ``error: ...`` line on stderr naming the
key or option and its value, print no traceback and create no --out directory.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pandas as pd
import pytest
from typer.testing import CliRunner

from airspring.cli import app

SWEEP_COLUMNS = ["amplitude_mm", "frequency_hz", "cdyn_n_per_mm", "wd_j", "loss_angle_deg", "converged"]


def _runner() -> CliRunner:
    try:  # click < 8.2 mixes stderr into stdout unless told not to
        return CliRunner(mix_stderr=False)
    except TypeError:
        return CliRunner()


def run(*args):
    """Invoke the CLI in-process; an exception other than a clean exit fails the test with its traceback."""
    return _runner().invoke(app, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture
def cfg(reference_config_path):
    return reference_config_path


# -- results ---------------------------------------------------------------------------------


def test_version():
    r = run("--version")
    assert r.exit_code == 0
    assert re.fullmatch(r"airspring \d+\.\d+\.\d+\S*\n", r.stdout)


def test_check_prints_model_and_linear_theory(cfg):
    r = run("check", cfg)
    assert r.exit_code == 0, r.stderr
    out = r.stdout
    assert re.search(r"static force at z = 0\s+6400\s+N", out)
    assert re.search(r"c0 \(valve open\)\s+26\.88\s+N/mm", out)
    assert re.search(r"c_inf \(valve closed\)\s+456\.96\s+N/mm", out)
    assert "9 bar (absolute)" in out
    assert re.search(r"upper\s+1\.5\s+200\s+200\s+800", out)
    assert re.search(r"lower\s+1\.5\s+-120\s+-120\s+800", out)
    assert "orifice" in out and "area 4 mm^2" in out
    assert "small-amplitude laminar-limit value" in out
    assert "f0_equivalent at 1 mm" in out


def test_linear_json(cfg):
    r = run("linear", cfg, "--amplitude", 1, "--amplitude", 2, "--json")
    assert r.exit_code == 0, r.stderr
    data = json.loads(r.stdout)  # nothing but the JSON object on stdout
    assert data["c0_n_per_mm"] == pytest.approx(26.88, rel=1e-6)
    assert data["c_inf_n_per_mm"] == pytest.approx(456.96, rel=1e-6)
    assert data["amplitude_mm"] == [1.0, 2.0]
    c0, cinf = 26.88e3, 456.96e3
    assert data["wd_max_j"] == pytest.approx(
        [0.5 * 3.141592653589793 * (cinf - c0) * a**2 for a in (1e-3, 2e-3)], rel=1e-9
    )
    assert data["f0_hz"] == pytest.approx(1 / (2 * 3.141592653589793 * data["tau_s"]), rel=1e-12)
    assert len(data["f0_equivalent_hz"]) == 2 and data["f0_equivalent_hz"][0] > data["f0_equivalent_hz"][1]


def test_linear_table(cfg):
    r = run("linear", cfg)
    assert r.exit_code == 0, r.stderr
    assert re.search(r"c0 \(valve open\)\s+26\.88\s+N/mm", r.stdout)
    assert re.search(r"^\s+3\s+6\.08011\s", r.stdout, re.M)  # W_d,max = (pi/2)(c_inf - c0) (3 mm)^2


def test_harmonic_writes_loop(cfg, tmp_path):
    out = tmp_path / "h"
    r = run("harmonic", cfg, "--amplitude", 1, "--frequency", 2, "--out", out)
    assert r.exit_code == 0, r.stderr
    assert re.search(r"converged: yes \(relative residual of the periodic map .*periodic steady state\)", r.stdout)
    loop = pd.read_csv(out / "loop.csv")
    assert len(loop) == 200
    assert list(loop.columns[:3]) == ["time_s", "displacement_mm", "force_n"]
    assert {"force_gas_n", "force_elements_n", "p_upper_bar", "t_lower_k"} <= set(loop.columns)
    assert loop["displacement_mm"].abs().max() == pytest.approx(1.0, rel=1e-3)
    assert (out / "loop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] is True and summary["protocol"] == "periodic"
    c = (loop["force_n"].max() - loop["force_n"].min()) / 2.0  # eq. (18) on the written samples, N/mm
    assert summary["cdyn_n_per_mm"] == pytest.approx(c, rel=1e-4)  # the result refines the extrema
    assert re.search(rf"c_dyn\s+{summary['cdyn_n_per_mm']:.6g}\s", r.stdout)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["h"]  # no temporary directory left


def test_harmonic_cycles_protocol(cfg):
    r = run("harmonic", cfg, "-a", 1, "-f", 2, "--cycles", 5)
    assert r.exit_code == 0, r.stderr
    assert "5 cycles from rest (rig protocol)" in r.stdout
    assert "relative change of c_dyn over the last cycle" in r.stdout


def test_sweep_writes_table(cfg, tmp_path):
    out = tmp_path / "s"
    r = run("sweep", cfg, "--amplitude", 1, "--amplitude", 2, "--frequency", 1, "--frequency", 10, "--out", out)
    assert r.exit_code == 0, r.stderr
    table = pd.read_csv(out / "sweep.csv")
    assert list(table.columns[:6]) == SWEEP_COLUMNS
    assert len(table) == 4
    assert table["amplitude_mm"].tolist() == [1.0, 1.0, 2.0, 2.0]
    assert table["frequency_hz"].tolist() == [1.0, 10.0, 1.0, 10.0]
    assert table["converged"].all()
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "4 of 4 points converged, 4 of 4 valid (periodic steady state)" in r.stdout
    first = table.iloc[0]
    assert re.search(rf"^\s+1\s+{first['cdyn_n_per_mm']:.5g}\s+{first['wd_j']:.4g}\s", r.stdout, re.M)


def test_sweep_grid_into_existing_dir(cfg, tmp_path):
    (tmp_path / "keep.txt").write_text("x")
    r = run("sweep", cfg, "-a", 1, "--fmin", 1, "--fmax", 10, "--points", 3, "--workers", 1, "--out", tmp_path)
    assert r.exit_code == 0, r.stderr
    table = pd.read_csv(tmp_path / "sweep.csv")
    assert table["frequency_hz"].tolist() == pytest.approx([1.0, 10**0.5, 10.0], rel=1e-12)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt", "sweep.csv", "sweep.png"]


def test_sweep_reports_failed_points(cfg, tmp_path, monkeypatch):
    import airspring.analysis.sweep as sweep_module

    real = sweep_module.characterize

    def flaky(model, amplitude, frequency, **kw):
        if frequency == 10.0:
            raise RuntimeError("step size underflow")
        return real(model, amplitude, frequency, **kw)

    monkeypatch.setattr(sweep_module, "characterize", flaky)
    out = tmp_path / "s"
    r = run("sweep", cfg, "-a", 1, "-f", 1, "-f", 10, "--workers", 1, "--out", out)
    assert r.exit_code == 3, r.stderr  # results written, but a point is missing: not a clean run
    assert "1 of 2 points converged, 1 of 2 valid, 1 failed" in r.stdout
    assert "point 1 mm, 10 Hz failed: RuntimeError: step size underflow" in r.stderr
    table = pd.read_csv(out / "sweep.csv")
    assert table["converged"].tolist() == [True, False]
    assert table["valid"].tolist() == [True, False]
    assert table["error"].isna().tolist() == [True, False]


def test_sweep_on_dask_scheduler(cfg):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None
    ) as cluster:
        r = run("sweep", cfg, "-a", 1, "-f", 1, "-f", 10, "--scheduler", cluster.scheduler_address)
    assert r.exit_code == 0, r.stderr
    assert "2 of 2 points converged, 2 of 2 valid" in r.stdout


def test_sweep_scheduler_without_dask(cfg, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails as if not installed
    r = run("sweep", cfg, "-a", 1, "-f", 1, "--scheduler", "tcp://127.0.0.1:8786", "--out", tmp_path / "o")
    assert r.exit_code == 2
    assert r.stderr.startswith("error: ") and "pip install 'airspring[dask]'" in r.stderr
    assert not (tmp_path / "o").exists()


# -- user errors -----------------------------------------------------------------------------


def _edit(cfg, old, new):
    text = cfg.read_text()
    assert text.count(old) == 1
    return text.replace(old, new)


UPPER = 'volume = "1.5 L"\ndisplacement_area = "200 cm^2"'
LOWER = 'volume = "1.5 L"\ndisplacement_area = "-120 cm^2"'
BAD_CONFIGS = {  # name: (old text, new text, what stderr must name)
    "unknown key": (UPPER, UPPER.replace("volume", "volum"), ["chamber[0].volum", "did you mean 'volume'"]),
    "missing unit": (UPPER, UPPER.replace('"1.5 L"', "1.5"), ["chamber[0].volume = 1.5", "missing unit"]),
    "wrong dimension": (LOWER, LOWER.replace("1.5 L", "1.5 bar"), ['chamber[1].volume = "1.5 bar"', "pressure"]),
    "non-positive volume": (LOWER, LOWER.replace("1.5 L", "-0.5 L"), ['chamber[1].volume = "-0.5 L"', "positive"]),
    "unknown chamber": (
        'between = ["upper", "lower"]',
        'between = ["upper", "lowr"]',
        ["valve[0].between", "lowr", "did you mean 'lower'"],
    ),
}


def assert_user_error(r, out, *names):
    assert r.exit_code == 2, (r.stdout, r.stderr)
    assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1, r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    for name in names:
        assert name in r.stderr
    assert not out.exists()


@pytest.mark.parametrize("case", list(BAD_CONFIGS))
def test_bad_config(cfg, tmp_path, case):
    old, new, names = BAD_CONFIGS[case]
    bad = tmp_path / "bad.toml"
    bad.write_text(_edit(cfg, old, new))
    out = tmp_path / "out"
    assert_user_error(run("harmonic", bad, "-a", 1, "-f", 2, "--out", out), out, "bad.toml", *names)
    assert_user_error(run("check", bad), out, *names)


@pytest.mark.parametrize("command", ["harmonic", "sweep"])
def test_amplitude_empties_a_chamber(cfg, tmp_path, command):
    # upper chamber: 1.5 L / 200 cm^2 reaches zero volume at z = 75 mm
    out = tmp_path / "out"
    r = run(command, cfg, "--amplitude", 75, "-f", 2, "--out", out)
    assert_user_error(r, out, "--amplitude = 75 mm", "'upper'", "volume reaches 0 L")


BAD_OPTIONS = {
    "negative amplitude": (["harmonic", "-a", -1, "-f", 2], "--amplitude = -1 mm"),
    "zero frequency": (["harmonic", "-a", 1, "-f", 0], "--frequency = 0 Hz"),
    "nan amplitude": (["sweep", "-a", "nan", "-f", 1], "--amplitude = nan mm"),
    "too few cycles": (["harmonic", "-a", 1, "-f", 2, "--cycles", 1], "--cycles = 1"),
    "fmin >= fmax": (["sweep", "-a", 1, "--fmin", 10, "--fmax", 10, "--points", 5], "--fmin = 10 Hz, --fmax = 10 Hz"),
    "points < 2": (["sweep", "-a", 1, "--fmin", 1, "--fmax", 10, "--points", 1], "--points = 1"),
    "frequency and fmin": (["sweep", "-a", 1, "-f", 1, "--fmin", 1], "not both"),
    "incomplete grid": (["sweep", "-a", 1, "--fmin", 1], "missing --fmax, --points"),
    "no frequencies": (["sweep", "-a", 1], "missing frequencies"),
    "no amplitude": (["sweep", "-f", 1], "missing --amplitude"),
    "negative frequency": (["sweep", "-a", 1, "-f", -3], "--frequency = -3 Hz"),
    "repeated frequency": (["sweep", "-a", 1, "-f", 1, "-f", 1], "given twice"),
    "no workers": (["sweep", "-a", 1, "-f", 1, "--workers", 0], "--workers = 0"),
}


@pytest.mark.parametrize("case", list(BAD_OPTIONS))
def test_bad_option(cfg, tmp_path, case):
    argv, name = BAD_OPTIONS[case]
    out = tmp_path / "out"
    command, *rest = argv
    assert_user_error(run(command, cfg, *rest, "--out", out), out, name)


def test_missing_config_file(tmp_path):
    out = tmp_path / "out"
    missing = tmp_path / "nope.toml"
    assert_user_error(run("sweep", missing, "-a", 1, "-f", 1, "--out", out), out, "nope.toml", "not found")
    assert_user_error(run("linear", missing, "--json"), out, "nope.toml")


def test_out_is_a_file(cfg, tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    r = run("harmonic", cfg, "-a", 1, "-f", 2, "--out", f)
    assert r.exit_code == 2 and "exists and is not a directory" in r.stderr
    assert f.read_text() == ""


def test_failed_write_leaves_nothing(cfg, tmp_path, monkeypatch):
    import airspring.plotting

    def broken(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(airspring.plotting, "plot_loop", broken)
    out = tmp_path / "out"
    r = run("harmonic", cfg, "-a", 1, "-f", 2, "--out", out)
    assert r.exit_code == 2 and "No space left on device" in r.stderr
    assert list(tmp_path.iterdir()) == []  # neither out nor its temporary directory


def test_entry_point_process(cfg, tmp_path):
    """The real process: exit status 2, one error line, no traceback; --version via python -m."""
    out = tmp_path / "out"
    p = subprocess.run(
        [sys.executable, "-m", "airspring", "harmonic", str(cfg), "-a", "-2", "-f", "1", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    assert p.stderr == "error: --amplitude = -2 mm: expected a positive finite value\n"
    assert p.stdout == "" and not out.exists()
    p = subprocess.run([sys.executable, "-m", "airspring", "--version"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stdout.startswith("airspring ")


def test_sweep_over_valve_area_figure_6b(cfg, tmp_path):
    out = tmp_path / "o"
    r = run("sweep", cfg, "-a", 2, "--valve-area", 2, "--valve-area", 8, "-f", 0.5, "-f", 5, "--out", out)
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(out / "sweep.csv")
    assert list(df.columns[:6]) == SWEEP_COLUMNS and list(df["valve_area_mm2"]) == [2.0, 2.0, 8.0, 8.0]
    # a larger valve moves the damping to higher frequencies: at 5 Hz the 8 mm^2 valve dissipates more
    assert df["wd_j"].iloc[3] > df["wd_j"].iloc[1]
    assert (out / "sweep.png").exists()
    bad = run("sweep", cfg, "-a", 1, "-a", 2, "--valve-area", 4, "-f", 1, "--out", tmp_path / "bad")
    assert bad.exit_code == 2 and "--valve-area sweeps one amplitude" in bad.stderr
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("frequency", [0.0125, 17.5])
def test_loop_plot_tick_labels_do_not_overlap(reference_config_path, frequency):
    # the x tick labels of both panels of loop.png (time, displacement from -1 to 1 mm): their boxes as drawn
    # at the saved size do not intersect
    from airspring.analysis.harmonic import characterize
    from airspring.io.config import load_config

    fig = characterize(load_config(reference_config_path), 1e-3, frequency).plot()
    fig.set_dpi(120)  # as saved
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes[:2]:  # the time panel and the loop panel (axes[2] is the twin)
        lo, hi = ax.get_xlim()
        shown = [t for t, x in zip(ax.get_xticklabels(), ax.get_xticks()) if lo <= x <= hi and t.get_text()]
        boxes = sorted((t.get_window_extent(renderer) for t in shown), key=lambda b: b.x0)
        assert len(boxes) >= 3
        # a gap of 10 px at least between neighbours (about two characters at 10 pt)
        assert all(b.x0 - a.x1 > 10 for a, b in zip(boxes, boxes[1:])), ax.get_xlabel()


def test_a_long_compilation_is_said_once_a_short_one_never(monkeypatch):
    # numba's compile events (nested: a kernel's callees compile inside it) drive the notice: said once per
    # process when a compilation outlasts the grace time, never for one that ends before it, never unless enabled
    import io
    import time

    from airspring import _notice

    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr(_notice, "GRACE_S", 0.05)
    monkeypatch.setattr(_notice, "_state", {"enabled": False, "said": False, "depth": 0, "timer": None})
    _notice.compile_started()
    time.sleep(0.2)
    _notice.compile_ended()
    assert err.getvalue() == ""  # not enabled (the library's default)
    _notice.enable()
    _notice.compile_started()
    _notice.compile_ended()  # over before the grace time: nothing said
    time.sleep(0.2)
    assert err.getvalue() == ""
    for _ in range(2):  # two long ones, the second nested in an outer one
        _notice.compile_started()
        _notice.compile_started()
        time.sleep(0.3)  # 6x the grace time: the timer thread has printed
        _notice.compile_ended()
        _notice.compile_ended()
    assert err.getvalue() == _notice.NOTICE + "\n"
    assert err.getvalue().startswith("compiling the kernels (first run after install or upgrade, about ")


def test_numba_compiling_reports_to_the_notice_and_loading_does_not(monkeypatch):
    # the wiring of airspring._jit: numba's compile event, around a real compilation only (a function compiled
    # once more for the same types, or loaded, fires nothing)
    import numba

    from airspring import _jit, _notice  # noqa: F401  (importing _jit registers the listener)

    calls = []
    monkeypatch.setattr(_notice, "compile_started", lambda: calls.append("start"))
    monkeypatch.setattr(_notice, "compile_ended", lambda: calls.append("end"))

    @numba.njit
    def twice(x):
        return 2.0 * x

    assert twice(1.5) == 3.0 and calls == ["start", "end"]
    assert twice(2.5) == 5.0 and calls == ["start", "end"]  # compiled for float64 already


def _index(path, stamp, overloads):
    """A numba cache index as numba writes it: its version, then (source stamp, overloads)."""
    import pickle

    import numba

    with open(path, "wb") as f:
        pickle.dump(numba.__version__, f, protocol=-1)
        f.write(pickle.dumps((stamp, overloads), protocol=-1))


def test_kernels_cached_reads_this_trees_fresh_index(monkeypatch, tmp_path):
    import hashlib
    import os
    from pathlib import Path

    import numba

    from airspring import _jit

    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert _jit.kernels_cached() is False
    source = Path(_jit.__file__).parent / "numerics" / "rosenbrock.py"
    folder = os.path.dirname(os.path.abspath(source))
    sub = tmp_path / f"numerics_{hashlib.sha1(folder.encode()).hexdigest()}"
    sub.mkdir()
    index = sub / f"rosenbrock.integrate__prescribed_rodas4-213.py{sys.version_info[0]}{sys.version_info[1]}.nbi"
    st = os.stat(source)
    _index(index, (st.st_mtime + 1.0, st.st_size), {"sig": "data"})
    assert _jit.kernels_cached() is False  # written for another version of the source: stale
    _index(index, (st.st_mtime, st.st_size), {})
    assert _jit.kernels_cached() is False  # fresh but empty
    other = tmp_path / "numerics_0123"  # another source tree's folder
    other.mkdir()
    _index(other / index.name, (st.st_mtime, st.st_size), {"sig": "data"})
    assert _jit.kernels_cached() is False
    _index(index, (st.st_mtime, st.st_size), {"sig": "data"})
    assert _jit.kernels_cached() is True
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    assert _jit.kernels_cached() is None
