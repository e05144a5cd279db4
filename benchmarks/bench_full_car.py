"""The full car (examples/full_car.toml): airspring against the scipy peer (benchmarks/baseline_full_car.py).

* a 15 s ride at 60 km/h on a two-track ISO 8608 class B road (synthetic: ``airspring.iso8608("B", 250,
  seed=1, tracks=2)``, the isotropic left/right coherence), airspring at its default tolerance (rtol 1e-6)
  and the peer at rtol 1e-8 (its summary within 8.7e-7 of its rtol 1e-10, benchmarks/README.md): CPU times
  and the deviation of airspring's summary from the peer's;
* the response, 1 mm x 12 frequencies 0.5-30 Hz, parallel and opposite tracks (2 x 12 periodic states),
  airspring in this process; the peer on ``--peer-points`` of them (a point takes it 20-30 s), at rtol 1e-8:
  CPU per point and the deviation of the first harmonics.

    python benchmarks/bench_full_car.py [--peer-points 2] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "full_car.toml"
sys.path.insert(0, str(Path(__file__).resolve().parent))


def _cpu(fn):
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--peer-points", type=int, default=2)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    import airspring as asp
    import baseline_full_car as peer
    from airspring.vehicle.full_response import full_response
    from airspring.vehicle.full_ride import full_ride

    car = asp.load_full_car(CONFIG)
    road = asp.iso8608("B", 250.0, seed=1, tracks=2)
    speed = 60 / 3.6
    full_ride(car, road, speed)  # loads the compiled code
    ride, t_ride = _cpu(lambda: full_ride(car, road, speed))
    ours = ride.summary()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "road.csv"
        asp.write_road(road, path)
        pc = peer.load_config(CONFIG)
        x, left, right, _ = peer.read_road(path)
        (res, _), t_peer = _cpu(lambda: peer.ride(pc, x, left, right, speed, seconds=15.0, rtol=1e-8))
    theirs = peer.ride_summary(pc, res[1])
    keys = [
        "heave_accel_rms_m_s2",
        "pitch_accel_rms_rad_s2",
        "roll_accel_rms_rad_s2",
        *(f"wheel_load_ratio_rms_{c}" for c in ("fl", "fr", "rl", "rr")),
    ]
    ours_std = {
        "heave_accel_rms_m_s2": float(np.std(ride.outputs["heave_accel"])),
        "pitch_accel_rms_rad_s2": float(np.std(ride.outputs["pitch_accel"])),
        "roll_accel_rms_rad_s2": float(np.std(ride.outputs["roll_accel"])),
        **{k: ours[k] for k in keys[3:]},
    }
    ride_dev = max(abs(ours_std[k] / theirs[k] - 1) for k in keys)
    freqs = np.logspace(np.log10(0.5), np.log10(30.0), 12)
    resp = {}
    t_resp = 0.0
    for tracks in ("parallel", "opposite"):
        r, t = _cpu(
            lambda tracks=tracks: full_response(car, [1e-3], freqs, speed=speed, tracks=tracks, workers=1).table
        )
        resp[tracks], t_resp = r, t_resp + t
    points = [(tracks, f) for tracks in ("parallel", "opposite") for f in freqs[[3, 8]]][: args.peer_points]
    dev, t_points = [], 0.0
    for tracks, f in points:
        row, t = _cpu(lambda f=f, tracks=tracks: peer.harmonic_point(pc, 1e-3, f, speed, tracks=tracks, rtol=1e-8))
        t_points += t
        mine = resp[tracks].iloc[int(np.argmin(np.abs(freqs - f)))]
        for key in ("body_heave_gain", "wheel_load_ratio_fl", "wheel_load_ratio_rl"):
            if key in row and abs(row[key]) > 1e-6:
                dev.append(abs(mine[key] / row[key] - 1))
    out = {
        "ride_cpu_s": t_ride,
        "ride_steps": ride.steps,
        "peer_ride_cpu_s": t_peer,
        "ride_ratio": t_peer / t_ride,
        "ride_summary_max_rel_dev": ride_dev,
        "response_2x12_cpu_s": t_resp,
        "response_converged": int(sum(r["converged"].sum() for r in resp.values())),
        "peer_cpu_per_point_s": t_points / max(len(points), 1),
        "response_ratio_per_point": (t_points / max(len(points), 1)) / (t_resp / 24),
        "response_max_rel_dev": max(dev) if dev else float("nan"),
    }
    for k, v in out.items():
        print(f"{k:28s} {v:.4g}" if isinstance(v, float) else f"{k:28s} {v}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
