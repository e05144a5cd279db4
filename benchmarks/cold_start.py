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

``--readme``: the README's main job instead (``airspring sweep examples/lfd_2chamber.toml -a 1 -a 2
-a 3 --fmin 0.01 --fmax 100 --points 41``, the output in a temporary folder), as its own process with
an empty compile cache, once per ``--tree`` (default this one): CPU time (user + system, from
``os.wait4``) and wall time, and whether stderr said that the kernels compile.

    python benchmarks/cold_start.py --readme --tree BEFORE_TREE --tree .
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


README_JOB = ["sweep", "examples/lfd_2chamber.toml", "-a", "1", "-a", "2", "-a", "3"]
README_JOB += ["--fmin", "0.01", "--fmax", "100", "--points", "41"]


def run_readme_job(tree: Path) -> dict:
    """The README's main job of ``tree`` in a fresh process with an empty compile cache -> CPU, wall, notice."""
    with tempfile.TemporaryDirectory(prefix="numba-cache-") as cache, tempfile.TemporaryDirectory() as out:
        env = {**os.environ, "PYTHONPATH": str(tree / "src"), "NUMBA_CACHE_DIR": cache, "PYTHONWARNINGS": "ignore"}
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "airspring", *README_JOB, "--out", out]
        p = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        stderr = p.stderr.read()
        _, status, usage = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
        if os.waitstatus_to_exitcode(status) != 0:
            raise RuntimeError(f"{tree}: {stderr[-3000:]}")
        return {
            "tree": str(tree),
            "cpu_s": usage.ru_utime + usage.ru_stime,
            "user_s": usage.ru_utime,
            "system_s": usage.ru_stime,
            "wall_s": wall,
            "notice": "compiling the kernels" in stderr,
        }


def readme(trees: list[Path], json_path: Path | None) -> int:
    cores, load = len(os.sched_getaffinity(0)), os.getloadavg()[0]
    print(f"# README main job, empty compile cache; {cores} cores, load {load:.2f}")
    print(f"{'tree':<40} {'CPU s':>8} {'user s':>8} {'sys s':>8} {'wall s':>8}  notice")
    rows = []
    for tree in trees:
        r = run_readme_job(tree)
        rows.append(r)
        times = f"{r['cpu_s']:8.1f} {r['user_s']:8.1f} {r['system_s']:8.1f} {r['wall_s']:8.1f}"
        print(f"{str(tree)[-40:]:<40} {times}  {r['notice']}")
    print(f"# load at the end {os.getloadavg()[0]:.2f}")
    if json_path:
        json_path.write_text(json.dumps(rows, indent=2))
    return 0


def cache_size(path: Path) -> tuple[int, int]:
    files = [f for f in path.rglob("*") if f.is_file()]
    return len(files), sum(f.stat().st_size for f in files)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", type=int, default=3, help="warm-cache runs")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--readme", action="store_true", help="the README's main job, one cold process per --tree")
    ap.add_argument("--tree", type=Path, action="append", help="source tree of --readme (repeatable)")
    args = ap.parse_args(argv)
    if args.readme:
        return readme([t.resolve() for t in (args.tree or [ROOT])], args.json)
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
