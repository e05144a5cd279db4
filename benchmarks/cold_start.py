"""Numba cold start vs warm cache: one ``characterize`` call in a fresh process.

* cold: ``NUMBA_CACHE_DIR`` points to a new empty directory, so every compiled kernel
  (``@njit(cache=True)``) is compiled on first use and written there;
* warm: the same process command again with that directory now filled (the cache is
  loaded, nothing compiled) -- what every later run, and every pool worker, sees.

Each subprocess reports its own import time and the time of the first ``characterize``
(1 mm, 1 Hz, periodic steady state) and of a second one (compiled code in memory); the
whole-process wall time is measured from outside (interpreter start to exit).

    python benchmarks/cold_start.py            # 1 cold + 3 warm runs
    python benchmarks/cold_start.py --warm 5 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "lfd_2chamber.toml"

CHILD = f"""
import json, time
t0 = time.perf_counter()
from airspring.io.config import load_config
from airspring.analysis.harmonic import characterize
t1 = time.perf_counter()
m = load_config({str(CONFIG)!r})
t2 = time.perf_counter()
r = characterize(m, 1e-3, 1.0)
t3 = time.perf_counter()
characterize(m, 1e-3, 2.0)
t4 = time.perf_counter()
print(json.dumps({{"import_s": t1 - t0, "config_s": t2 - t1, "first_characterize_s": t3 - t2,
                  "second_characterize_s": t4 - t3, "cdyn": r.cdyn, "converged": r.converged}}))
"""


def run_child(cache_dir):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir), "PYTHONWARNINGS": "ignore"}
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, env=env, cwd=ROOT)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(p.stderr[-3000:])
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["process_s"] = wall
    return out


def cache_size(path: Path) -> tuple[int, int]:
    files = [f for f in path.rglob("*") if f.is_file()]
    return len(files), sum(f.stat().st_size for f in files)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", type=int, default=3, help="warm-cache runs")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    print(
        f"# numba cold start: one characterize() in a fresh process; {len(os.sched_getaffinity(0))} cores, "
        f"load {os.getloadavg()[0]:.2f}"
    )
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as tmp:
        cold = run_child(tmp)
        nfiles, nbytes = cache_size(Path(tmp))
        warm = [run_child(tmp) for _ in range(args.warm)]
    keys = ("process_s", "import_s", "config_s", "first_characterize_s", "second_characterize_s")
    print(f"{'':>8} " + " ".join(f"{k:>22}" for k in keys))
    print(f"{'cold':>8} " + " ".join(f"{cold[k]:22.3f}" for k in keys))
    med = {k: statistics.median(w[k] for w in warm) for k in keys}
    print(f"{'warm':>8} " + " ".join(f"{med[k]:22.3f}" for k in keys) + f"   (median of {len(warm)})")
    print(
        f"cache: {nfiles} files, {nbytes / 1e6:.1f} MB; compile cost ~ {cold['process_s'] - med['process_s']:.1f} s "
        f"per fresh cache (cold/warm process {cold['process_s'] / med['process_s']:.1f}x)"
    )
    assert abs(cold["cdyn"] / warm[0]["cdyn"] - 1) < 1e-12, "cold and warm runs disagree"
    if args.json:
        args.json.write_text(
            json.dumps(
                {"cold": cold, "warm": warm, "warm_median": med, "cache_files": nfiles, "cache_bytes": nbytes}, indent=2
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
