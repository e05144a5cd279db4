"""The duty of long runs: a 30-minute rig run at 3 Hz and 30-minute drives (quarter cars, the full car) on an ISO
8608 class C road at 100 km/h, each timed (CPU seconds of this process, one core) and summarised.

    python benchmarks/bench_duty.py [--minutes 30]

Prints one table row per case: what ran, CPU seconds, integrator steps, final mean gas (and wall) temperatures,
c_dyn / ride-height change. The kernels are compiled (and cached) before the clock starts.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import airspring as asp

ROOT = Path(__file__).resolve().parents[1]


def _cpu(fn):
    t = time.process_time()
    out = fn()
    return out, time.process_time() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=30.0)
    args = ap.parse_args(argv)
    seconds = args.minutes * 60.0
    lfd = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")
    asp.duty(lfd, 3e-3, 3.0, 2.0)  # compile before timing
    road = asp.iso8608("C", 500.0, seed=1)
    print("| case | CPU s | steps | final mean gas temperature degC | final wall degC | change | valid |")
    print("|---|---|---|---|---|---|---|")
    r, t = _cpu(lambda: asp.duty(lfd, 3e-3, 3.0, seconds, every=10.0))
    print(
        f"| rig, reference LFD, 3 mm at 3 Hz, {args.minutes:g} min | {t:.2f} | {r.steps} | "
        f"{', '.join(f'{x - 273.15:.1f}' for x in r.mean_temperature[-1])} | held at 20 | "
        f"c_dyn {r.cdyn[0] * 1e-3:.1f} -> {r.cdyn[-1] * 1e-3:.1f} N/mm | {r.validity or 'yes'} |"
    )
    for name in ("quarter_car.toml", "quarter_car_walls.toml"):
        car = asp.load_quarter_car(ROOT / "examples" / name)
        asp.drive(car, road, 100 / 3.6, 2.0, every=1.0)  # compile before timing
        d, t = _cpu(lambda car=car: asp.drive(car, road, 100 / 3.6, seconds, every=60.0))
        # a drive that left the model's range is shown at its last window before it did, and says so
        first_bad = min((t for t in (d.crossed_at, d.collapsed_at) if t is not None), default=None)
        k = len(d.time) - 1 if first_bad is None else max(0, int(np.searchsorted(d.time, first_bad)) - 1)
        walls = ", ".join(f"{x - 273.15:.1f}" for x in d.wall_temperature[k]) if d.walls else "held at 20"
        at = "" if d.valid else f" (at t = {d.time[k]:g} s, the last valid window)"
        print(
            f"| ride, {name}, class C, 100 km/h, {args.minutes:g} min | {t:.2f} | {d.steps} | "
            f"{', '.join(f'{x - 273.15:.1f}' for x in d.mean_temperature[k])}{at} | {walls} | "
            f"ride height +{d.ride_height[k] * 1e3:.1f} mm, W_k {d.body_accel_wk_rms[0]:.2f} -> "
            f"{d.body_accel_wk_rms[k]:.2f} m/s^2 | {'no: ' + d.validity if not d.valid else 'yes'} |"
        )
    _full_car(road, seconds, args.minutes)
    return 0


def _full_car(road, seconds, minutes):
    """The full car's drive on the same road (one track: both sides alike): the front and the rear corner."""
    from airspring.vehicle.full_duty import full_drive

    car = asp.load_full_car(ROOT / "examples" / "full_car.toml")
    full_drive(car, road, 100 / 3.6, 2.0, every=1.0)  # compile before timing
    d, t = _cpu(lambda: full_drive(car, road, 100 / 3.6, seconds, every=60.0))
    k = len(d.time) - 1
    gas = ", ".join(f"{x - 273.15:.1f}" for x in (d.mean_temperature[k, 0], d.mean_temperature[k, 4]))
    print(
        f"| full car, full_car.toml, class C, 100 km/h, {minutes:g} min | {t:.2f} | {d.steps} | "
        f"{gas} (front, rear upper) | held at 20 | ride height front +{d.ride_height[k, 0] * 1e3:.1f}, rear "
        f"+{d.ride_height[k, 2] * 1e3:.1f} mm, seat W_k {d.seat_accel_wk_rms[0]:.2f} -> {d.seat_accel_wk_rms[k]:.2f} "
        f"m/s^2 | {'no: ' + d.validity if not d.valid else 'yes'} |"
    )


if __name__ == "__main__":
    raise SystemExit(main())
