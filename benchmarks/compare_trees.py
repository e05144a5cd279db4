"""Engine speed of two source trees, alternating runs on the same machine: the Figure-6 sweep, a ride, a response.

Each measurement runs in a fresh process with ``PYTHONPATH=<tree>/src`` (warm numba cache: one untimed
call first), in the order A, B, A, B, ...; the best CPU time of each tree is reported, since a shared
machine only ever adds time. The work (the same in both trees):

* the Figure-6 sweep of ``examples/lfd_2chamber.toml``: 1, 2, 3 mm x 41 frequencies 0.01-100 Hz,
  periodic steady state, ``workers=1``;
* a 15 s quarter-car ride (``examples/quarter_car.toml``, a synthetic ISO 8608 class B road, seed 1, at
  60 km/h);
* the quarter car's response, 0.3 and 1 mm x 13 frequencies 0.5-30 Hz, ``workers=1``.

    python benchmarks/compare_trees.py BEFORE_TREE AFTER_TREE [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_WORK = r"""
import json, sys, time
import numpy as np
import airspring as asp
root = sys.argv[1]
model = asp.load_config(root + "/examples/lfd_2chamber.toml")
car = asp.load_quarter_car(root + "/examples/quarter_car.toml")
road = asp.iso8608("B", 250.0, seed=1)
freqs = np.logspace(-2, 2, 41)
jobs = {
    "sweep_fig6_s": lambda: asp.sweep(model, [1e-3, 2e-3, 3e-3], freqs, workers=1),
    "ride_15s_s": lambda: asp.ride(car, road, speed=60 / 3.6),
    "response_2x13_s": lambda: asp.response(car, [0.3e-3, 1e-3], np.linspace(0.5, 30, 13), workers=1),
}
out = {}
for name, job in jobs.items():
    job()                                     # loads the compiled code
    t0 = time.process_time()
    job()
    out[name] = time.process_time() - t0
print(json.dumps(out))
"""


def measure(tree: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    res = subprocess.run([sys.executable, "-c", _WORK, str(tree)], env=env, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    best = {"before": {}, "after": {}}
    for _ in range(args.rounds):
        for label, tree in (("before", args.before), ("after", args.after)):
            for k, v in measure(tree.resolve()).items():
                best[label][k] = min(v, best[label].get(k, float("inf")))
    print(f"{'CPU time, best of ' + str(args.rounds):28s} {'before':>10s} {'after':>10s} {'after/before':>13s}")
    for k in best["before"]:
        b, a = best["before"][k], best["after"][k]
        print(f"{k:28s} {b:10.3f} {a:10.3f} {a / b:13.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
