"""Design study: 200 parameter sets on the Figure-6 sweep, workers=1 vs workers=2.

Each parameter set is ``examples/lfd_2chamber.toml`` with three parameters changed
(a scrambled Sobol design, seed 0, reproducible):

* valve area ``A_b``            2 ... 8 mm^2 (log-uniform),
* discharge coefficient ``α``   0.6 ... 1.0,
* heat transfer coefficient h  5 ... 50 W/(m^2 K) (log-uniform),

built with ``dataclasses.replace`` on the valve and ``model.replace`` on the model, and run
through ``sweep(models=[...])`` (one warm-started chain per set and amplitude; the chains
are distributed over the workers). Amplitudes 1, 2, 3 mm. By default **11** log-spaced
frequencies 0.01 ... 100 Hz per amplitude (33 points per set, 6600 points): the full 41
(24 600 points) takes ~3.5 min serially plus ~2 min on 2 workers on the 2-core box, too
long to run by hand; ``--frequencies 41`` runs it. Fewer frequencies make the warm-start
steps larger (a few more Newton iterations per point), which does not change the
parallel ratio.

    python benchmarks/bench_study.py                    # 200 sets x 3 x 11
    python benchmarks/bench_study.py --quick            # 20 sets
    python benchmarks/bench_study.py --frequencies 41   # the full sweep per set
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "lfd_2chamber.toml"


def design(n: int, seed: int = 0) -> np.ndarray:
    """n x 3 points in [0, 1)^3: the first n of a scrambled Sobol sequence of 2^k points (scipy.stats.qmc)."""
    from scipy.stats import qmc

    k = max(0, int(np.ceil(np.log2(max(n, 1)))))
    return qmc.Sobol(d=3, scramble=True, seed=seed).random_base2(k)[:n]


def study_models(base, n: int, seed: int = 0):
    u = design(n, seed)
    area = 2e-6 * 4.0 ** u[:, 0]  # 2 ... 8 mm^2
    alpha = 0.6 + 0.4 * u[:, 1]
    h = 5.0 * 10.0 ** u[:, 2]  # 5 ... 50 W/(m^2 K)
    valve = base.valves[0]
    models = [
        base.replace(
            valves=[dataclasses.replace(valve, area=float(a), discharge_coefficient=float(c))],
            heat_transfer_coefficient=float(hh),
            name=f"set {k}",
        )
        for k, (a, c, hh) in enumerate(zip(area, alpha, h))
    ]
    return models, np.column_stack([area, alpha, h])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sets", type=int, default=200)
    ap.add_argument("--frequencies", type=int, default=11, help="log-spaced frequencies 0.01-100 Hz per amplitude")
    ap.add_argument("--quick", action="store_true", help="20 sets")
    ap.add_argument("--rounds", type=int, default=1, help="repeat the workers=1 / workers=2 pair (alternating order)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    if args.quick:
        args.sets = 20

    from airspring.analysis.sweep import sweep
    from airspring.io.config import load_config

    base = load_config(CONFIG)
    models, params = study_models(base, args.sets)
    amps = [1e-3, 2e-3, 3e-3]
    freqs = np.logspace(-2, 2, args.frequencies)
    n = len(models) * len(amps) * len(freqs)
    print(
        f"# design study: {len(models)} sets x {len(amps)} amplitudes x {len(freqs)} frequencies = {n} points; "
        f"{len(os.sched_getaffinity(0))} cores, load {os.getloadavg()[0]:.2f}"
    )
    # warm the numba cache in this process (the pool's workers fork from it)
    sweep(base, amps, freqs[:2], workers=1, progress=False)
    res = {"sets": len(models), "frequencies": len(freqs), "points": n, "loadavg_before": os.getloadavg(), "rounds": []}
    tables = {}
    for rnd in range(args.rounds):
        order = (1, 2) if rnd % 2 == 0 else (2, 1)  # alternate, so a burst of foreign load hits both
        rec = {}
        for w in order:
            c0, t0 = os.times(), time.perf_counter()
            tables[w] = sweep(None, amps, freqs, models=models, workers=w, progress=False).table
            dt, c1 = time.perf_counter() - t0, os.times()
            cpu = sum(c1[k] - c0[k] for k in range(4))  # user + system, this process and its (reaped) workers
            rec[f"w{w}_s"], rec[f"w{w}_cpu_s"], rec[f"w{w}_load"] = dt, cpu, os.getloadavg()[0]
            ok = int(tables[w]["converged"].sum())
            res[f"w{w}_converged"] = ok
            print(
                f"round {rnd + 1} workers={w}: {dt:.2f} s wall ({dt / n * 1e3:.2f} ms/point), {cpu:.2f} s CPU "
                f"(CPU/wall {cpu / dt:.2f}), {ok}/{n} converged, {int(tables[w]['error'].notna().sum())} errors, "
                f"load {os.getloadavg()[0]:.2f}",
                flush=True,
            )
        rec["ratio"] = rec["w1_s"] / rec["w2_s"]
        res["rounds"].append(rec)
    res["w1_s"] = min(r["w1_s"] for r in res["rounds"])
    res["w2_s"] = min(r["w2_s"] for r in res["rounds"])
    res["ratio"] = res["w1_s"] / res["w2_s"]
    res["ratios"] = [r["ratio"] for r in res["rounds"]]
    same = np.allclose(tables[1]["cdyn_n_per_mm"], tables[2]["cdyn_n_per_mm"], rtol=1e-12, atol=0, equal_nan=True)
    res["identical"] = bool(same)
    res["loadavg_after"] = os.getloadavg()
    t = tables[1]
    wd = t.groupby("set")["wd_j"].max()
    print(f"W_d,max over the sets: {wd.min():.3f} ... {wd.max():.3f} J; results of 1 and 2 workers identical: {same}")
    print(
        f"speed-up from 2 workers (best wall times over {args.rounds} round(s)): {res['ratio']:.2f}x "
        f"(per round: {', '.join(f'{r:.2f}' for r in res['ratios'])}; target >= 1.7x: "
        f"{'MET' if res['ratio'] >= 1.7 else 'MISSED'})"
    )
    print(
        "  (CPU/wall of workers=2 well below 2 means the two cores were not both ours: other processes "
        "on the machine; compare the load average)"
    )
    if args.json:
        args.json.write_text(json.dumps(res, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
