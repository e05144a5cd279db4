"""Remake the frequency-selective control table of docs/vehicle.md (the reference quarter car, passive valves
against a frequency-selective controller on a juddering road, a body-mode road and a random road).

    python docs/make_control_table.py

Prints the table in Markdown. Every road is synthetic (sine waves, ISO 8608 random-phase synthesis, seeded).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import airspring as asp
from airspring.physics.control import FrequencySelective

ROOT = Path(__file__).resolve().parents[1]
CAR = ROOT / "examples" / "quarter_car.toml"
SPEED = 60 / 3.6  # [m/s]
OFF, ON = 4e-6, 20e-6  # the reference valve, and the area that damps the wheel hop [m^2]
CONTROL = FrequencySelective(valve=0, on_area=ON, off_area=OFF, time_constant=0.01, band=(12.0, 25.0), threshold=0.02)


def roads() -> dict:
    """The roads by label: a 0.3 mm sine at the wheel-hop frequency, a 10 mm sine at the body mode, ISO 8608 B."""
    return {
        "sine 0.3 mm, 18 Hz (wheel hop)": asp.sine(SPEED / 18.0, 0.3e-3, 100.0),
        "sine 10 mm, 1 Hz (body mode)": asp.sine(SPEED / 1.0, 10e-3, 200.0),
        "ISO 8608 B, 200 m, seed 3": asp.iso8608("B", 200.0, seed=3),
    }


def cars(car) -> dict:
    """The passive cars (the valve at the off and at the on area) and the controlled one, by label."""

    def area(a):
        return car.replace(lfd=car.lfd.replace(valves=(car.lfd.valves[0].with_area(a),)))

    return {
        "passive 4 mm²": area(OFF),
        "passive 20 mm²": area(ON),
        "frequency_selective 4 / 20 mm², 12–25 Hz, 0.02 m/s": car.replace(lfd=car.lfd.replace(controls=(CONTROL,))),
    }


def main() -> None:
    car = asp.load_quarter_car(CAR)
    print("| road | valve | a_rms [m/s²] | a_wk [m/s²] | wheel load rms | on [%] | steps | time [s] |")
    print("|------|-------|-------------:|------------:|---------------:|-------:|------:|---------:|")
    for rname, road in roads().items():
        for cname, c in cars(car).items():
            t0 = time.perf_counter()
            r = asp.ride(c, road, speed=SPEED)
            dt = time.perf_counter() - t0
            s = r.summary()
            on = f"{100 * np.mean(r.valve_command[:, 0] == ON):.0f}" if r.valve_command is not None else ""
            print(
                f"| {rname} | {cname} | {s['body_accel_rms_m_s2']:.3g} | {s['body_accel_wk_rms_m_s2']:.3g} | "
                f"{s['wheel_load_ratio_rms']:.3g} | {on} | {s['steps']} | {dt:.2f} |"
            )


if __name__ == "__main__":
    main()
