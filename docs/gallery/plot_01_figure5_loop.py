"""
Figure 5: the force-displacement loop
=====================================

The reference two-chamber LFD (``examples/lfd_2chamber.toml``) at 1 mm and 2 Hz, on its
periodic steady state: force and displacement over time, and the hysteresis loop whose area is
the dissipated energy per cycle :math:`W_d`. The model is the bundled example, no measured data.
"""

from pathlib import Path

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
model = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")

result = asp.characterize(model, amplitude=1e-3, frequency=2.0)  # [m], [Hz]
print(result.converged, result.valid)
print({k: result.summary()[k] for k in ("cdyn_n_per_mm", "wd_j", "loss_angle_deg")})

# %%
# ``plot`` draws Figure 5; its title says when a result did not converge.
fig = result.plot()
