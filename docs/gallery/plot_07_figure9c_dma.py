"""
Figure 9c: a generalized Maxwell model fitted to a DMA
======================================================

The bellows rubber's dynamic mechanical analysis at small amplitude: storage stiffness
:math:`K'` and loss angle over frequency, fitted by a generalized Maxwell model (a Prony series:
branches :math:`c_k, \\tau_k` in parallel with an elastic :math:`c_e`), the number of branches
chosen by the data. The DMA table ``tests/data/dma/bellows_dma.csv`` is **synthetic**: the closed
form of the spring + Maxwell bellows of ``tests/data/truth.toml`` with noise added (0.3 % on
:math:`K'`, 0.05 deg on the loss angle), not a measurement; the generating model is drawn dashed.
This is ``airspring fit dma``.
"""

from pathlib import Path

import airspring as asp
from airspring.io.config import build_model, merge_fragment
from airspring.io.quantities import load_toml

# the repository: the site build runs this script in docs/gallery, a user from the repository root
ROOT = Path("../..") if Path.cwd().name == "gallery" else Path(".")
DATA = ROOT / "tests" / "data"

dma = asp.read_dma(DATA / "dma" / "bellows_dma.csv")
fit = asp.fit_maxwell(dma.frequency, dma.storage_stiffness, dma.loss_angle)
print(fit.summary())
print(fit.to_pandas())

# %%
# The model that generated the synthetic table: the truth fragment on the reference configuration.
truth = load_toml(DATA / "truth.toml")
truth.pop("noise")  # the noise levels: a note, not a model key
model = build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), truth))
spring = next(e for e in model.elements if isinstance(e, asp.Spring))
branches = next(e for e in model.elements if isinstance(e, asp.Maxwell))
generating = asp.Maxwell(branches.stiffness, branches.relaxation_time, elastic_stiffness=spring.stiffness)

fig = fit.plot(title="Figure 9c: DMA of the bellows (SYNTHETIC data), generalized Maxwell fit", reference=generating)
