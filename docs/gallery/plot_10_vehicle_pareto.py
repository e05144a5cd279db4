"""
The design search: comfort against micro juddering
===================================================

The paper's Figure 1, the conflict of the design: NSGA-II (pymoo) over the orifice valve area and
the lower chamber's volume of the reference quarter car, each design judged by its comfort on a
ride (ISO 2631-1 W_k weighted body acceleration) and by its micro juddering (the largest
wheel-load ratio on a 0.3 mm harmonic road). The road is **synthetic**: an ISO 8608 class B
profile of random phase (seeded), not a measured road. ``airspring vehicle optimize`` runs the
same; this is the vehicle page's search (``docs/make_vehicle_figures.py``) in its quick form, a
few designs only, so its front is coarse.
"""

import sys
from pathlib import Path

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
sys.path.insert(0, str(ROOT / "docs"))
import make_vehicle_figures as figures  # noqa: E402

road = asp.iso8608("B", 150.0, seed=1)  # synthetic class B road, 150 m
numbers = {}
result = figures.search(numbers, road, quick=True, workers=1)
print({k: numbers["search"][k] for k in ("designs_evaluated", "valid", "pareto_designs")})
print(result.pareto)

# %%
fig = result.plot(
    title=f"reference quarter car: {len(result.evaluations)} designs (NSGA-II), SYNTHETIC class B road at 60 km/h"
)

# %%
# The cured design
# ----------------
# The knee of the front against the reference LFD: the wheel-load ratio on small harmonic roads,
# and the ride on the same synthetic road (``numbers["cured"]["rides"]``).
import numpy as np  # noqa: E402

frequencies = np.unique(np.concatenate((np.geomspace(0.5, 30.0, 7), np.geomspace(12.0, 22.0, 4))))  # [Hz]
amplitudes_mm = (0.3, 1.0)
reference = asp.response(
    asp.load_quarter_car(ROOT / "examples" / "quarter_car.toml"),
    [a * 1e-3 for a in amplitudes_mm],
    frequencies,
    workers=1,
    progress=False,
).table
cured = figures.cured(result, reference, numbers, road, freqs=frequencies, amps=amplitudes_mm, workers=1)
if cured is not None:
    for name, ride in numbers["cured"]["rides"].items():
        print(
            f"{name}: W_k rms {ride['body_accel_wk_rms_m_s2']:.3f} m/s^2, "
            f"wheel-load ratio rms {ride['wheel_load_ratio_rms']:.3f}"
        )
