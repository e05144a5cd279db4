"""The heated duty with and without level control: the reference quarter car with walls that store heat
(``examples/quarter_car_walls.toml``) and the same car with a level controller
(``examples/quarter_car_walls_level.toml``) on an ISO 8608 class C road at 100 km/h, each timed (CPU seconds of
this process, one core) and summarised.

    python benchmarks/bench_level.py [--minutes 30]

Prints one table row per case: CPU seconds, integrator steps, final mean gas and wall temperatures, ride height
change, air mass at the start and the end, validity. The kernels are compiled (and cached) before the clock
starts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import airspring as asp

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=30.0)
    args = ap.parse_args(argv)
    road = asp.iso8608("C", 500.0, seed=1)
    print("| case | CPU s | steps | final mean gas degC | final wall degC | ride height change | air mass | valid |")
    print("|---|---|---|---|---|---|---|---|")
    for name in ("quarter_car_walls.toml", "quarter_car_walls_level.toml"):
        car = asp.load_quarter_car(ROOT / "examples" / name)
        asp.drive(car, road, 100 / 3.6, 2.0, every=1.0)  # compile before timing
        t0 = time.process_time()
        d = asp.drive(car, road, 100 / 3.6, args.minutes * 60.0, every=60.0)
        cpu = time.process_time() - t0
        # a drive that left the model's range is shown at its last window before it did, and says so
        first_bad = min((t for t in (d.crossed_at, d.collapsed_at) if t is not None), default=None)
        k = len(d.time) - 1 if first_bad is None else max(0, int(np.searchsorted(d.time, first_bad)) - 1)
        at = "" if d.valid else f" at {d.time[k] / 60:g} min"
        mass = d.air_mass * 1e3 if d.level_air_mass is None else d.level_air_mass[k] * 1e3
        print(
            f"| {name} | {cpu:.2f} | {d.steps} | "
            f"{', '.join(f'{x - 273.15:.1f}' for x in d.mean_temperature[k])}{at} | "
            f"{', '.join(f'{x - 273.15:.1f}' for x in d.wall_temperature[k])} | "
            f"{d.ride_height[k] * 1e3:+.1f} mm | {d.air_mass * 1e3:.2f} -> {mass:.2f} g | "
            f"{'no: ' + d.validity if not d.valid else 'yes'} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
