"""Where a sweep's chains run: in this process, on local threads (the default) or processes, bit for bit the same.

The compiled kernels release the GIL, so a sweep runs its chains on a thread pool without starting
interpreters; a process pool stays available (``executor="processes"``, ``--executor processes``).
With 4 amplitudes the chains are the same for 1 and 2 workers (one per amplitude), and a chain does
the same floating-point operations wherever it runs: the tables are asserted equal bit for bit (no
tolerance). Also: the options that choose the workers, checked before any computation (one ``error:``
line, exit status 2), and the compile notice of a first run (a fresh compile cache, slow).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.sweep import sweep
from helpers_models import reference

ROOT = Path(__file__).resolve().parents[1]
FREQS = [3.0, 0.05, 20.0, 0.5, 8.0]
AMPS4 = [1e-3, 3e-3, 1.5e-3, 2e-3]
VALUES = ("cdyn_n_per_mm", "wd_j", "loss_angle_deg", "energy_balance_residual")


def test_serial_threads_and_processes_give_the_same_bits():
    model = reference()
    tables = {
        "serial": sweep(model, AMPS4, FREQS, workers=1, progress=False).table,
        "threads": sweep(model, AMPS4, FREQS, workers=2, progress=False).table,
        "processes": sweep(model, AMPS4, FREQS, workers=2, executor="processes", progress=False).table,
    }
    with ThreadPoolExecutor(1) as one:  # a given executor, the same chains one after the other
        tables["given"] = sweep(model, AMPS4, FREQS, workers=2, executor=one, progress=False).table
    for name, t in tables.items():
        assert t["converged"].all() and t["valid"].all() and t["error"].isna().all(), name
        for col in VALUES:
            assert np.array_equal(t[col].to_numpy(), tables["serial"][col].to_numpy()), (name, col)


def test_a_design_search_on_threads_evaluates_as_on_processes():
    # the designs of a generation are split into the same chunks for the same workers: the same evaluations
    from airspring.io.quantities import load_toml
    from airspring.vehicle.design import parse_vary
    from airspring.vehicle.optimize import optimize
    from airspring.vehicle.road import iso8608

    base = load_toml(ROOT / "examples" / "quarter_car.toml")
    variables = [parse_vary("valve[0].area=2mm^2:10mm^2", base)]
    road = iso8608("B", 20.0, seed=1)
    runs = {
        kind: optimize(
            base,
            variables,
            road,
            20.0,
            population=4,
            generations=1,
            judder_frequencies=[5.0, 25.0],
            workers=2,
            executor=kind,
            progress=False,
            seed=3,
        ).evaluations
        for kind in ("threads", "processes")
    }
    threads, processes = runs["threads"], runs["processes"]
    assert len(threads) == 4 and threads["valid"].all()
    assert list(threads.columns) == list(processes.columns)
    for col in (c for c in threads.columns if c != "seconds"):  # (the evaluation's own time: not a result)
        assert threads[col].equals(processes[col]), col


def test_an_unknown_executor_is_named():
    with pytest.raises(ValueError, match=r"executor = 'fibers': expected 'threads' or 'processes'"):
        sweep(reference(), [1e-3], [1.0], executor="fibers", progress=False)


def _one_error_line(r):
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    return lines[0]


def test_a_sweep_on_threads_ends_at_once_on_sigint():
    # 2 x 2000 frequencies on 2 threads: chains of minutes; on SIGINT each thread ends after the point it computes
    # (a second at most) and the command exits with 130 (interrupted), not after its chains
    import signal
    import time

    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    p = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "airspring",
            "sweep",
            str(ROOT / "examples" / "lfd_2chamber.toml"),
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
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert p.stderr.readline().startswith("sweeping 2 amplitudes x 2000 frequencies")
        time.sleep(3.0)  # computing now
        assert p.poll() is None
        os.kill(p.pid, signal.SIGINT)
        t_sig = time.time()
        p.wait(timeout=60)
        assert time.time() - t_sig < 10.0, "the command did not end at once"
        assert p.returncode == 130
    finally:
        if p.poll() is None:
            p.kill()


#: command -> its arguments up to the workers' options (a sweep of the rig, a quarter car's response)
COMMANDS = {
    "sweep": ["sweep", ROOT / "examples" / "lfd_2chamber.toml", "-a", 1, "-f", 1],
    "vehicle-response": ["vehicle", "response", ROOT / "examples" / "quarter_car.toml", "-a", 1, "-f", 1],
}


@pytest.mark.parametrize(
    "value, words",
    [
        ("0", "--workers = 0: expected at least 1"),
        ("-2", "--workers = -2: expected at least 1"),
        ("1.5", "--workers = '1.5': expected a whole number"),
        ("two", "--workers = 'two': expected a whole number"),
    ],
)
@pytest.mark.parametrize("command", COMMANDS)
def test_bad_workers_are_one_error_line(cli, tmp_path, command, value, words):
    out = tmp_path / "out"
    line = _one_error_line(cli(*COMMANDS[command], "--workers", value, "--out", out))
    assert words in line, line
    assert not out.exists()


@pytest.mark.parametrize("command", COMMANDS)
def test_an_unknown_executor_option_is_one_error_line(cli, command):
    line = _one_error_line(cli(*COMMANDS[command], "--executor", "fibers"))
    assert line == "error: --executor = 'fibers': expected threads or processes"
    line = _one_error_line(cli(*COMMANDS[command], "--executor", "processes", "--scheduler", "tcp://127.0.0.1:1"))
    assert line.startswith("error: --executor processes and --scheduler tcp://127.0.0.1:1: give one of them")


@pytest.mark.slow
def test_a_first_run_says_once_that_the_kernels_compile():
    # an empty compile cache: `airspring harmonic` compiles the integrator (about a minute) and says so once,
    # on stderr, before its result; the same command again (cache filled) says nothing
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    cmd = [
        sys.executable,
        "-m",
        "airspring",
        "harmonic",
        str(ROOT / "examples" / "lfd_2chamber.toml"),
        "-a",
        "1",
        "-f",
        "2",
    ]
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache:
        env["NUMBA_CACHE_DIR"] = cache
        first = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, timeout=1200)
        again = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, timeout=300)
    assert first.returncode == 0 and again.returncode == 0, first.stderr + again.stderr
    said = [ln for ln in first.stderr.splitlines() if ln.startswith("compiling the kernels")]
    assert said == ["compiling the kernels (first run after install or upgrade, about 60 s) ..."], first.stderr
    assert "compiling" not in again.stderr
    assert first.stdout == again.stdout  # the same result from the compiled and the cached code
