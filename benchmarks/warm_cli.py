"""The warm command line: CPU and wall time of short ``airspring`` commands, compile cache filled.

Each command runs as its own process (``python -m airspring ...`` with ``PYTHONPATH=<tree>/src``),
the way a script or a notebook calls it; its CPU time (user + system, of the process and its
children) is taken from ``os.wait4``, its wall time from outside. The first run of each command
per tree fills the compile cache and is left out; then ``--runs`` runs per command and tree,
the trees alternating (a load that changes during the run affects them alike), and the median
is printed. CPU time is the figure to compare on a shared machine: the wall time grows with
the load of the other processes, the CPU time hardly.

    python benchmarks/warm_cli.py                                  # this tree, 5 runs each
    python benchmarks/warm_cli.py --tree /path/to/other/checkout --tree .  # before / after
    python benchmarks/warm_cli.py --runs 9 --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: the commands measured (arguments of ``airspring``), with the short names the table uses
COMMANDS = {
    "--help": ["--help"],
    "check": ["check", "examples/lfd_2chamber.toml"],
    "harmonic": ["harmonic", "examples/lfd_2chamber.toml", "-a", "1", "-f", "2"],
}


def run(tree: Path, args: list[str]) -> tuple[float, float, int]:
    """One ``airspring`` process of ``tree`` -> (CPU s, wall s, exit status)."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "PYTHONWARNINGS": "ignore"}
    t0 = time.perf_counter()
    p = subprocess.Popen(
        [sys.executable, "-m", "airspring", *args],
        cwd=ROOT,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    return usage.ru_utime + usage.ru_stime, wall, p.returncode


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tree", type=Path, action="append", help="source tree (repeatable; default: this one)")
    ap.add_argument("--runs", type=int, default=5, help="measured runs per command and tree")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    trees = [t.resolve() for t in (args.tree or [ROOT])]
    print(
        f"# warm command line: median of {args.runs} processes; {len(os.sched_getaffinity(0))} cores, "
        f"load {os.getloadavg()[0]:.2f}"
    )
    samples = {(str(t), c): [] for t in trees for c in COMMANDS}
    for t in trees:
        for cmd in COMMANDS.values():
            _, _, rc = run(t, cmd)  # fills the compile cache of this tree
            if rc != 0:
                raise RuntimeError(f"{t}: airspring {' '.join(cmd)} exited with {rc}")
    for _ in range(args.runs):
        for name, cmd in COMMANDS.items():
            for t in trees:
                cpu, wall, _ = run(t, cmd)
                samples[(str(t), name)].append((cpu, wall))
    print(f"{'tree':<40} {'command':<10} {'CPU s':>7} {'wall s':>7}")
    result = {}
    for (t, name), s in samples.items():
        cpu, wall = statistics.median(c for c, _ in s), statistics.median(w for _, w in s)
        result.setdefault(t, {})[name] = {"cpu_s": cpu, "wall_s": wall, "runs": s}
        print(f"{t[-40:]:<40} {name:<10} {cpu:7.3f} {wall:7.3f}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
