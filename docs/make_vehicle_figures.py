"""Remake the figures and numbers of docs/vehicle.md (micro juddering, the conventional suspension,
the design search).

    python docs/make_vehicle_figures.py [--quick]

Writes docs/img/vehicle_*.png, docs/img/vehicle_numbers.json and the design the search finds,
examples/quarter_car_optimized.toml. Every road is synthetic (ISO 8608 random-phase synthesis,
seeded). ``--quick`` runs a smaller search (12 designs) for a check of the script.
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
    down = response(car, [1e-3], freqs[(freqs > 15) & (freqs < 21)], workers=workers, progress=False,
                    direction="down").table
    fig, (ax1, ax2) = _figure(2, 6.0)
    _curves(ax1, t, "body_gain")
    _curves(ax2, t, "wheel_load_ratio")
    ax2.loglog(down["frequency_hz"], down["wheel_load_ratio"], "v--", ms=3, color=f"C{list(amps_mm).index(1.0)}",
               label="road 1 mm, swept down")
    ax1.set_ylabel("body / road (first harmonic)")
    ax2.set_ylabel("dynamic wheel load / static wheel load")
    for ax in (ax1, ax2):
        ax.set_xlabel("frequency [Hz]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("reference LFD on the reference quarter car: harmonic road (periodic steady state; "
                 "open markers: not converged)", fontsize=10)
    fig.tight_layout()
    numbers["lfd_response"] = _peaks(t)
    up = t[t["road_amplitude_mm"] == 1.0].set_index("frequency_hz")["wheel_load_ratio"]
    dn = down.set_index("frequency_hz")
    two = [f for f in dn.index if abs(dn.loc[f, "wheel_load_ratio"] / up[f] - 1) > 0.01]
    numbers["hysteresis_1mm"] = {
        "frequencies_with_two_states_hz": [float(f) for f in two],
        "up": [float(up[f]) for f in two], "down": [float(dn.loc[f, "wheel_load_ratio"]) for f in two],
        "floquet_max_up": float(t.loc[t["road_amplitude_mm"] == 1.0, "floquet_multiplier"].max()),
        "floquet_max_down": float(dn["floquet_multiplier"].max()),
        "converged_down": f"{int(dn['converged'].sum())}/{len(dn)}"}
    return t, fig


def _peaks(t) -> dict:
    out = {}
    for a, g in t.groupby("road_amplitude_mm", sort=False):
        ok = g["converged"] | (g["residual"] <= JUDDER_RESIDUAL_TOL)    # as the design search counts them
        hop = g[(g["frequency_hz"] >= 5) & ok]
        body = g[(g["frequency_hz"] < 5) & ok]
        k, b = hop["wheel_load_ratio"].idxmax(), body["body_gain"].idxmax()
        out[f"{a:g} mm"] = {"wheel_hop_hz": float(hop.loc[k, "frequency_hz"]),
                            "wheel_load_ratio_peak": float(hop.loc[k, "wheel_load_ratio"]),
                            "wheel_load_ratio_peak_per_mm": float(hop.loc[k, "wheel_load_ratio"] / a),
                            "body_hz": float(body.loc[b, "frequency_hz"]), "body_gain_peak": float(body.loc[b, "body_gain"]),
                            "converged": f"{int(g['converged'].sum())}/{len(g)}",
                            "residual_max": float(g["residual"].max()),
                            "usable": f"{int(ok.sum())}/{len(g)}"}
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
    ax.set_title("wheel-load ratio: LFD (solid) and a conventional suspension at the same body frequency "
                 "(dashed)", fontsize=9)
    fig.tight_layout()
    numbers["conventional_response"] = _peaks(t)
    return t, fig


def search(numbers, road, quick, path=None, workers=2):
    """The design search (NSGA-II) on ``road``; its conflict diagram saved to ``path`` -> OptimizationResult."""
    from airspring.vehicle.design import parse_vary
    from airspring.io.quantities import load_toml
    from airspring.vehicle.optimize import optimize
    base = load_toml(LFD)
    variables = [parse_vary(v, base) for v in VARY]
    pop, gen = (4, 3) if quick else (12, 5)
    t0 = time.perf_counter()
    r = optimize(base, variables, road, SPEED_KMH / 3.6, population=pop, generations=gen, workers=workers,
                 progress=False, seed=1)
    numbers["search"] = {**r.summary(), "wall_s": time.perf_counter() - t0, "vary": list(VARY),
                         "road": "ISO 8608 class B, 150 m, seed 1 (synthetic)", "speed_km_h": SPEED_KMH}
    r.plot(path, title=f"reference quarter car: {len(r.evaluations)} designs (NSGA-II), "
                                               f"class B road at {SPEED_KMH:g} km/h (synthetic)")
    return r


def cured(r, lfd_table, numbers, road, freqs=FREQS, amps=(0.1, 0.3, 1.0), workers=2):
    """The reference against the knee design: wheel-load ratio at small amplitudes; comfort -> Figure
    (None when the search found no Pareto set)."""
    from airspring.vehicle.config import build_quarter_car
    from airspring.vehicle import load_quarter_car, response, ride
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
    for name, c in (("reference", load_quarter_car(LFD)), (pick, car), ("conventional", load_quarter_car(CONVENTIONAL))):
        s = ride(c, road, SPEED_KMH / 3.6).summary()
        rides[name] = {k: s[k] for k in ("body_accel_rms_m_s2", "body_accel_wk_rms_m_s2", "wheel_load_ratio_rms",
                                         "stroke_rms_mm", "lift_off_fraction")}
    numbers["cured"] = {"design": pick, "values": {v.column: chosen[pick][v.column] for v in r.variables},
                        "response": _peaks(t), "rides": rides}
    return fig


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    from airspring.vehicle.road import iso8608
    from airspring.vehicle import load_quarter_car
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
