"""
The LFD against a conventional suspension
=========================================

The wheel-load ratio of the reference LFD (solid) against a conventional suspension at the same
body frequency (dashed): a single-chamber air spring with the LFD's area and volume and a linear
damper (``examples/quarter_car_conventional.toml``). The conventional suspension is linear, one
curve per mm of road at every amplitude; the LFD's valve is closed at the wheel hop at these
amplitudes and lets the wheel load fluctuate more. Harmonic roads, no measured data; the vehicle
page's figure (``docs/make_vehicle_figures.py``) on a coarser grid.
"""

import sys
from pathlib import Path

import numpy as np

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
sys.path.insert(0, str(ROOT / "docs"))
import make_vehicle_figures as figures  # noqa: E402

frequencies = np.unique(np.concatenate((np.geomspace(0.5, 30.0, 9), np.geomspace(10.0, 22.0, 6))))  # [Hz]
amplitudes_mm = (0.3, 1.0)
lfd = asp.response(
    asp.load_quarter_car(ROOT / "examples" / "quarter_car.toml"),
    [a * 1e-3 for a in amplitudes_mm],
    frequencies,
    workers=1,
    progress=False,
).table
numbers = {}
conventional, fig = figures.conventional(lfd, numbers, freqs=frequencies, amps_mm=amplitudes_mm, workers=1)
print(
    f"converged: LFD {int(lfd['converged'].sum())}/{len(lfd)}, "
    f"conventional {int(conventional['converged'].sum())}/{len(conventional)}"
)
for amplitude, peak in numbers["conventional_response"].items():
    print(
        f"conventional, road {amplitude}: wheel-load ratio {peak['wheel_load_ratio_peak_per_mm']:.3f} per mm "
        f"at {peak['wheel_hop_hz']:.1f} Hz"
    )
