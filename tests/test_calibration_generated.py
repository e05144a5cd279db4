"""Calibration on data generated in the tests from parameters other than the bundled truth.

Truths (``SETS``): discharge coefficient 0.7 and 0.95, wall heat transfer 18 and 8 W/(m^2 K)
(bundled: 0.85, 12), each with another bellows. The whole chain as a user runs it: DMA -> Maxwell, pleat tests ->
spring + Masing (Maxwell subtracted), rig records -> discharge and heat transfer coefficients with the
bellows held, each record weighted by its measurement error and the bellows' relative error in
quadrature, and the bellows' identification error propagated into the intervals. All data synthetic.

Rig set: 3 amplitudes (0.3, 1, 3 mm) x 6 frequencies (0.1, 0.3, 1, 2, 5, 15 Hz) = 18 records (the
bundled set has 4 x 7 = 28): the open-valve (thermal, h), tuning (alpha) and closed-valve regimes
at small and large amplitude (Masing) are all present, so both coefficients stay identifiable.
"""

import tomllib

import numpy as np
import pytest

from airspring.analysis.records import analyze_records
from airspring.identification.calibration import bellows_nuisance, calibrate, simulate_records
from airspring.identification.dma import fit_maxwell
from airspring.identification.pleat import fit_masing
from airspring.io.config import build_model
from airspring.physics.elements import Masing, Maxwell, Spring
from helpers_identification import bellows, dma_table, lfd, pleat_records, rig_records

#: (discharge coefficient, heat transfer [W/(m^2 K)], spring [N/m], Masing, Maxwell, seed)
SETS = {
    "alpha0.7_h18": (
        0.7,
        18.0,
        6e3,
        Masing((150e3, 45e3, 12e3), (12.0, 20.0, 25.0)),
        Maxwell((5e3, 3.5e3, 2.5e3, 1.5e3), (0.003, 0.03, 0.3, 3.0)),
        81,
    ),
    "alpha0.95_h8": (
        0.95,
        8.0,
        7e3,
        Masing((250e3, 70e3, 20e3), (18.0, 30.0, 30.0)),
        Maxwell((7e3, 5e3, 2e3), (0.005, 0.07, 1.0)),
        5,
    ),
}
AMPLITUDES = (0.3e-3, 1e-3, 3e-3)
FREQUENCIES = (0.1, 0.3, 1.0, 2.0, 5.0, 15.0)
PLEAT_AMPLITUDES = (0.05e-3, 0.1e-3, 0.2e-3, 0.5e-3, 1e-3, 2e-3, 3e-3)


@pytest.fixture(scope="module", params=sorted(SETS))
def calibration(request):
    alpha, h, spring, masing, maxwell, seed = SETS[request.param]
    truth = lfd(alpha, h, bellows(spring, masing, maxwell))
    rig = analyze_records(rig_records(truth, AMPLITUDES, FREQUENCIES, seed=seed))
    dma = fit_maxwell(*dma_table(spring, maxwell, seed=seed + 1))
    pleat = fit_masing(pleat_records(spring, masing, maxwell, PLEAT_AMPLITUDES, seed=seed + 2), maxwell=dma.maxwell)
    start = lfd(1.0, 20.0, [Spring(pleat.spring_stiffness), pleat.masing, pleat.maxwell])
    nuisance = bellows_nuisance(start, dma, pleat)
    res = calibrate(
        start,
        rig,
        ["discharge_coefficient", "heat_transfer_coefficient"],
        nuisance=nuisance,
        model_error=max(nuisance.values()),
        label="gas + Maxwell + Masing",
    )
    return res, rig, (alpha, h)


def test_gas_parameters_recovered_with_intervals_that_cover(calibration):
    res, _, (alpha, h) = calibration
    assert res.converged
    p = res.parameters()
    # the required bounds: discharge coefficient within 2 %, heat transfer within 5 % (measured -0.08 %
    # and -3.4 % for alpha 0.7 / h 18; +0.09 % and +1.3 % for alpha 0.95 / h 8)
    assert p["discharge_coefficient"][0] == pytest.approx(alpha, rel=0.02)
    assert p["heat_transfer_coefficient"][0] == pytest.approx(h, rel=0.05)
    # the 95 % intervals contain the truth; the bellows' identification error is in them (for
    # alpha 0.7 / h 18 it is 76 % of h's variance, the interval 2x wider than without it; for
    # alpha 0.95 / h 8, 35 % and 1.24x)
    for name, truth in (("discharge_coefficient", alpha), ("heat_transfer_coefficient", h)):
        v, lo, hi = p[name]
        assert lo < truth < hi, (name, v, lo, hi)
    assert set(res.nuisance) == {"spring.stiffness", "masing.scale", "maxwell.scale"}
    assert np.all(res.sd_nuisance > 0)


def test_written_model_is_complete_and_reproduces_the_records(calibration, tmp_path):
    res, rig, _ = calibration
    text = res.to_toml()
    model = build_model(tomllib.loads(text), source="calibrated.toml")
    # the bellows identified from DMA and pleat tests are in it, with the calibrated gas values
    assert sorted(e.kind for e in model.elements) == ["masing", "maxwell", "spring"]
    assert model.valves[0].discharge_coefficient == pytest.approx(res.values[0], rel=1e-9)
    assert model.heat_transfer_coefficient == pytest.approx(res.values[1], rel=1e-9)
    # swept at the records' points it gives the calibration table (same model: to the solver's
    # tolerance) and every record's measured c_dyn within 1.5 % (today within 0.83 % and 0.63 %;
    # the measured c_dyn itself carries up to ~1 % standard error at 0.3 mm and 0.1 Hz)
    c, w, ok, _, _ = simulate_records(model, rig)
    assert ok.all()
    t = res.table
    assert np.allclose(c * 1e-3, t["cdyn_simulated_n_per_mm"], rtol=1e-6)
    assert np.all(np.abs(c * 1e-3 / t["cdyn_measured_n_per_mm"] - 1) < 0.015)
