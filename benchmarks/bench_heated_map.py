"""The micro-juddering map at the heated state: the reference quarter car (``examples/quarter_car.toml``) cold and
with its gas and walls at the temperature of a 30-minute drive on a class C road at 100 km/h (79.1 degC,
docs/vehicle.md), held at its static height by a level controller (the static pressure kept, the air mass
T_0/T lower) and without one (the air mass kept: the body lifted).

    python benchmarks/bench_heated_map.py [--temperature 79.1]

Prints per case the static equilibrium, then the body gain and the wheel-load ratio at 0.1 and 0.3 mm road
amplitude: the body resonance (its peak over 0.6-3 Hz) and the wheel hop (its peak over 15-21 Hz).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import airspring as asp

ROOT = Path(__file__).resolve().parents[1]
BODY = np.round(np.arange(0.6, 3.01, 0.2), 2)
HOP = np.round(np.arange(15.0, 21.01, 0.5), 2)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--temperature", type=float, default=79.1, help="the heated gas and walls [degC]")
    args = ap.parse_args(argv)
    car = asp.load_quarter_car(ROOT / "examples" / "quarter_car.toml")
    lfd, hot = car.lfd, 273.15 + args.temperature
    cases = {
        "cold (20 degC)": car,
        f"heated ({args.temperature:g} degC), levelled": car.replace(
            lfd=lfd.replace(initial_temperature=hot, ambient_temperature=hot)
        ),
        f"heated ({args.temperature:g} degC), closed": car.replace(
            lfd=lfd.replace(
                initial_temperature=hot,
                ambient_temperature=hot,
                initial_pressure=lfd.initial_pressure * hot / lfd.initial_temperature,
            )
        ),
    }
    print(
        "| case | air mass | road amplitude | body peak: gain at Hz | wheel hop: wheel-load ratio at Hz | converged |"
    )
    print("|---|---|---|---|---|---|")
    for name, c in cases.items():
        mass = f"{c.lfd.initial_masses().sum() * 1e3:.2f} g"
        try:
            _ = c.equilibrium_compression
        except ValueError as exc:
            print(f"| {name} | {mass} | - | no static equilibrium: {exc} | | |")
            continue
        for a in (1e-4, 3e-4):
            t = asp.response(c, [a], list(BODY) + list(HOP), workers=1, progress=False).table
            body, hop = t[t.frequency_hz <= 3.0], t[t.frequency_hz >= 15.0]
            b, h = body.loc[body.body_gain.idxmax()], hop.loc[hop.wheel_load_ratio.idxmax()]
            print(
                f"| {name} | {mass} | {a * 1e3:g} mm | {b.body_gain:.3f} at {b.frequency_hz:g} | "
                f"{h.wheel_load_ratio:.4f} at {h.frequency_hz:g} | {bool(t.converged.all())} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
