"""
Figure 8: calibration against rig records
=========================================

The paper's Figure 8 and its remedy. The rig records in ``tests/data/rig`` are **synthetic**:
generated from a known model (``tests/data/truth.toml``: the reference LFD with discharge
coefficient 0.85, wall heat transfer 12 W/(m^2 K) and a spring + Masing + Maxwell bellows) with
noise added; they are not measurements of real hardware. Two calibrations of the gas parameters:

- gas + Coulomb friction, fitted above 0.8 Hz as in the paper: it misses the low frequencies,
  where the open valve no longer hides the bellows' stiffness;
- gas + Maxwell (from the DMA) + Masing (from the pleat tests), fitted on all records: it follows
  every record and recovers the generating values.

This is ``airspring fit figure8`` (docs: the bellows page) on fewer records: the 1 mm and 3 mm
records only, to keep the build short.
"""

from pathlib import Path

import airspring as asp

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
DATA = ROOT / "tests" / "data"
gas = asp.load_config(ROOT / "examples" / "lfd_2chamber.toml").replace(elements=())

records = asp.analyze_directory(DATA / "rig", pattern="a[13]mm_*.csv")  # the 1 mm and 3 mm records
print(f"{len(records)} synthetic rig records")

# %%
# The bellows, identified apart: Maxwell branches from the DMA, spring + Masing from the pleat tests.
dma = asp.read_dma(DATA / "dma" / "bellows_dma.csv")
maxwell = asp.fit_maxwell(dma.frequency, dma.storage_stiffness, dma.loss_angle)
pleat = asp.fit_masing(DATA / "pleat", maxwell=maxwell.maxwell)
bellows = (asp.Spring(pleat.spring_stiffness), pleat.masing, pleat.maxwell)

# %%
# The two calibrations.
coulomb = asp.calibrate(
    gas.replace(elements=(asp.Coulomb(20.0),)),
    records,
    ["discharge_coefficient", "heat_transfer_coefficient", "coulomb.slip_force"],
    fmin=0.8,
    label="gas + Coulomb (fitted > 0.8 Hz)",
)
full = asp.calibrate(
    gas.replace(elements=tuple(e for e in bellows if e is not None)),
    records,
    ["discharge_coefficient", "heat_transfer_coefficient"],
    label="gas + Maxwell + Masing",
)
for result in (coulomb, full):
    print(
        result.label,
        {k: round(v[0], 4) for k, v in result.parameters().items()},
        "problems:",
        result.problems() or "none",
    )

# %%
# Measured points and each calibrated model's c_dyn over a frequency grid.
from airspring.identification.calibration import simulated_curves  # noqa: E402
from airspring.plotting_records import plot_calibration  # noqa: E402

curves = [simulated_curves(r, points_per_decade=5) for r in (full, coulomb)]
fig = plot_calibration(
    [full, coulomb], curves=curves, title="Figure 8 (SYNTHETIC records): measured and simulated dynamic stiffness"
)
