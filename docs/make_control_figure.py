"""Remake the controlled valve's Pareto figure of docs/vehicle.md: comfort against road holding of the reference
quarter car, the passive valve (its area varied) against an on/off skyhook (its on and off areas and its time
constant varied), on one road.

    python docs/make_control_figure.py [--quick]

Writes docs/img/vehicle_control_pareto.png and docs/img/vehicle_control_pareto.json (every evaluated design, the
two fronts, the time it took). The road is synthetic: ISO 8608 class B by random-phase synthesis (seeded), driven
at 60 km/h; both families ride the same road from the same static equilibrium (``airspring.vehicle.ride``).
``--quick`` evaluates a coarser grid (a check of the script).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"
CAR = ROOT / "examples" / "quarter_car.toml"
SPEED_KMH = 60.0
ROAD = {"road_class": "B", "length": 200.0, "seed": 3}
COMFORT, HOLDING = "body_accel_wk_rms_m_s2", "wheel_load_ratio_rms"

__all__ = ["evaluate", "pareto", "main"]


def evaluate(car, road, passive_mm2, on_mm2, off_mm2, taus_ms):
    """Ride the passive car per valve area and the skyhook car per (on, off, time constant) with on < off -> two
    lists of dicts (the areas [mm^2], the time constant [ms], the comfort and road-holding figures, whether the
    ride is valid: finite, its energy balance closed)."""
    import airspring as asp

    speed = SPEED_KMH / 3.6
    valve = car.lfd.valves[0]

    def run(lfd):
        s = asp.ride(car.replace(lfd=lfd), road, speed).summary()
        ok = bool(np.isfinite(s[COMFORT]) and abs(s["energy_residual_rel"]) < 1e-3)  # the balance closes
        return {COMFORT: s[COMFORT], HOLDING: s[HOLDING], "valid": ok, "seconds": s["seconds"]}

    passive = [{"area_mm2": a, **run(car.lfd.replace(valves=(valve.with_area(a * 1e-6),)))} for a in passive_mm2]
    controlled = []
    for tau in taus_ms:
        for on in on_mm2:
            for off in (off for off in off_mm2 if on < off):
                ctl = asp.Skyhook(valve=0, on_area=on * 1e-6, off_area=off * 1e-6, time_constant=tau * 1e-3)
                design = {"on_area_mm2": on, "off_area_mm2": off, "time_constant_ms": tau}
                controlled.append({**design, **run(car.lfd.replace(controls=(ctl,)))})
    return passive, controlled


def pareto(points) -> list:
    """The valid points no other valid point beats in both comfort and road holding (both smaller is better),
    sorted by comfort."""
    ok = [p for p in points if p["valid"]]

    def beats(q, p):
        a, b = (q[COMFORT], q[HOLDING]), (p[COMFORT], p[HOLDING])
        return a[0] <= b[0] and a[1] <= b[1] and a != b

    return sorted((p for p in ok if not any(beats(q, p) for q in ok)), key=lambda p: p[COMFORT])


def gap(passive_front, point) -> float | None:
    """Road holding of ``point`` over that of the passive front at the same comfort (interpolated linearly in
    log comfort between the front's points), less 1 [-]: > 0 where the passive front holds the road better;
    None outside the passive front's comfort range."""
    x = np.log([p[COMFORT] for p in passive_front])
    y = [p[HOLDING] for p in passive_front]
    c = np.log(point[COMFORT])
    if not x[0] <= c <= x[-1]:
        return None
    return float(point[HOLDING] / np.interp(c, x, y) - 1.0)


def _plot(passive, controlled, path):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 5.0))
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, 2)
    families = (
        (passive, pareto(passive), ("C0", "o"), "passive valve (area)"),
        (controlled, pareto(controlled), ("C3", "s"), "on/off skyhook (on area, off area, τ varied)"),
    )
    for ax in axes:
        for pts, front, (color, marker), label in families:
            ax.plot([p[COMFORT] for p in pts], [p[HOLDING] for p in pts], marker, color=color, alpha=0.3, ms=4)
            ax.plot([p[COMFORT] for p in front], [p[HOLDING] for p in front], marker + "-", color=color, label=label)
        ax.set_xscale("log")
        ax.set_xlabel("comfort: W_k weighted rms body acceleration [m/s²]")
        ax.set_ylabel("road holding: wheel-load ratio rms [-]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    zoom = axes[1]
    zoom.set_xlim(0.28, 0.9)
    zoom.set_ylim(0.065, 0.16)
    for p in passive:
        axes[0].annotate(f"{p['area_mm2']:g}", (p[COMFORT], p[HOLDING]), fontsize=6, color="C0", xytext=(3, 2),
                         textcoords="offset points")  # fmt: skip
        if 0.28 < p[COMFORT] < 0.9:
            zoom.annotate(f"{p['area_mm2']:g} mm²", (p[COMFORT], p[HOLDING]), fontsize=7, color="C0",
                          xytext=(3, 3), textcoords="offset points")  # fmt: skip
    for p in pareto(controlled):
        text = f"{p['on_area_mm2']:g}/{p['off_area_mm2']:g} mm², {p['time_constant_ms']:g} ms"
        zoom.annotate(text, (p[COMFORT], p[HOLDING]), fontsize=6, color="C3", xytext=(3, -8),
                      textcoords="offset points")  # fmt: skip
    axes[0].set_title("every design evaluated (passive areas in mm²)", fontsize=9)
    zoom.set_title("the fronts (skyhook: on / off area, τ)", fontsize=9)
    fig.suptitle(
        f"reference quarter car, synthetic ISO 8608 class {ROAD['road_class']} road ({ROAD['length']:g} m, "
        f"seed {ROAD['seed']}) at {SPEED_KMH:g} km/h: Pareto fronts (lines) of comfort against road holding",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a coarser grid (a check of the script)")
    args = ap.parse_args(argv)
    import airspring as asp

    if args.quick:
        passive_mm2, on_mm2, off_mm2, taus_ms = (1.0, 4.0, 16.0, 40.0), (1.5, 4.0), (16.0, 40.0), (10.0,)
    else:
        passive_mm2 = tuple(float(a) for a in np.round(np.geomspace(0.5, 128.0, 17), 2))
        on_mm2, off_mm2, taus_ms = (0.5, 1.5, 4.0, 8.0, 16.0), (8.0, 16.0, 40.0, 80.0, 128.0), (10.0, 30.0)
    car = asp.load_quarter_car(CAR)
    road = asp.iso8608(ROAD["road_class"], ROAD["length"], seed=ROAD["seed"])
    evaluate(car, road, passive_mm2[:1], (), (), ())  # the kernels compiled (or loaded) before the clock starts
    t0 = time.perf_counter()
    passive, controlled = evaluate(car, road, passive_mm2, on_mm2, off_mm2, taus_ms)
    seconds = time.perf_counter() - t0
    IMG.mkdir(parents=True, exist_ok=True)
    _plot(passive, controlled, IMG / "vehicle_control_pareto.png")
    numbers = {
        "road": {**ROAD, "synthetic": "ISO 8608 random-phase synthesis"},
        "speed_km_h": SPEED_KMH,
        "evaluations": len(passive) + len(controlled),
        "seconds": round(seconds, 1),
        "passive": passive,
        "skyhook": controlled,
        "passive_front": pareto(passive),
        "skyhook_front": [{**p, "gap_to_passive": gap(pareto(passive), p)} for p in pareto(controlled)],
    }
    (IMG / "vehicle_control_pareto.json").write_text(json.dumps(numbers, indent=1) + "\n")
    print(
        f"{numbers['evaluations']} rides in {seconds:.0f} s; wrote {IMG / 'vehicle_control_pareto.png'}",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
