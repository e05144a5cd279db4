"""Figure-6 sweep: airspring vs the plain scipy baseline, in-process and through the CLI.

The sweep of ``examples/lfd_2chamber.toml``: amplitudes 1, 2, 3 mm x 41 log-spaced
frequencies 0.01 ... 100 Hz, periodic steady state (123 points).

* airspring in this process, warm numba cache (one untimed sweep first loads the compiled
  kernels and starts nothing else), ``workers=2`` (process pool, started inside the timed
  call as a user gets it) and ``workers=1``; best of ``--repeat``.
* ``benchmarks/baseline.py`` ``run_sweep`` at ``rtol = 1e-9`` (default ``--baseline-rtol``):
  per benchmarks/README.md the smallest rtol that reaches ~1e-5 (1.8e-6 in c_dyn, 3.8e-6 in
  W_d against rtol = 1e-12, all 123 points converged); rtol = 1e-8 misses 1e-5 at high
  frequency and does not converge at 6 points.
* the accuracy of both: max relative deviation from each other and from a tight airspring
  sweep (rtol 1e-11). c_dyn of the product takes the force extrema refined by a parabola
  through the extreme sample; the baseline's ``cdyn_n_per_mm`` uses the raw sample extrema
  (biased low by up to 1.2e-4 on 200 samples), its ``cdyn_refined_n_per_mm`` the extrema
  refined on the dense output: the product is compared with the refined one (and the raw
  deviation is printed too).
* the whole-process wall time of the CLI ``airspring sweep ... --out <tmp>`` (subprocess,
  warm cache; one untimed run first), or of ``python -c "...sweep(...)"`` if the CLI is missing.

    python benchmarks/bench_sweep.py               # full (baseline ~15 s)
    python benchmarks/bench_sweep.py --quick       # 1 and 3 mm x 9 frequencies
    python benchmarks/bench_sweep.py --json out.json
    python benchmarks/bench_sweep.py --executors   # only: in this process, 2 threads, 2 processes

``--executors`` times the sweep (default tolerances) in this process (``workers=1``), on 2 threads
(``workers=2``, the default executor) and on 2 processes (``executor="processes"``, the pool started
inside the timed call as a user gets it), the three alternating ``--repeat`` times; wall and CPU time
(this process and its reaped children), and whether the tables agree bit for bit (2 workers and 1
give different chains with fewer than 4 amplitudes: then within the shooting tolerance).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "lfd_2chamber.toml"


def load_baseline():
    spec = importlib.util.spec_from_file_location("airspring_benchmark_baseline", ROOT / "benchmarks" / "baseline.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def cpu_now():
    """User + system CPU seconds of this process and its reaped children (pool workers, subprocesses)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def timed(fn, repeat):
    """Run ``fn`` ``repeat`` times -> (last result, wall times, CPU times)."""
    times, cpus, out = [], [], None
    for _ in range(repeat):
        c0, t0 = cpu_now(), time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpus.append(cpu_now() - c0)
    return out, times, cpus


def rel_dev(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a / b - 1.0)))


def cli_command(amps_mm, fmin, fmax, points, out_dir):
    """The CLI command line, or a ``python -c`` equivalent (and a label) when there is no CLI."""
    exe = shutil.which("airspring") or (
        str(Path(sys.executable).with_name("airspring"))
        if Path(sys.executable).with_name("airspring").exists()
        else None
    )
    has_cli = importlib.util.find_spec("airspring.cli") is not None
    if exe and has_cli:
        cmd = [exe, "sweep", str(CONFIG)]
        for a in amps_mm:
            cmd += ["--amplitude", f"{a:g}"]
        cmd += ["--fmin", f"{fmin:g}", "--fmax", f"{fmax:g}", "--points", str(points), "--out", str(out_dir)]
        return cmd, "CLI `airspring sweep`"
    code = (
        "import numpy as np\n"
        "from airspring.io.config import load_config\n"
        "from airspring.analysis.sweep import sweep\n"
        f"m = load_config({str(CONFIG)!r})\n"
        f"r = sweep(m, {[a * 1e-3 for a in amps_mm]!r}, np.logspace(np.log10({fmin}), np.log10({fmax}), {points}),"
        " progress=False)\n"
        f"r.table.to_csv({str(Path(out_dir) / 'sweep.csv')!r}, index=False)\n"
    )
    return [sys.executable, "-c", code], "python -c sweep(...) (no CLI found)"


