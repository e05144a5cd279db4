"""airspring's quarter car against the plain scipy peer (benchmarks/baseline_vehicle.py), at the same accuracy.

Two tasks on the reference quarter car (examples/quarter_car.toml):

* the harmonic road response, 2 road amplitudes (0.3, 1 mm) x 13 frequencies (0.5-30 Hz),
  periodic steady state by shooting: airspring ``response(..., workers=2)`` against the peer
  (serial, one core; its two-core time would be at best half);
* a 15 s ride at 60 km/h over an ISO 8608 class B road (``airspring.vehicle.road.iso8608``, seed 1,
  synthetic): airspring ``ride`` against the peer (LSODA over the cubic spline of the same samples).

Accuracy: the reference is the peer at rtol 1e-11. Errors: response -- the largest relative error
of body gain and wheel-load ratio over the points both converged; ride -- the relative errors of
the body acceleration rms, the W_k-weighted rms and the wheel-load ratio rms, and, as a second
measure, the rms of the time series' deviation (body acceleration, tire force, on the common
1 kHz grid) over their standard deviation (an rms can be right by cancellation; the series cannot).
The peer is timed at the loosest rtol (1e-6, 1e-7, 1e-8, 1e-9, 1e-10) whose errors are no larger
than airspring's (default tolerances) up to a factor 2 -- for the ride in both measures -- (errors of
the same size, "the same accuracy"; PEER_RTOLS are a decade apart); the speed-up is the peer's time
there over airspring's.

    python benchmarks/bench_vehicle_peer.py [--repeat 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

print = functools.partial(print, flush=True)  # noqa: A001 (progress while it runs)

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import baseline_vehicle as peer  # noqa: E402

CONFIG = HERE.parent / "examples" / "quarter_car.toml"
AMPS = (0.3e-3, 1e-3)
FREQS = np.geomspace(0.5, 30.0, 13)
SPEED = 60 / 3.6
PEER_RTOLS = (1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: errors within this factor of airspring's count as the same accuracy
SAME = 2.0


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, min(times)


def response_error(table, ref) -> float:
    """Largest relative error of body gain and wheel-load ratio over the points both converged."""
    err = 0.0
    for (_, row), r in zip(table.iterrows(), ref):
        if row["converged"] and r["converged"]:
            for key in ("body_gain", "wheel_load_ratio"):
                err = max(err, abs(row[key] / r[key] - 1))
    return err


def series_error(acc, ft, ref_acc, ref_ft) -> float:
    """The larger of the rms deviations of body acceleration and tire force over their standard deviations."""
    n = min(len(acc), len(ref_acc))
    return max(
        float(np.sqrt(np.mean((acc[:n] - ref_acc[:n]) ** 2)) / np.std(ref_acc[:n])),
        float(np.sqrt(np.mean((ft[:n] - ref_ft[:n]) ** 2)) / np.std(ref_ft[:n])),
    )


def ride_metrics(t, acc, ft, w):
    from airspring.vehicle.comfort import weighted_rms

    fs = (len(t) - 1) / (t[-1] - t[0])
    return np.array([np.sqrt(np.mean(acc**2)), weighted_rms(acc, fs, "Wk"), np.std(ft) / w])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    from airspring.vehicle import load_quarter_car, response, ride
    from airspring.vehicle.road import iso8608

    res = {"cores": len(os.sched_getaffinity(0)), "load_before": os.getloadavg()[0]}
    car = load_quarter_car(CONFIG)
    cfg = peer.load_config(CONFIG)
    W = car.static_wheel_load

    # -- response ---------------------------------------------------------------------------
    response(car, AMPS, FREQS, workers=1, progress=False)  # compiled code loaded
    tab, t_air = best_of(lambda: response(car, AMPS, FREQS, workers=2, progress=False).table, args.repeat)
    ref = peer.response(cfg, AMPS, FREQS, rtol=1e-11, tol=1e-9)
    e_air = response_error(tab, ref)
    res.update(
        response_airspring_s=t_air,
        response_airspring_error=e_air,
        response_converged=f"{int(tab['converged'].sum())}/{len(tab)}",
        response_reference_converged=f"{sum(r['converged'] for r in ref)}/{len(ref)}",
    )
    print(
        f"response 2 x 13, airspring workers=2: {t_air:.3f} s, {res['response_converged']} converged, "
        f"error {e_air:.2e} vs the peer at rtol 1e-11 ({res['response_reference_converged']} converged)"
    )
    for rtol in PEER_RTOLS:
        t0 = time.perf_counter()
        rows = peer.response(cfg, AMPS, FREQS, rtol=rtol)
        t_peer = time.perf_counter() - t0
        e = max(
            abs(r[k] / q[k] - 1)
            for r, q in zip(rows, ref)
            for k in ("body_gain", "wheel_load_ratio")
            if r["converged"] and q["converged"]
        )
        n_ok = sum(r["converged"] for r in rows)
        print(f"  peer rtol {rtol:g}: {t_peer:.2f} s (one core), {n_ok}/{len(rows)} converged, error {e:.2e}")
        res[f"response_peer_{rtol:g}_s"], res[f"response_peer_{rtol:g}_error"] = t_peer, e
        if e <= SAME * max(e_air, 1e-12):
            res.update(response_peer_rtol=rtol, response_peer_s=t_peer, response_speedup=t_peer / t_air)
            break
    if "response_speedup" in res:
        print(
            f"  same accuracy: peer rtol {res['response_peer_rtol']:g}, speed-up {res['response_speedup']:.0f}x "
            f"(against the peer on two cores at best {res['response_speedup'] / 2:.0f}x)"
        )

    # -- ride -------------------------------------------------------------------------------
    road = iso8608("B", 15.0 * SPEED, seed=1)
    ride(car, road, SPEED)
    r, t_ride = best_of(lambda: ride(car, road, SPEED), args.repeat)
    m_air = ride_metrics(r.time, r.body_accel, r.wheel_load, W)
    (t, acc, ft, *_), t_ref = peer.ride(cfg, road.distance / SPEED, road.elevation, rtol=1e-11, fs=1000.0)
    m_ref, ref_acc, ref_ft = ride_metrics(t, acc, ft, W), acc, ft
    e_ride = float(np.max(np.abs(m_air / m_ref - 1)))
    s_ride = series_error(r.body_accel, r.wheel_load, ref_acc, ref_ft)
    res.update(
        ride_airspring_s=t_ride,
        ride_airspring_error=e_ride,
        ride_airspring_series_error=s_ride,
        ride_reference_s=t_ref,
        ride_metrics_airspring=m_air.tolist(),
        ride_metrics_reference=m_ref.tolist(),
        ride_steps=r.steps,
        ride_rejected=r.rejected,
    )
    print(
        f"15 s ride at 60 km/h, class B: airspring {t_ride:.3f} s ({r.steps} steps), error {e_ride:.2e} (rms, "
        f"W_k rms, wheel load rms vs the peer at rtol 1e-11, {t_ref:.1f} s), time series {s_ride:.2e}"
    )
    for rtol in PEER_RTOLS:
        (t, acc, ft, *_), t_peer = peer.ride(cfg, road.distance / SPEED, road.elevation, rtol=rtol, fs=1000.0)
        e = float(np.max(np.abs(ride_metrics(t, acc, ft, W) / m_ref - 1)))
        se = series_error(acc, ft, ref_acc, ref_ft)
        print(f"  peer rtol {rtol:g}: {t_peer:.2f} s, error {e:.2e}, time series {se:.2e}")
        res[f"ride_peer_{rtol:g}_s"], res[f"ride_peer_{rtol:g}_error"] = t_peer, e
        res[f"ride_peer_{rtol:g}_series_error"] = se
        if e <= SAME * max(e_ride, 1e-12) and se <= SAME * max(s_ride, 1e-12):
            res.update(ride_peer_rtol=rtol, ride_peer_s=t_peer, ride_speedup=t_peer / t_ride)
            break
    if "ride_speedup" in res:
        print(f"  same accuracy: peer rtol {res['ride_peer_rtol']:g}, speed-up {res['ride_speedup']:.0f}x")
    res["load_after"] = os.getloadavg()[0]
    if args.json:
        args.json.write_text(json.dumps(res, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
