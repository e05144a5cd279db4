"""Quarter car speed: a response sweep of 2 road amplitudes x 13 frequencies and a 15 s ride.

Targets (compiled code cached): the sweep under 1 s on two cores (``workers=2``) and a 15 s ride
under 0.3 s. The plain scipy peer of the same quarter car is ``benchmarks/baseline_vehicle.py``
(``bench_vehicle_peer.py`` runs both); this file is the airspring side. Also measured: a force-coupled ride
with friction (Jenkins/Masing) elements against the same ride without them (the target: it costs about
what it costs without them), and the ride with a controlled valve (skyhook, frequency-selective) against the
passive one (the target: 1.5x its time).

    python benchmarks/bench_vehicle.py [--repeat 3] [--json out.json]

The road is an ISO 8608 class B profile (geometric mean G_d(n0) = 64e-6 m^3, n0 = 0.1 cycles/m,
waviness 2) over 0.02..3 cycles/m, synthesized here as a sum of sines with seeded random phases
(synthetic), or by ``airspring.vehicle.road`` when that module exists.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "quarter_car.toml"


class SineSumRoad:
    """ISO 8608 class B road as a sum of sines (seeded; synthetic), sampled every ``step`` m."""

    def __init__(self, length, step=0.05, seed=1, gd0=64e-6):
        n = np.arange(0.02, 3.0, 0.01)  # spatial frequencies [cycles/m]
        dn = 0.01
        amp = np.sqrt(2 * gd0 * (n / 0.1) ** -2 * dn)
        phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, n.size)
        self.x = np.arange(0.0, length + step / 2, step)
        self.h = (amp[None, :] * np.sin(2 * np.pi * n[None, :] * self.x[:, None] + phase)).sum(axis=1)
        self.length = float(length)

    def excitation(self, speed):
        from airspring.excitation import Sampled

        return Sampled(self.x / speed, self.h)


def cpu_now():
    """User + system CPU seconds of this process and its reaped children (pool workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


CPU = {}


def timed(fn, repeat):
    """Best and median wall time of ``repeat`` runs; the CPU time of the best run goes to CPU["last"]."""
    times, cpus, out = [], [], None
    for _ in range(repeat):
        c0, t0 = cpu_now(), time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpus.append(cpu_now() - c0)
    CPU["last"] = cpus[times.index(min(times))]
    return out, min(times), statistics.median(times)


def _controlled_rides(car, road, speed, passive_s, passive, repeat) -> dict:
    """The same ride with a controlled valve (on/off skyhook 1.5 / 40 mm^2, tau 10 ms; frequency-selective 4 / 20
    mm^2 on 12-25 Hz at 0.02 m/s) against the passive one: time, steps and rejected steps (the target: 1.5x)."""
    from airspring.physics.control import FrequencySelective, Skyhook
    from airspring.vehicle import ride

    out = {}
    kinds = {
        "skyhook": Skyhook(valve=0, on_area=1.5e-6, off_area=40e-6, time_constant=0.01),
        "frequency_selective": FrequencySelective(
            valve=0, on_area=20e-6, off_area=4e-6, time_constant=0.01, band=(12.0, 25.0), threshold=0.02
        ),
    }
    for name, ctl in kinds.items():
        c = car.replace(lfd=car.lfd.replace(controls=(ctl,)))
        ride(c, road, speed)
        rc, bc, _ = timed(lambda c=c: ride(c, road, speed), repeat)
        out.update({f"ride_{name}_s": bc, f"ride_{name}_steps": rc.steps, f"ride_{name}_ratio": bc / passive_s})
        print(
            f"the same ride with a {name} valve: best {bc:.3f} s (CPU {CPU['last']:.3f} s), {rc.steps} steps, "
            f"{rc.rejected} rejected (passive {passive.steps}, {passive.rejected}): {bc / passive_s:.2f}x the "
            f"passive ride's time (target 1.5x: {'MET' if bc < 1.5 * passive_s else 'MISSED'})"
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    from airspring.physics.elements import Jenkins, Masing
    from airspring.vehicle import load_quarter_car, response, ride

    car = load_quarter_car(CONFIG)
    res = {"cores": len(os.sched_getaffinity(0)), "load_before": os.getloadavg()[0]}
    speed = 60 / 3.6
    road = SineSumRoad(15.0 * speed)
    ride(car, road, speed)  # load the compiled code
    r, best, med = timed(lambda: ride(car, road, speed), args.repeat)
    res.update(ride_s=best, ride_median_s=med, ride_cpu_s=CPU["last"], ride_steps=r.steps, ride_summary=r.summary())
    print(
        f"15 s ride at 60 km/h, ISO 8608 class B (synthetic): best {best:.3f} s (CPU {CPU['last']:.3f} s), "
        f"median {med:.3f} s, "
        f"{r.steps} steps; W_k rms {r.summary()['body_accel_wk_rms_m_s2']:.4f} m/s^2 "
        f"(target < 0.3 s: {'MET' if best < 0.3 else 'MISSED'})"
    )

    tight = ride(car, road, speed, rtol=1e-9).summary()
    dev = {
        k: abs(r.summary()[k] / tight[k] - 1)
        for k in ("body_accel_wk_rms_m_s2", "wheel_load_ratio_rms", "stroke_rms_mm", "body_accel_rms_m_s2")
    }
    res["ride_vs_rtol_1e-9"] = dev
    print(
        "  deviation of the default ride (rtol 1e-6) from rtol 1e-9: "
        + ", ".join(f"{k} {v:.1e}" for k, v in dev.items())
    )
    friction = car.replace(lfd=car.lfd.replace(elements=(Jenkins(3e5, 60.0), Masing((2e5, 1e5), (20.0, 40.0)))))
    ride(friction, road, speed)
    rf, bf, mf = timed(lambda: ride(friction, road, speed), args.repeat)
    effort = rf.rhs_evaluations / r.rhs_evaluations
    res.update(
        ride_friction_s=bf, ride_friction_steps=rf.steps, friction_cost_ratio=bf / best, friction_effort_ratio=effort
    )
    print(
        f"the same ride with friction (Jenkins + 2-element Masing): best {bf:.3f} s (CPU {CPU['last']:.3f} s), "
        f"{rf.steps} steps, {rf.rejected} rejected "
        f"({bf / best:.2f}x the ride without in time, {effort:.2f}x in right-hand sides)"
    )

    res.update(_controlled_rides(car, road, speed, best, r, args.repeat))

    amps, freqs = [0.3e-3, 1e-3], np.geomspace(0.5, 30.0, 13)
    response(car, amps, freqs, workers=1, progress=False)
    for w in (2, 1):
        tab, best, med = timed(lambda w=w: response(car, amps, freqs, workers=w, progress=False).table, args.repeat)
        res[f"response_w{w}_s"], res[f"response_w{w}_median_s"] = best, med
        res[f"response_w{w}_converged"] = int(tab["converged"].sum())
        res[f"response_w{w}_cpu_s"] = CPU["last"]
        print(
            f"response 2 amplitudes x 13 frequencies, workers={w}: best {best:.3f} s (CPU {CPU['last']:.3f} s), "
            f"median {med:.3f} s, {tab['converged'].sum()}/{len(tab)} converged, {tab['periods'].sum()} periods, "
            f"{tab['steps'].sum()} steps"
            + (f" (target < 1 s on two cores: {'MET' if best < 1 else 'MISSED'})" if w == 2 else "")
        )
    res["load_after"] = os.getloadavg()[0]
    print(
        f"load average before {res['load_before']:.1f}, after {res['load_after']:.1f} on {res['cores']} cores "
        "(wall times on a loaded box are inflated; compare the CPU times)"
    )
    if args.json:
        args.json.write_text(json.dumps(res, indent=2, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
