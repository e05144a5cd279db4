r"""
Dimensional analysis: the sweeps collapse onto one curve
========================================================

Eqs. (20) and (22) of the paper: the largest dissipated energy per cycle
:math:`W_{d,max} \propto p_0 \Delta V^2/V` and the tuning frequency
:math:`f_0 \propto \alpha A_b a_0/\sqrt{\Delta V V}` (:math:`\Delta V`: the displacement volume the
amplitude sweeps). Plotted over :math:`f/f_0` and divided by :math:`W_{d,max}` of the laws, the
sweeps over amplitude (Figure 6a) and over valve area (Figure 6b) fall onto one curve that peaks
near 1: small excitations move the damping to higher frequencies in just the way eq. (22) says.
The laws' constants come from the linear theory (``airspring.tuning_frequency_law``,
``airspring.wd_max_law``); the model is the bundled example, no measured data.
"""

import dataclasses
from pathlib import Path

import numpy as np

import airspring as asp
from airspring.plotting import new_figure

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
model = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")
frequencies = np.logspace(-1, 2, 19)  # [Hz]

amplitudes = [0.5e-3, 1e-3, 2e-3, 3e-3]  # [m]
by_amplitude = asp.sweep(model, amplitudes, frequencies, workers=1, progress=False).table
areas = [2e-6, 4e-6, 8e-6]  # [m^2]
by_area = asp.valve_area_sweep(model, areas, 1e-3, frequencies, workers=1, progress=False).table
print(
    f"{int(by_amplitude['converged'].sum() + by_area['converged'].sum())} of "
    f"{len(by_amplitude) + len(by_area)} points converged"
)

# %%
# Each curve divided by its own laws: f by f0 of eq. (22), W_d by W_d,max of eq. (20).
fig, (ax_raw, ax_collapsed) = new_figure(1, 2, figsize=(11, 4.2))
curves = [
    (f"{a * 1e3:g} mm, 4 mm^2", model, a, by_amplitude[by_amplitude["amplitude_mm"] == a * 1e3]) for a in amplitudes
]
curves += [
    (
        f"1 mm, {s * 1e6:g} mm^2",
        model.replace(valves=(dataclasses.replace(model.valves[0], area=s),)),
        1e-3,
        by_area[np.isclose(by_area["valve_area_mm2"], s * 1e6)],
    )
    for s in areas
    if s != 4e-6
]
for k, (label, m, a, g) in enumerate(curves):
    f0, wd_max = asp.tuning_frequency_law(m, a), asp.wd_max_law(m, a)
    ok = g["converged"].to_numpy(bool)
    ax_raw.semilogx(g["frequency_hz"][ok], g["wd_j"][ok], "-", color=f"C{k}", label=label)
    ax_collapsed.semilogx(g["frequency_hz"][ok] / f0, g["wd_j"][ok] / wd_max, "-", color=f"C{k}", label=label)
ax_raw.set(xlabel="frequency in Hz", ylabel="W_d in J", title="as computed")
ax_collapsed.set(xlabel="f / f0 (eq. (22))", ylabel="W_d / W_d,max (eq. (20))", title="over the laws")
for ax in (ax_raw, ax_collapsed):
    ax.grid(True, which="both", alpha=0.3)
ax_collapsed.legend(fontsize=8)
fig.suptitle("reference LFD: sweeps over amplitude and valve area (periodic steady state)", fontsize=10)
fig.tight_layout()
