"""
Figure 7: the loop with Coulomb friction
========================================

The reference LFD with a Coulomb friction element in parallel with the gas (the bellows' friction
in its simplest form, :math:`\\pm F_c`): the loop gets the rectangular corners of a slider, and the
friction adds :math:`4 F_c (\\hat z - F_c/k)` to the dissipated energy per cycle at every frequency
(:math:`k`: its stiff pre-slip). The model
is the bundled example with an element added; no measured data.
"""

from pathlib import Path

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
model = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")
friction = asp.Coulomb(slip_force=40.0, stiffness=4e6)  # F_c [N]; pre-slip k [N/m], the default F_c / 10 um
with_friction = model.replace(elements=(friction,))

result = asp.characterize(with_friction, amplitude=1e-3, frequency=0.5)  # [m], [Hz]
print(result.converged, result.valid)
fc, k, a = friction.slip_force, friction.stiffness, 1e-3
print(
    f"W_d = {result.wd:.4f} J, of it the friction {result.wd_elements:.4f} J; "
    f"closed form 4 F_c (a - F_c/k) = {4 * fc * (a - fc / k):.4f} J"
)

# %%
# The total force and its gas part: their difference is the friction's rectangle.
fig = result.plot(title="reference LFD with Coulomb friction, 1 mm at 0.5 Hz (periodic steady state)")
