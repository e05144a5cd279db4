"""
Figure 6a: dynamic stiffness and dissipated energy over frequency, per amplitude
================================================================================

The sweep of the README's first command (``airspring sweep examples/lfd_2chamber.toml -a 1 -a 2 -a 3
...``) on a coarser grid: c_dyn and W_d of the periodic steady state over 0.01-100 Hz at 1, 2 and
3 mm. The stiffness rises from the static :math:`c_0` to the closed-valve :math:`c_\\infty`
around the tuning frequency, where the dissipated energy peaks. The model is the bundled example.
"""

from pathlib import Path

import numpy as np

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
model = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")

frequencies = np.logspace(-2, 2, 17)  # [Hz]; the paper's figure has 41
result = asp.sweep(model, [1e-3, 2e-3, 3e-3], frequencies, workers=1, progress=False)
table = result.table
print(f"{int(table['converged'].sum())} of {len(table)} points converged, {int(table['valid'].sum())} valid")
print(f"c0 = {asp.c0(model) * 1e-3:.1f} N/mm, c_inf = {asp.c_inf(model) * 1e-3:.1f} N/mm")

# %%
fig = result.plot(title="reference LFD: c_dyn and W_d per amplitude (periodic steady state)")
