"""
The micro-juddering map of the quarter car
==========================================

The reference LFD on the reference quarter car (``examples/quarter_car.toml``) driven by a harmonic
road: the body's gain and the dynamic wheel load over frequency, per road amplitude, each point a
periodic steady state of the whole car. The turbulent orifice's tuning frequency moves up as the
amplitude falls (eq. (22)); at 0.3-1 mm of road the valve is closed at the wheel hop near 18 Hz, the
LFD is the stiff closed-valve spring and adds no damping there: the wheel load fluctuates far more
per mm of road than with a conventional damper (next example), the micro juddering of the paper's
section 5. At 1 mm the wheel hop is nonlinear; swept down (dashed) it shows a second periodic
state. The road is a sine, no measured data. This is ``docs/make_vehicle_figures.py`` (the vehicle
page's figures) on a coarser grid; ``airspring vehicle response`` computes the same.
"""

import sys
from pathlib import Path

import numpy as np

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
sys.path.insert(0, str(ROOT / "docs"))
import make_vehicle_figures as figures  # noqa: E402

car = asp.load_quarter_car(ROOT / "examples" / "quarter_car.toml")
frequencies = np.unique(np.concatenate((np.geomspace(0.5, 30.0, 9), np.geomspace(12.0, 22.0, 5))))  # [Hz]
numbers = {}
table, fig = figures.micro_judder(car, numbers, freqs=frequencies, amps_mm=(0.3, 1.0), workers=1)
print(f"{int(table['converged'].sum())} of {len(table)} periodic states converged")
for amplitude, peak in numbers["lfd_response"].items():
    print(
        f"road {amplitude}: wheel hop at {peak['wheel_hop_hz']:.1f} Hz, "
        f"wheel-load ratio {peak['wheel_load_ratio_peak']:.3f} ({peak['wheel_load_ratio_peak_per_mm']:.3f} per mm)"
    )
