"""The LFD as an FMU in FMPy: a displacement-driven run and a quarter car assembled around it.

Run from the repository root (a Python with airspring and its ``fmu`` extra installed)::

    python examples/fmu_fmpy.py

1. builds ``lfd.fmu`` of ``examples/quarter_car.toml``'s LFD (``airspring fmu`` does the same);
2. drives it with FMPy's ``simulate_fmu`` under a harmonic compression and compares the force
   with ``airspring.simulate``;
3. closes a quarter car around it in a small master loop (body and wheel integrated here, the
   FMU stepped with fmpy's ``FMU2Slave``) and compares it with ``airspring.vehicle.ride``.

Signs: ``z > 0`` compresses the spring; ``F > 0`` pushes the body up and the wheel down.
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


class SineRoad:
    """Two sine waves (2.5 m and 0.9 m long, 5 and 1.5 mm high) fading in over the first metre (synthetic)."""

    length = 30.0

    def __init__(self, length: float = 30.0):
        self.length = length

    def excitation(self, speed):
        from airspring.excitation import Sampled
        x = np.linspace(0.0, self.length, int(self.length * 200) + 1)
        fade = 1.0 - np.exp(-(x / 1.0) ** 2)
        h = fade * (5e-3 * np.sin(2 * np.pi * x / 2.5) + 1.5e-3 * np.sin(2 * np.pi * x / 0.9 + 1.0))
        return Sampled(x / speed, h)


def harmonic_run(fmu_path, amplitude=3e-3, frequency=5.0, dt=1e-3, duration=1.0):
    """FMPy's master drives the FMU with z = a sin(2 pi f t) and zdot; returns (time [s], F [N])."""
    from fmpy import simulate_fmu
    w = 2 * np.pi * frequency
    t = np.arange(0.0, duration + dt / 2, dt)
    signals = np.array(list(zip(t, amplitude * np.sin(w * t), amplitude * w * np.cos(w * t))),
                       dtype=[("time", float), ("z", float), ("zdot", float)])
    r = simulate_fmu(str(fmu_path), stop_time=duration, step_size=dt, output_interval=dt, input=signals,
                     output=["F", "F_gas", "F_bellows"])
    return r["time"], r["F"]


def quarter_car_master(fmu_path, car, road, speed, dt=1e-3):
    """A quarter car whose suspension is the FMU: body and wheel integrated here (RK4 per step).

    Each communication step: set z = z_eq + x_w - x_b and zdot = v_w - v_b at t_k, step the FMU
    to t_k + dt, then integrate body and wheel over the step with the force linear between the
    FMU's outputs at t_k and t_k + dt (the tire force from the road, lifting off). Returns
    ``(time [s], body acceleration [m/s^2], wheel load [N])`` at the communication points.
    """
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from scipy.interpolate import CubicSpline
    unzipped = extract(str(fmu_path))
    md = read_model_description(unzipped)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="suspension")
    exc = road.excitation(speed)
    u = CubicSpline(exc.time, exc.displacement)
    udot = u.derivative()
    t_end = float(exc.time[-1])
    M, m, kt, ct, g = car.body_mass, car.wheel_mass, car.tire_stiffness, car.tire_damping, car.gravity
    z_eq = car.equilibrium_compression

    def tire(t, y):
        s = min(t, t_end)
        return max(0.0, (M + m) * g + kt * (u(s) - y[2]) + ct * (udot(s) - y[3]))

    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["z"], vr["zdot"]], [z_eq, 0.0])
        fmu.exitInitializationMode()
        n = int(round(t_end / dt))
        y = np.zeros(4)                         # x_b, v_b, x_w, v_w from static equilibrium [m, m/s]
        F = fmu.getReal([vr["F"]])[0]
        accel, load = [F / M - g], [tire(0.0, y)]
        for k in range(n):
            t = k * dt
            fmu.setReal([vr["z"], vr["zdot"]], [z_eq + y[2] - y[0], y[3] - y[1]])
            fmu.doStep(t, dt)
            F1 = fmu.getReal([vr["F"]])[0]

            def rate(s, y, F0=F, F1=F1, t=t):
                Fs = F0 + (F1 - F0) * (s - t) / dt
                return np.array([y[1], Fs / M - g, y[3], (tire(s, y) - Fs) / m - g])
            k1 = rate(t, y)
            k2 = rate(t + dt / 2, y + dt / 2 * k1)
            k3 = rate(t + dt / 2, y + dt / 2 * k2)
            k4 = rate(t + dt, y + dt * k3)
            y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            F = F1
            accel.append(F / M - g)
            load.append(tire(t + dt, y))
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return np.arange(n + 1) * dt, np.array(accel), np.array(load)


def main(out_dir=None):
    from airspring import Harmonic, simulate
    from airspring.fmu import build_fmu
    from airspring.vehicle import load_quarter_car, ride
    out_dir = Path(out_dir or tempfile.mkdtemp(prefix="airspring_fmu_"))
    car = load_quarter_car(HERE / "quarter_car.toml")
    fmu_path = build_fmu(car.lfd, out_dir / "lfd.fmu")
    print(f"built {fmu_path}")

    t, F = harmonic_run(fmu_path)
    ref = simulate(car.lfd, Harmonic(3e-3, 5.0), t_out=t)
    err = np.abs(F - ref.force).max() / np.ptp(ref.force)
    print(f"harmonic 3 mm at 5 Hz, 1 ms steps: force {F.min():.1f} .. {F.max():.1f} N, "
          f"largest difference to airspring.simulate {err:.2e} of the force range")

    road, speed = SineRoad(10.0), 10.0
    t, accel, load = quarter_car_master(fmu_path, car, road, speed)
    r = ride(car, road, speed)
    a_fmu, a_ref = np.sqrt(np.mean(accel ** 2)), r.summary()["body_accel_rms_m_s2"]
    w_fmu, w_ref = np.std(load) / car.static_wheel_load, r.summary()["wheel_load_ratio_rms"]
    print(f"quarter car at {speed * 3.6:.0f} km/h: body acceleration rms {a_fmu:.4f} m/s^2 (airspring vehicle "
          f"{a_ref:.4f}), wheel load rms / static {w_fmu:.5f} ({w_ref:.5f})")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