def executors(model, amps, freqs, repeat) -> dict:
    """The sweep in this process, on 2 threads and on 2 processes, alternating -> the measurements."""
    from airspring.analysis.sweep import sweep

    kinds = {
        "in this process (workers=1)": dict(workers=1),
        "2 threads (workers=2)": dict(workers=2),
        "2 processes (workers=2, executor='processes')": dict(workers=2, executor="processes"),
    }
    walls, cpus, tables = {k: [] for k in kinds}, {k: [] for k in kinds}, {}
    for _ in range(repeat):
        for name, kw in kinds.items():
            c0, t0 = cpu_now(), time.perf_counter()
            tables[name] = sweep(model, amps, freqs, progress=False, **kw).table
            walls[name].append(time.perf_counter() - t0)
            cpus[name].append(cpu_now() - c0)
    out, one = {}, None
    for name in kinds:
        w, c = statistics.median(walls[name]), statistics.median(cpus[name])
        one = one or w
        same = all(
            (tables[name][k].to_numpy() == tables["2 threads (workers=2)"][k].to_numpy()).all()
            for k in ("cdyn_n_per_mm", "wd_j")
        )
        dev = rel_dev(tables[name]["cdyn_n_per_mm"], tables["in this process (workers=1)"]["cdyn_n_per_mm"])
        out[name] = {
            "wall_s": w,
            "cpu_s": c,
            "walls": walls[name],
            "cpus": cpus[name],
            "speedup": one / w,
            "same_bits_as_threads": bool(same),
            "max_rel_cdyn_vs_serial": dev,
        }
        print(
            f"{name:<48} wall {w:6.3f} s (median; runs {', '.join(f'{t:.2f}' for t in walls[name])})  "
            f"CPU {c:6.3f} s  speed-up {one / w:4.2f}x  same bits as threads: {same}  vs serial c_dyn {dev:.1e}"
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="1 and 3 mm x 9 frequencies (baseline ~2 s)")
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions of the product sweeps (best is reported)")
    ap.add_argument("--baseline-rtol", type=float, default=1e-9)
    ap.add_argument("--no-baseline", action="store_true")
    ap.add_argument(
        "--baseline-repeat", type=int, default=1, help="timed repetitions of the baseline (best is reported)"
    )
    ap.add_argument("--json", type=Path, default=None, help="write the measurements to this file")
    ap.add_argument(
        "--executors", action="store_true", help="only the sweep in this process, on 2 threads, on 2 processes"
    )
    args = ap.parse_args(argv)

    from airspring.analysis.sweep import sweep
    from airspring.io.config import load_config
    from airspring.model import SolverOptions

    amps_mm = [1.0, 3.0] if args.quick else [1.0, 2.0, 3.0]
    points = 9 if args.quick else 41
    fmin, fmax = 0.01, 100.0
    freqs = np.logspace(np.log10(fmin), np.log10(fmax), points)
    amps = [a * 1e-3 for a in amps_mm]
    n = len(amps) * len(freqs)
    model = load_config(CONFIG)
    res = {
        "points": n,
        "nproc": os.cpu_count(),
        "affinity": len(os.sched_getaffinity(0)),
        "loadavg_before": os.getloadavg(),
    }

    print(
        f"# Figure-6 sweep of {CONFIG.name}: {len(amps)} amplitudes x {points} frequencies = {n} points, "
        f"periodic steady state; {len(os.sched_getaffinity(0))} cores, load {os.getloadavg()[0]:.2f}"
    )
    # warm the numba cache (and the OS page cache) in this process
    t0 = time.perf_counter()
    sweep(model, amps, freqs, workers=1, progress=False)
    res["first_sweep_s"] = time.perf_counter() - t0
    sweep(model, amps, freqs, workers=2, progress=False)
    if args.executors:
        res["executors"] = executors(model, amps, freqs, args.repeat)
        res["loadavg_after"] = os.getloadavg()
        if args.json:
            args.json.write_text(json.dumps(res, indent=2, default=str))
        return 0
    prod = {}
    for w in (2, 1):
        tab, times, cpus = timed(lambda w=w: sweep(model, amps, freqs, workers=w, progress=False).table, args.repeat)
        prod[w] = tab
        k = int(np.argmin(times))
        res[f"product_w{w}_s"] = times[k]
        res[f"product_w{w}_median_s"] = statistics.median(times)
        res[f"product_w{w}_cpu_s"] = cpus[k]
        res[f"product_w{w}_all_s"] = times
        print(
            f"airspring workers={w}: best {times[k]:.3f} s (CPU {cpus[k]:.3f} s), "
            f"median {statistics.median(times):.3f} s "
            f"(runs {', '.join(f'{t:.3f}' for t in times)}), {tab['converged'].sum()}/{n} converged"
        )
    res["product_converged"] = int(prod[1]["converged"].sum())
    res["workers_1_vs_2_max_rel_cdyn"] = rel_dev(prod[2]["cdyn_n_per_mm"], prod[1]["cdyn_n_per_mm"])

    tight_model = model.replace(solver=SolverOptions(rtol=1e-11, atol=1e-13, shooting_tol=1e-10))
    tight = sweep(tight_model, amps, freqs, workers=2, progress=False).table
    res["product_vs_tight_cdyn"] = rel_dev(prod[1]["cdyn_n_per_mm"], tight["cdyn_n_per_mm"])
    res["product_vs_tight_wd"] = rel_dev(prod[1]["wd_j"], tight["wd_j"])
    print(
        f"airspring default tolerances vs airspring rtol=1e-11: max rel. dev. "
        f"c_dyn {res['product_vs_tight_cdyn']:.2e}, "
        f"W_d {res['product_vs_tight_wd']:.2e}"
    )
    # the product at the baseline's accuracy (rtol 1e-9 and shooting_tol 1e-8 give ~2e-6 / 3e-6, like the
    # baseline at rtol 1e-9)
    matched_model = model.replace(solver=SolverOptions(rtol=1e-9, atol=1e-11, shooting_tol=1e-8))
    sweep(matched_model, amps, freqs, workers=1, progress=False)
    for w in (2, 1):
        tab, times, cpus = timed(
            lambda w=w: sweep(matched_model, amps, freqs, workers=w, progress=False).table, args.repeat
        )
        res[f"matched_w{w}_s"] = min(times)
        if w == 1:
            res["matched_vs_tight_cdyn"] = rel_dev(tab["cdyn_n_per_mm"], tight["cdyn_n_per_mm"])
            res["matched_vs_tight_wd"] = rel_dev(tab["wd_j"], tight["wd_j"])
    print(
        f"airspring rtol=1e-9, shooting_tol=1e-8: best {res['matched_w2_s']:.3f} s (workers=2), "
        f"{res['matched_w1_s']:.3f} s (workers=1); vs rtol=1e-11: c_dyn {res['matched_vs_tight_cdyn']:.2e}, "
        f"W_d {res['matched_vs_tight_wd']:.2e}"
    )

    if not args.no_baseline:
        base = load_baseline()
        rows, tbs, cbs = timed(
            lambda: base.run_sweep(CONFIG, amps, freqs, rtol=args.baseline_rtol), args.baseline_repeat
        )
        k = int(np.argmin(tbs))
        tb, cb = tbs[k], cbs[k]
        res["baseline_s"], res["baseline_cpu_s"], res["baseline_all_s"] = tb, cb, tbs
        # the product again right after the baseline (foreign load on the shared box changes by the minute)
        _, t_after, _ = timed(lambda: sweep(model, amps, freqs, workers=2, progress=False), args.repeat)
        res["product_w2_after_baseline_s"] = min(t_after)
        res["product_w2_s"] = min(res["product_w2_s"], min(t_after))
        res["baseline_rtol"] = args.baseline_rtol
        res["baseline_converged"] = int(sum(r["converged"] for r in rows))
        b_cd = [r["cdyn_refined_n_per_mm"] for r in rows]
        b_cd_raw = [r["cdyn_n_per_mm"] for r in rows]
        b_wd = [r["wd_j"] for r in rows]
        p = prod[1]
        res["dev_cdyn"] = rel_dev(p["cdyn_n_per_mm"], b_cd)
        res["dev_cdyn_raw_samples"] = rel_dev(p["cdyn_n_per_mm"], b_cd_raw)
        res["dev_wd"] = rel_dev(p["wd_j"], b_wd)
        res["baseline_vs_tight_cdyn"] = rel_dev(b_cd, tight["cdyn_n_per_mm"])
        res["baseline_vs_tight_wd"] = rel_dev(b_wd, tight["wd_j"])
        k = int(np.argmax(np.abs(np.asarray(p["cdyn_n_per_mm"]) / np.asarray(b_cd) - 1)))
        res["dev_cdyn_at"] = (float(p["amplitude_mm"][k]), float(p["frequency_hz"][k]))
        k = int(np.argmax(np.abs(np.asarray(p["wd_j"]) / np.asarray(b_wd) - 1)))
        res["dev_wd_at"] = (float(p["amplitude_mm"][k]), float(p["frequency_hz"][k]))
        res["speedup_w2"] = tb / res["product_w2_s"]
        res["speedup_w1"] = tb / res["product_w1_s"]
        print(
            f"baseline (scipy LSODA, rtol={args.baseline_rtol:g}): best {tb:.2f} s (CPU {cb:.2f} s; runs "
            f"{', '.join(f'{t:.2f}' for t in tbs)}), {res['baseline_converged']}/{n} converged; airspring "
            f"workers=2 right after: best {min(t_after):.3f} s"
        )
        print(
            f"max rel. deviation airspring vs baseline: c_dyn {res['dev_cdyn']:.2e} at {res['dev_cdyn_at']} "
            f"(vs the baseline's raw 200-sample extrema: {res['dev_cdyn_raw_samples']:.2e}), "
            f"W_d {res['dev_wd']:.2e} at {res['dev_wd_at']}"
        )
        print(
            f"baseline vs airspring rtol=1e-11: c_dyn {res['baseline_vs_tight_cdyn']:.2e}, "
            f"W_d {res['baseline_vs_tight_wd']:.2e}"
        )
        res["speedup_matched_w2"] = tb / res["matched_w2_s"]
        print(
            f"speed-up over the baseline: {res['speedup_w2']:.1f}x (workers=2), "
            f"{res['speedup_w1']:.1f}x (workers=1); "
            f"CPU time ratio (serial) {cb / res['product_w1_cpu_s']:.1f}x; at the baseline's accuracy "
            f"{res['speedup_matched_w2']:.1f}x (workers=2)"
        )

    with tempfile.TemporaryDirectory() as tmp:
        cmd, label = cli_command(amps_mm, fmin, fmax, points, Path(tmp) / "out")
        env = {**os.environ, "PYTHONWARNINGS": "ignore"}
        first = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT)
        if first.returncode != 0:
            print(f"{label} failed ({first.returncode}):\n{first.stderr[-2000:]}")
            res["cli_error"] = first.stderr[-2000:]
        else:
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, check=True)
                times.append(time.perf_counter() - t0)
            res["cli_label"], res["cli_s"], res["cli_all_s"] = label, min(times), times
            res["cli_median_s"] = statistics.median(times)
            print(
                f"{label} whole process (warm cache): best {min(times):.2f} s, "
                f"median {statistics.median(times):.2f} s "
                f"(runs {', '.join(f'{t:.2f}' for t in times)})"
            )
            if "--out" in cmd:  # diagnostics: the same without the output files (no CSV/PNG), and the bare import
                bare = cmd[: cmd.index("--out")]
                tb_ = []
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    subprocess.run(bare, capture_output=True, text=True, env=env, cwd=ROOT, check=True)
                    tb_.append(time.perf_counter() - t0)
                ti = []
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    subprocess.run([sys.executable, "-c", "import airspring.cli"], env=env, cwd=ROOT, check=True)
                    ti.append(time.perf_counter() - t0)
                res["cli_no_out_s"], res["cli_import_s"] = min(tb_), min(ti)
                print(
                    f"  the same without --out (no CSV/PNG): best {min(tb_):.2f} s; "
                    f"`python -c 'import airspring.cli'`: best {min(ti):.2f} s"
                )
    res["loadavg_after"] = os.getloadavg()

    print("\ntargets:")
    if "speedup_w2" in res:
        print(
            f"  sweep >= 50x faster than the baseline: {res['speedup_w2']:.1f}x "
            f"{'MET' if res['speedup_w2'] >= 50 else 'MISSED'}"
        )
    print(
        f"  sweep < 1 s in-process (warm, workers=2): {res['product_w2_s']:.3f} s "
        f"{'MET' if res['product_w2_s'] < 1 else 'MISSED'}"
    )
    if "cli_s" in res:
        print(f"  CLI whole process < 3 s: {res['cli_s']:.2f} s {'MET' if res['cli_s'] < 3 else 'MISSED'}")
    if args.quick:
        print("  (--quick: a subset; the targets refer to the full 123-point sweep)")
    if args.json:
        args.json.write_text(json.dumps(res, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
