"""The LFD as an FMU: cost of one doStep, and 10 s runs through the FMU against the same in airspring.

* ``doStep`` at 1 ms communication steps of the FMU of ``examples/quarter_car.toml``'s LFD under
  a harmonic compression (3 mm, 5 Hz), stepped with fmpy's ``FMU2Slave`` (setReal z, zdot;
  doStep; getReal F): the whole round trip per step, and the part of it that is
  :meth:`ForceElement.step_extrapolated` itself (the same loop without FMI);
* a 10 s harmonic run: FMPy's ``simulate_fmu`` (1 ms steps) against ``airspring.simulate``
  (one compiled integration, output every 1 ms);
* a 10 s quarter-car ride (examples/fmu_fmpy.py's master loop, 1 ms steps, body and wheel in
  Python RK4) against ``airspring.vehicle.ride`` (one compiled integration of the whole car).

Warm numba cache (one untimed run of each first); best of ``--repeat``.

    python benchmarks/bench_fmu.py
    python benchmarks/bench_fmu.py --repeat 1 --seconds 2     # quick
    python benchmarks/bench_fmu.py --accuracy                 # and the error per communication step
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
A, F_HZ = 3e-3, 5.0
W = 2 * np.pi * F_HZ


def _example():
    spec = importlib.util.spec_from_file_location("fmu_fmpy_example", ROOT / "examples" / "fmu_fmpy.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _best(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def do_step_cost(fmu_path, n=2000, dt=1e-3):
    """Seconds per doStep round trip (setReal, doStep, getReal) with fmpy's FMU2Slave."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    d = extract(str(fmu_path))
    md = read_model_description(d)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench"
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["z"], vr["zdot"]], [0.0, A * W])
    fmu.exitInitializationMode()
    t0 = time.perf_counter()
    for k in range(n):
        t = k * dt
        fmu.setReal([vr["z"], vr["zdot"]], [A * np.sin(W * t), A * W * np.cos(W * t)])
        fmu.doStep(t, dt)
        fmu.getReal([vr["F"]])
    secs = (time.perf_counter() - t0) / n
    fmu.terminate()
    fmu.freeInstance()
    return secs


def stepper_cost(model, n=2000, dt=1e-3):
    """Seconds per ForceElement.step_extrapolated (the same steps without FMI) and integrator steps per call."""
    from airspring.analysis.force_element import ForceElement

    fe = ForceElement(model, zdot0=A * W)
    t0 = time.perf_counter()
    for k in range(n):
        t = k * dt
        fe.step_extrapolated(t + dt, A * np.sin(W * t), A * W * np.cos(W * t))
    return (time.perf_counter() - t0) / n, fe.stats.accepted / n


def accuracy(
    fmu_path, model, cases=((2.0, 5e-3), (5.0, 3e-3), (10.0, 1e-3)), steps=(1e-4, 5e-4, 1e-3, 2e-3, 5e-3), duration=1.0
):
    """Largest |F_FMU - F_simulate| over the force range, per harmonic (Hz, m) and communication step [s].

    Returns rows ``(f, a, dt, whole run, after the first 10 ms)``.
    """
    from airspring import Harmonic, simulate

    ex = _example()
    rows = []
    for f, a in cases:
        for dt in steps:
            t, F = ex.harmonic_run(fmu_path, a, f, dt, duration)
            ref = simulate(model, Harmonic(a, f), t_out=t)
            e = np.abs(F - ref.force) / np.ptp(ref.force)
            rows.append((f, a, dt, float(e.max()), float(e[t > 0.01].max())))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=10.0, help="length of the harmonic run and of the ride [s]")
    ap.add_argument("--json", type=Path)
    ap.add_argument(
        "--accuracy",
        action="store_true",
        help="also the force error against airspring.simulate per communication step (harmonics 2-10 Hz)",
    )
    args = ap.parse_args(argv)
    from airspring import Harmonic, simulate
    from airspring.fmu import build_fmu
    from airspring.vehicle import load_quarter_car, ride

    ex = _example()
    car = load_quarter_car(ROOT / "examples" / "quarter_car.toml")
    tmp = Path(tempfile.mkdtemp(prefix="bench_fmu_"))
    t0 = time.perf_counter()
    fmu_path = build_fmu(car.lfd, tmp / "lfd.fmu")
    build_s = time.perf_counter() - t0
    T, dt = args.seconds, 1e-3
    t_out = np.arange(0.0, T + dt / 2, dt)
    # warm-up (compiled code loaded, FMU extracted once)
    do_step_cost(fmu_path, n=50)
    stepper_cost(car.lfd, n=50)
    simulate(car.lfd, Harmonic(A, F_HZ), t_out=t_out[:100])
    res = {"build_fmu_s": build_s}
    res["do_step_s"] = min(do_step_cost(fmu_path) for _ in range(args.repeat))
    per, steps = min(stepper_cost(car.lfd) for _ in range(args.repeat))
    res["force_element_step_s"], res["integrator_steps_per_do_step"] = per, steps
    res["harmonic_fmu_s"] = _best(lambda: ex.harmonic_run(fmu_path, A, F_HZ, dt, T), args.repeat)
    res["harmonic_airspring_s"] = _best(lambda: simulate(car.lfd, Harmonic(A, F_HZ), t_out=t_out), args.repeat)
    road = ex.SineRoad(10.0 * T)  # 10 m/s for T seconds
    ride(car, ex.SineRoad(5.0), 10.0)
    res["ride_fmu_s"] = _best(lambda: ex.quarter_car_master(fmu_path, car, road, 10.0, dt), args.repeat)
    res["ride_airspring_s"] = _best(lambda: ride(car, road, 10.0), args.repeat)
    print(f"build the FMU                      {res['build_fmu_s']:.2f} s")
    print(
        f"one doStep at 1 ms (FMPy round trip) {res['do_step_s'] * 1e6:.0f} us  "
        f"(ForceElement alone {res['force_element_step_s'] * 1e6:.0f} us, "
        f"{res['integrator_steps_per_do_step']:.2f} integrator steps per doStep)"
    )
    print(
        f"{T:g} s harmonic 3 mm / 5 Hz:  FMU (simulate_fmu, 1 ms) {res['harmonic_fmu_s']:.2f} s, "
        f"airspring.simulate {res['harmonic_airspring_s']:.3f} s"
    )
    print(
        f"{T:g} s quarter-car ride:      FMU master loop (1 ms) {res['ride_fmu_s']:.2f} s, "
        f"airspring.vehicle.ride {res['ride_airspring_s']:.3f} s"
    )
    if args.accuracy:
        print("harmonic        dt [ms]   max |dF| / force range   (after the first 10 ms)")
        for f, a, dt, e_all, e_late in accuracy(fmu_path, car.lfd):
            print(f"{a * 1e3:g} mm {f:4g} Hz   {dt * 1e3:5.1f}     {e_all:9.2e}                {e_late:9.2e}")
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
