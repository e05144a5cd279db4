"""
Figure 6b: the sweep over valve area
====================================

The same LFD at one amplitude (1 mm) for several orifice valve areas: a larger valve moves the
tuning frequency up (eq. (22): :math:`f_0 \\propto A_b`), the peak of W_d with it. The model is the
bundled example (``examples/lfd_2chamber.toml``, 4 mm^2) with its valve area changed.
"""

from pathlib import Path

import numpy as np

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
model = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")

areas = [1e-6, 4e-6, 16e-6]  # [m^2]: 1, 4 and 16 mm^2
frequencies = np.logspace(-2, 2, 17)  # [Hz]
result = asp.valve_area_sweep(model, areas, 1e-3, frequencies, workers=1, progress=False)
print(f"{int(result.table['converged'].sum())} of {len(result.table)} points converged")

# %%
fig = result.plot(title="reference LFD at 1 mm: one curve per orifice valve area")
