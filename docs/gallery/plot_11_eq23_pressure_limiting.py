r"""
Eq. (23): the pressure-limiting valve
=====================================

A pressure-limiting valve opens with the pressure difference across it (docs/model.md, section 4):
:math:`A_b = A_{leak} + \min(A_{max}, s\,\max(0, \Delta p - \Delta p_{open}))`, with the area
resilience :math:`s` [m^2/Pa]. Eq. (23) of the paper says what that does to the damping: the tuning
frequency grows with the resilience, :math:`f_0 \propto s\,p_0 a_0` (here with the constant of the
linear theory, :math:`f_0 = 0.1732\,\kappa\alpha s p_0 a_0\sqrt{\Delta V/V'^3}`, which also grows as
:math:`\hat z^{1/2}`: unlike the orifice of eq. (22), small excitations move this valve's damping
to lower frequencies), while the largest dissipated energy per cycle stays that of eq. (20).
Plotted over :math:`f/f_0` and divided by :math:`W_{d,max}` of the laws, the sweeps for three
resiliences and two amplitudes fall onto one curve that peaks near 1.

The model is the bundled example (``examples/lfd_2chamber.toml``) with its orifice replaced by a
pressure-limiting valve that opens from zero (a leak of 0.01 mm^2, far from its largest area): a
synthetic configuration, no measured data.
"""

from pathlib import Path

import numpy as np

import airspring as asp
from airspring.analysis.scaling import tuning_frequency_pressure_limiting
from airspring.physics.valves import pressure_limiting_area
from airspring.plotting import new_figure

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
reference = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml")


def with_valve(area_resilience: float) -> asp.LFD:
    """The reference LFD with a pressure-limiting valve of resilience ``area_resilience`` [m^2/Pa]."""
    valve = asp.PressureLimitingValve(
        between=(0, 1), opening_pressure=0.0, area_resilience=area_resilience, max_area=1e-3, leak_area=1e-8
    )
    return reference.replace(valves=(valve,))


resiliences = [2e-11, 4e-11, 8e-11]  # [m^2/Pa]: 2, 4 and 8 mm^2 per bar
amplitudes = [1e-3, 2e-3]  # [m]
frequencies = np.logspace(-2, 1.5, 15)  # [Hz]
sweeps = {s: asp.sweep(with_valve(s), amplitudes, frequencies, workers=1, progress=False).table for s in resiliences}
points = sum(len(t) for t in sweeps.values())
good = sum(int((t["converged"] & t["valid"]).sum()) for t in sweeps.values())
print(f"{good} of {points} points converged and valid (the others are left out of the plots)")

# %%
# The law against the computed maximum of W_d (:func:`airspring.tuning_point`) for each case.
print(" s [mm^2/bar]  amplitude [mm]  f0 eq. (23) [Hz]  f0 computed [Hz]  W_d,max eq. (20) [J]  W_d computed [J]")
for s in resiliences:
    for a in amplitudes:
        model = with_valve(s)
        t = asp.tuning_point(model, a)
        note = "" if t.converged else "  NOT CONVERGED"
        print(
            f"{s * 1e11:12g}  {a * 1e3:14g}  {tuning_frequency_pressure_limiting(model, a):16.3f}  "
            f"{t.frequency:16.3f}  {asp.wd_max_law(model, a):20.4f}  {t.wd:15.4f}{note}"
        )

# %%
# Left: the valve's open area over the pressure difference (eq. (23)'s law, with an opening
# pressure of 0.2 bar to show its parts). Middle: W_d as computed. Right: over the laws.
fig, (ax_law, ax_raw, ax_collapsed) = new_figure(1, 3, figsize=(14, 4.2))
dp = np.linspace(0.0, 3e5, 301)  # [Pa]
for k, s in enumerate(resiliences):
    area = [float(pressure_limiting_area(x, 0.2e5, s, 8e-6, 1e-6)) for x in dp]
    ax_law.plot(dp * 1e-5, np.array(area) * 1e6, color=f"C{k}", label=f"s = {s * 1e11:g} mm^2/bar")
ax_law.set(
    xlabel="pressure difference in bar", ylabel="open area in mm^2", title="A_b: leak + s (dp - dp_open), capped"
)
ax_law.legend(fontsize=8)
for k, s in enumerate(resiliences):
    model = with_valve(s)
    for a, style in zip(amplitudes, ("-", "--")):
        g = sweeps[s][np.isclose(sweeps[s]["amplitude_mm"], a * 1e3)]
        ok = g["converged"].to_numpy(bool) & g["valid"].to_numpy(bool)
        f0, wd_max = tuning_frequency_pressure_limiting(model, a), asp.wd_max_law(model, a)
        label = f"s = {s * 1e11:g} mm^2/bar, {a * 1e3:g} mm"
        ax_raw.semilogx(g["frequency_hz"][ok], g["wd_j"][ok], style, color=f"C{k}", label=label)
        ax_collapsed.semilogx(g["frequency_hz"][ok] / f0, g["wd_j"][ok] / wd_max, style, color=f"C{k}", label=label)
ax_raw.set(xlabel="frequency in Hz", ylabel="W_d in J", title="as computed")
ax_collapsed.set(xlabel="f / f0 (eq. (23))", ylabel="W_d / W_d,max (eq. (20))", title="over the laws")
for ax in (ax_law, ax_raw, ax_collapsed):
    ax.grid(True, which="both", alpha=0.3)
ax_collapsed.legend(fontsize=7)
fig.suptitle(
    "reference LFD with a pressure-limiting valve (synthetic configuration, periodic steady state)", fontsize=10
)
fig.tight_layout()
