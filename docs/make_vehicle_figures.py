"""Remake the figures and numbers of docs/vehicle.md (micro juddering, the conventional suspension,
the design search).

    python docs/make_vehicle_figures.py [--quick] [--full-car]

Writes docs/img/vehicle_*.png, docs/img/vehicle_numbers.json and the design the search finds,
examples/quarter_car_optimized.toml. Every road is synthetic (ISO 8608 random-phase synthesis,
seeded). ``--quick`` runs a smaller search (12 designs) for a check of the script; ``--full-car`` only
the full car's wheel-load map per corner against the quarter car of that corner.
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
LFD = ROOT / "examples" / "quarter_car.toml"
CONVENTIONAL = ROOT / "examples" / "quarter_car_conventional.toml"
AMPS_MM = (0.1, 0.3, 1.0)
FREQS = np.unique(np.concatenate((np.geomspace(0.5, 30.0, 25), np.geomspace(11.0, 24.0, 25))))
SPEED_KMH = 60.0
from airspring.vehicle.optimize import JUDDER_RESIDUAL_TOL  # noqa: E402

VARY = ("valve[0].area=0.5mm^2:16mm^2", "chamber[lower].volume=0.75L:3L")


def _figure(ncols=1, width=7.0, height=4.6):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height))
    FigureCanvasAgg(fig)
    return fig, np.atleast_1d(fig.subplots(1, ncols))


def _curves(ax, table, key, style="-", label="", colors=None):
    for k, (a, g) in enumerate(table.groupby("road_amplitude_mm", sort=False)):
        color = (colors or [f"C{i}" for i in range(10)])[k]
        ax.loglog(g["frequency_hz"], g[key], style, color=color, label=f"{label}road {a:g} mm")
        bad = ~g["converged"].astype(bool)
        if bad.any():
            ax.loglog(g["frequency_hz"][bad], g[key][bad], "o", mfc="none", color=color)


def micro_judder(car, numbers, freqs=FREQS, amps_mm=AMPS_MM, workers=2):
    """The micro-juddering map: body gain and wheel-load ratio over frequency per road amplitude, and the
    1 mm road swept down through the wheel hop -> (response table, Figure); records its numbers."""
    from airspring.vehicle import response

    t = response(car, [a * 1e-3 for a in amps_mm], freqs, workers=workers, progress=False).table
    # the same 1 mm road swept down through the wheel hop: where the resonance has two stable states
    down = response(
        car, [1e-3], freqs[(freqs > 15) & (freqs < 21)], workers=workers, progress=False, direction="down"
    ).table
    fig, (ax1, ax2) = _figure(2, 6.0)
    _curves(ax1, t, "body_gain")
    _curves(ax2, t, "wheel_load_ratio")
    ax2.loglog(
        down["frequency_hz"],
        down["wheel_load_ratio"],
        "v--",
        ms=3,
        color=f"C{list(amps_mm).index(1.0)}",
        label="road 1 mm, swept down",
    )
    ax1.set_ylabel("body / road (first harmonic)")
    ax2.set_ylabel("dynamic wheel load / static wheel load")
    for ax in (ax1, ax2):
        ax.set_xlabel("frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        "reference LFD on the reference quarter car: harmonic road (periodic steady state; "
        "open markers: not converged)",
        fontsize=10,
    )
    fig.tight_layout()
    numbers["lfd_response"] = _peaks(t)
    up = t[t["road_amplitude_mm"] == 1.0].set_index("frequency_hz")["wheel_load_ratio"]
    dn = down.set_index("frequency_hz")
    two = [f for f in dn.index if abs(dn.loc[f, "wheel_load_ratio"] / up[f] - 1) > 0.01]
    numbers["hysteresis_1mm"] = {
        "frequencies_with_two_states_hz": [float(f) for f in two],
        "up": [float(up[f]) for f in two],
        "down": [float(dn.loc[f, "wheel_load_ratio"]) for f in two],
        "floquet_max_up": float(t.loc[t["road_amplitude_mm"] == 1.0, "floquet_multiplier"].max()),
        "floquet_max_down": float(dn["floquet_multiplier"].max()),
        "converged_down": f"{int(dn['converged'].sum())}/{len(dn)}",
    }
    return t, fig


def _peaks(t) -> dict:
    out = {}
    for a, g in t.groupby("road_amplitude_mm", sort=False):
        ok = g["converged"] | (g["residual"] <= JUDDER_RESIDUAL_TOL)  # as the design search counts them
        hop = g[(g["frequency_hz"] >= 5) & ok]
        body = g[(g["frequency_hz"] < 5) & ok]
        k, b = hop["wheel_load_ratio"].idxmax(), body["body_gain"].idxmax()
        out[f"{a:g} mm"] = {
            "wheel_hop_hz": float(hop.loc[k, "frequency_hz"]),
            "wheel_load_ratio_peak": float(hop.loc[k, "wheel_load_ratio"]),
            "wheel_load_ratio_peak_per_mm": float(hop.loc[k, "wheel_load_ratio"] / a),
            "body_hz": float(body.loc[b, "frequency_hz"]),
            "body_gain_peak": float(body.loc[b, "body_gain"]),
            "converged": f"{int(g['converged'].sum())}/{len(g)}",
            "residual_max": float(g["residual"].max()),
            "usable": f"{int(ok.sum())}/{len(g)}",
        }
    return out


def conventional(lfd_table, numbers, freqs=FREQS, amps_mm=AMPS_MM, workers=2):
    """The wheel-load ratio of the LFD against air spring + damper at the same body frequency -> (table, Figure)."""
    from airspring.vehicle import load_quarter_car, response

    car = load_quarter_car(CONVENTIONAL)
    t = response(car, [a * 1e-3 for a in amps_mm], freqs, workers=workers, progress=False).table
    fig, (ax,) = _figure(1, 7.5, 5.0)
    _curves(ax, lfd_table, "wheel_load_ratio", "-", "LFD, ")
    _curves(ax, t, "wheel_load_ratio", "--", "air spring + damper, ")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("dynamic wheel load / static wheel load")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(
        "wheel-load ratio: LFD (solid) and a conventional suspension at the same body frequency (dashed)", fontsize=9
    )
    fig.tight_layout()
    numbers["conventional_response"] = _peaks(t)
    return t, fig


def search(numbers, road, quick, path=None, workers=2):
    """The design search (NSGA-II) on ``road``; its conflict diagram saved to ``path`` -> OptimizationResult."""
    from airspring.io.quantities import load_toml
    from airspring.vehicle.design import parse_vary
    from airspring.vehicle.optimize import optimize

    base = load_toml(LFD)
    variables = [parse_vary(v, base) for v in VARY]
    pop, gen = (4, 3) if quick else (12, 5)
    t0 = time.perf_counter()
    r = optimize(
        base, variables, road, SPEED_KMH / 3.6, population=pop, generations=gen, workers=workers, progress=False, seed=1
    )
    numbers["search"] = {
        **r.summary(),
        "wall_s": time.perf_counter() - t0,
        "vary": list(VARY),
        "road": "ISO 8608 class B, 150 m, seed 1 (synthetic)",
        "speed_km_h": SPEED_KMH,
    }
    r.plot(
        path,
        title=f"reference quarter car: {len(r.evaluations)} designs (NSGA-II), "
        f"class B road at {SPEED_KMH:g} km/h (synthetic)",
    )
    return r


def cured(r, lfd_table, numbers, road, freqs=FREQS, amps=(0.1, 0.3, 1.0), workers=2):
    """The reference against the knee design: wheel-load ratio at small amplitudes; comfort -> Figure
    (None when the search found no Pareto set)."""
    from airspring.vehicle import load_quarter_car, response, ride
    from airspring.vehicle.config import build_quarter_car

    chosen = r.chosen()
    if not chosen:
        return None
    pick = "knee"
    fig, (ax,) = _figure(1, 7.5, 5.0)
    ref = lfd_table[lfd_table["road_amplitude_mm"].isin(amps)]
    _curves(ax, ref, "wheel_load_ratio", "-", "reference, ")
    car = build_quarter_car(r.config(chosen[pick]), pick)
    t = response(car, [a * 1e-3 for a in amps], freqs, workers=workers, progress=False).table
    _curves(ax, t, "wheel_load_ratio", "--", f"{pick} design, ")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("dynamic wheel load / static wheel load")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title(f"the design the search finds ({pick}, dashed) against the reference LFD (solid)", fontsize=9)
    fig.tight_layout()
    rides = {}
    for name, c in (
        ("reference", load_quarter_car(LFD)),
        (pick, car),
        ("conventional", load_quarter_car(CONVENTIONAL)),
    ):
        s = ride(c, road, SPEED_KMH / 3.6).summary()
        rides[name] = {
            k: s[k]
            for k in (
                "body_accel_rms_m_s2",
                "body_accel_wk_rms_m_s2",
                "wheel_load_ratio_rms",
                "stroke_rms_mm",
                "lift_off_fraction",
            )
        }
    numbers["cured"] = {
        "design": pick,
        "values": {v.column: chosen[pick][v.column] for v in r.variables},
        "response": _peaks(t),
        "rides": rides,
    }
    return fig


FULL_CAR = ROOT / "examples" / "full_car.toml"
FULL_AMPS_MM = (0.3, 1.0)
#: 0.5-30 Hz, denser through the wheel hops (16-22 Hz: 1 % apart, the peaks are sharp at 0.3 mm)
FULL_FREQS = np.unique(
    np.concatenate((np.geomspace(0.5, 30.0, 25), np.geomspace(11.0, 24.0, 13), np.geomspace(16.0, 22.0, 33)))
)
#: the body modes' band and the wheel hops' band of the peaks in the table [Hz]
BODY_BAND, HOP_BAND = (0.5, 8.0), (8.0, 30.0)


def _corner_quarter_cars(car):
    """The quarter car of each axle's corner: its LFD, wheel and tire under the corner's static body load."""
    from airspring.vehicle.car import QuarterCar

    out = {}
    for where, axle, load in (("front", car.front, car.corner_loads[0]), ("rear", car.rear, car.corner_loads[1])):
        out[where] = QuarterCar(
            axle.lfd,
            body_mass=load / car.gravity,
            wheel_mass=axle.wheel_mass,
            tire_stiffness=axle.tire_stiffness,
            tire_damping=axle.tire_damping,
            gravity=car.gravity,
        )
    return out


def _peak(f, y, lo, hi):
    """The largest wheel-load ratio ``y`` over ``f`` in [lo, hi] Hz and its frequency."""
    band = (f >= lo) & (f <= hi)
    k = int(np.argmax(np.where(band, y, -np.inf)))
    return {"wheel_load_ratio": float(y[k]), "frequency_hz": float(f[k])}


def full_car_judder(numbers):
    """Each corner's wheel-load map of the full car (both tracks alike, and opposite) against its quarter car."""
    from airspring.vehicle import response
    from airspring.vehicle.config import load_full_car
    from airspring.vehicle.full_response import full_response

    car = load_full_car(FULL_CAR)
    speed = SPEED_KMH / 3.6
    amps = [a * 1e-3 for a in FULL_AMPS_MM]
    full = {
        tr: full_response(car, amps, FULL_FREQS, speed=speed, tracks=tr, workers=2).table
        for tr in ("parallel", "opposite")
    }
    quarter = {
        w: response(qc, amps, FULL_FREQS, workers=2, progress=False).table
        for w, qc in _corner_quarter_cars(car).items()
    }
    fig, axes = _figure(2, 6.0)
    out = {"speed_km_h": SPEED_KMH, "converged": {}, "peaks": {}}
    for ax, (where, corner) in zip(axes, (("front", "fl"), ("rear", "rl"))):
        for k, a in enumerate(FULL_AMPS_MM):
            q = quarter[where][quarter[where]["road_amplitude_mm"] == a]
            ax.loglog(q["frequency_hz"], q["wheel_load_ratio"], "-", color=f"C{k}", label=f"quarter car, {a:g} mm")
            rows = {"quarter car": q.rename(columns={"wheel_load_ratio": "y"})}
            for tr, style in (("parallel", "--"), ("opposite", ":")):
                t = full[tr][full[tr]["road_amplitude_mm"] == a]
                ax.loglog(
                    t["frequency_hz"],
                    t[f"wheel_load_ratio_{corner}"],
                    style,
                    color=f"C{k}",
                    label=f"full car {corner}, {tr}, {a:g} mm",
                )
                rows[f"full car, {tr}"] = t.rename(columns={f"wheel_load_ratio_{corner}": "y"})
            for name, t in rows.items():
                f, y = t["frequency_hz"].to_numpy(), t["y"].to_numpy()
                out["peaks"][f"{where} {a:g} mm, {name}"] = {
                    "body_mode": _peak(f, y, *BODY_BAND),
                    "wheel_hop": _peak(f, y, *HOP_BAND),
                }
                out["converged"][f"{where} {a:g} mm, {name}"] = f"{int(t['converged'].sum())}/{len(t)}"
        ax.set_title(f"{where} corner ({corner})", fontsize=10)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("dynamic wheel load / static (first harmonic)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"full car at {SPEED_KMH:g} km/h against the quarter car of each corner", fontsize=10)
    fig.tight_layout()
    fig.savefig(IMG / "vehicle_full_car_judder.png", dpi=110)
    numbers["full_car_judder"] = out
    return out


def _markdown(out) -> str:
    lines = [
        f"| corner, road | model | {BODY_BAND[0]:g}-{BODY_BAND[1]:g} Hz: ratio @ Hz | "
        f"{HOP_BAND[0]:g}-{HOP_BAND[1]:g} Hz: ratio @ Hz | converged |",
        "|---|---|---|---|---|",
    ]
    for key, p in out["peaks"].items():
        where, model = key.split(", ", 1)
        b, w = p["body_mode"], p["wheel_hop"]
        lines.append(
            f"| {where} | {model} | {b['wheel_load_ratio']:.3f} @ {b['frequency_hz']:.2f} | "
            f"{w['wheel_load_ratio']:.3f} @ {w['frequency_hz']:.1f} | {out['converged'][key]} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument(
        "--full-car",
        action="store_true",
        help="only the full car's wheel-load maps against its corners' quarter cars "
        "(docs/img/vehicle_full_car_judder.png, vehicle_full_car_numbers.json)",
    )
    args = ap.parse_args(argv)
    if args.full_car:
        from airspring.cli.support import dumps

        IMG.mkdir(parents=True, exist_ok=True)
        numbers = {}
        t0 = time.perf_counter()
        full_car_judder(numbers)
        (IMG / "vehicle_full_car_numbers.json").write_text(dumps(numbers) + "\n")
        print(_markdown(numbers["full_car_judder"]))
        print(f"full car: {time.perf_counter() - t0:.1f} s", flush=True)
        return 0
    from airspring.vehicle import load_quarter_car
    from airspring.vehicle.road import iso8608

    IMG.mkdir(parents=True, exist_ok=True)
    numbers = {}
    road = iso8608("B", 150.0, seed=1)
    t0 = time.perf_counter()
    lfd_table, fig = micro_judder(load_quarter_car(LFD), numbers)
    fig.savefig(IMG / "vehicle_micro_judder.png", dpi=110)
    print(f"micro juddering: {time.perf_counter() - t0:.1f} s", flush=True)
    _, fig = conventional(lfd_table, numbers)
    fig.savefig(IMG / "vehicle_lfd_vs_conventional.png", dpi=110)
    print(f"conventional: {time.perf_counter() - t0:.1f} s", flush=True)
    r = search(numbers, road, args.quick, IMG / "vehicle_pareto.png")
    print(f"search: {time.perf_counter() - t0:.1f} s", flush=True)
    fig = cured(r, lfd_table, numbers, road)
    if fig is not None:
        (ROOT / "examples" / "quarter_car_optimized.toml").write_text(r.to_toml(r.chosen()["knee"]))
        fig.savefig(IMG / "vehicle_cured.png", dpi=110)
    print(f"cured: {time.perf_counter() - t0:.1f} s", flush=True)
    from airspring.cli.support import dumps

    (IMG / "vehicle_numbers.json").write_text(dumps(numbers) + "\n")
    print(json.dumps(numbers["search"]["chosen"], indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
