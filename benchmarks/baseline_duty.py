"""An independent brute-force program of a long rig run with walls that store heat, and its 30-minute comparison.

The program integrates the chamber equations (docs/model.md, section 3) of two chambers joined by a linear valve,
each with a wall that stores heat, by scipy's Radau from rest (rtol 1e-10): plain numpy, nothing of airspring's
packing, kernels or integrator is shared. ``tests/test_duty.py`` runs it over 60 s; this script over the
issue-sized 30 minutes (it takes some minutes: Radau steps through every one of the 3600 cycles in Python).

    python benchmarks/baseline_duty.py [--minutes 30] [--every 60]

Prints, per recorded cycle, airspring's mean gas and wall temperatures (``airspring.duty``) beside the
program's at the same 64 instants of that cycle, and the largest difference [K].
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

V1, V2, A1, A2, AW, P0, T0 = 1.5e-3, 1.5e-3, 0.02, -0.012, 0.08, 9e5, 293.15
H, G, C1, C2, HO = 20.0, 8e-8, 150.0, 90.0, 10.0
SAMPLES = 64


def model():
    """The same two-chamber LFD as airspring's objects (imported here only, never by :func:`brute_force`)."""
    from airspring.model import LFD
    from airspring.physics.geometry import Chamber
    from airspring.physics.heat import Wall
    from airspring.physics.valves import LinearValve

    ch = [Chamber("upper", V1, A1, A1, AW, wall=Wall(C1, HO)), Chamber("lower", V2, A2, A2, AW, wall=Wall(C2, HO))]
    return LFD(
        chambers=ch,
        valves=[LinearValve(between=("upper", "lower"), conductance=G)],
        initial_pressure=P0,
        ambient_pressure=1e5,
        initial_temperature=T0,
        ambient_temperature=T0,
        heat_transfer_coefficient=H,
    )


def brute_force(amplitude, frequency, t_end, t_eval):
    """Gas temperatures T_i and wall temperatures T_W,i [K] of the two chambers at ``t_eval`` [s] from rest
    (plain numpy, Radau, rtol 1e-10), the stroke ``amplitude sin(2 pi f t)`` [m]."""
    R, kappa = 287.05, 1.4
    cv = R / (kappa - 1)
    cp = kappa * cv
    w = 2 * np.pi * frequency
    area, vol, cap = np.array([A1, A2]), np.array([V1, V2]), np.array([C1, C2])

    def rhs(t, x):
        m, u, tw = x[:2], x[2:4], x[4:]
        z, zdot = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
        v = vol - area * z
        p, temp = (kappa - 1) * u / v, u / (m * cv)
        md = G * (p[0] - p[1])  # from upper to lower
        tup = temp[0] if md >= 0 else temp[1]
        q = H * AW * (tw - temp)
        dm = np.array([-md, md])
        du = p * area * zdot + cp * tup * dm + q
        dtw = (-q - HO * AW * (tw - T0)) / cap
        return np.concatenate((dm, du, dtw))

    m0 = P0 * vol / (R * T0)
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        np.concatenate((m0, m0 * cv * T0, [T0, T0])),
        method="Radau",
        rtol=1e-10,
        atol=np.concatenate((m0 * 1e-12, m0 * cv * T0 * 1e-12, [1e-9, 1e-9])),
        t_eval=t_eval,
        max_step=1 / (20 * frequency),
    )
    m, u, tw = sol.y[:2], sol.y[2:4], sol.y[4:]
    return u / (m * cv), tw


def cycle_means(amplitude, frequency, t_end, ends):
    """The program's mean gas and wall temperatures over the cycle that ends at each of ``ends`` [s]
    (64 instants per cycle, as :func:`airspring.duty` records them): two arrays, cycles x chambers."""
    period = 1 / frequency
    instants = np.concatenate([t - period + np.arange(SAMPLES) * period / SAMPLES for t in ends])
    temp, tw = brute_force(amplitude, frequency, t_end, instants)
    gas = temp.reshape(2, len(ends), SAMPLES).mean(axis=2).T
    wall = tw.reshape(2, len(ends), SAMPLES).mean(axis=2).T
    return gas, wall


def main(argv=None) -> int:
    from airspring.analysis.duty import duty

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--every", type=float, default=60.0, help="recording interval [s]")
    args = ap.parse_args(argv)
    a, f, t_end = 3e-3, 2.0, args.minutes * 60.0
    t = time.process_time()
    r = duty(model(), a, f, t_end, every=args.every, samples=SAMPLES)
    ours = time.process_time() - t
    t = time.process_time()
    gas, wall = cycle_means(a, f, t_end, r.time)
    theirs = time.process_time() - t
    print("| t s | gas upper, lower K (airspring) | the program | wall upper, lower K (airspring) | the program |")
    print("|---|---|---|---|---|")
    for k in sorted({0, len(r.time) // 2, len(r.time) - 1}):
        print(
            f"| {r.time[k]:g} | {r.mean_temperature[k, 0]:.4f}, {r.mean_temperature[k, 1]:.4f} | "
            f"{gas[k, 0]:.4f}, {gas[k, 1]:.4f} | {r.wall_temperature[k, 0]:.4f}, {r.wall_temperature[k, 1]:.4f} | "
            f"{wall[k, 0]:.4f}, {wall[k, 1]:.4f} |"
        )
    dg, dw = np.max(np.abs(r.mean_temperature - gas)), np.max(np.abs(r.wall_temperature - wall))
    print(
        f"\nlargest difference over {len(r.time)} recorded cycles: gas {dg:.2e} K, wall {dw:.2e} K "
        f"(airspring {ours:.2f} s CPU, the program {theirs:.0f} s CPU)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
