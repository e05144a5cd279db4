"""Calibration of the whole LFD against the synthetic rig records (paper section 4, Figure 8).

``tests/data`` (synthetic) was generated from the reference LFD with alpha = 0.85, h = 12 W/(m^2 K) and a
bellows of spring + Masing + Maxwell (truth.toml), plus noise. The records are synthetic.
"""

import glob
import tomllib
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.harmonic import characterize
from airspring.analysis.records import analyze_directory
from airspring.identification.calibration import bellows_nuisance, calibrate
from airspring.identification.dma import fit_maxwell_record
from airspring.identification.pleat import fit_masing
from airspring.io.config import build_model, load_toml, merge_fragment
from airspring.io.records import read_dma, read_record
from airspring.physics.elements import Coulomb, Spring

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"  # synthetic (tests/data/README.md)


def _reference():
    return build_model(load_toml(ROOT / "examples" / "lfd_2chamber.toml"))


def _truth():
    truth = tomllib.loads((DATA / "truth.toml").read_text())
    truth.pop("noise")
    return build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), truth))


@pytest.fixture(scope="module")
def rig():
    return analyze_directory(DATA / "rig")


@pytest.fixture(scope="module")
def identification():
    mx = fit_maxwell_record(read_dma(DATA / "dma" / "bellows_dma.csv"))
    ms = fit_masing([read_record(p) for p in sorted(glob.glob(str(DATA / "pleat" / "*.csv")))], maxwell=mx.maxwell)
    return mx, ms


@pytest.fixture(scope="module")
def identified_bellows(identification):
    _, ms = identification
    return [Spring(ms.spring_stiffness), ms.masing, ms.maxwell]


@pytest.fixture(scope="module")
def full(rig, identified_bellows, identification):
    """Gas + Maxwell (from the DMA) + Masing (from the pleat test); alpha and h fitted on all records,
    the bellows' identification error propagated into their intervals (as `fit figure8` does)."""
    start = _reference().replace(elements=identified_bellows)
    nuisance = bellows_nuisance(start, *identification)
    return calibrate(
        start,
        rig,
        ["discharge_coefficient", "heat_transfer_coefficient"],
        label="gas + Maxwell + Masing",
        nuisance=nuisance,
        model_error=max(nuisance.values()),
    )


@pytest.fixture(scope="module")
def coulomb(rig):
    """The paper's model: gas + Coulomb friction, calibrated on the records above 0.8 Hz."""
    start = _reference().replace(elements=[Coulomb(30.0)])
    return calibrate(
        start,
        rig,
        ["discharge_coefficient", "heat_transfer_coefficient", "coulomb.slip_force"],
        fmin=0.8,
        label="gas + Coulomb",
    )


def test_calibration_recovers_the_generating_parameters(full):
    p = full.parameters()
    assert full.converged
    # the calibration's bounds: alpha within 2 %, h within 5 % (today 0.8499, -0.01 %, and 11.90, -0.8 %)
    assert p["discharge_coefficient"][0] == pytest.approx(0.85, rel=0.02)
    assert p["heat_transfer_coefficient"][0] == pytest.approx(12.0, rel=0.05)
    # the confidence intervals are finite, ordered around the value, and contain the generating values
    for (v, lo, hi), truth in zip(p.values(), (0.85, 12.0)):
        assert lo < v < hi and np.isfinite(hi)
        assert lo < truth < hi


def test_full_bellows_model_matches_every_record(full):
    # within 1.5 % (today 0.8 %: the records' own c_dyn noise is up to ~1 % at 0.3 mm, 0.1 Hz)
    assert np.all(np.abs(full.table["cdyn_error_pct"]) < 1.5)
    assert full.table["converged"].all()


def test_a_fit_that_follows_its_records_and_one_that_does_not(full, coulomb):
    from airspring.identification.calibration import NOISE_RATIO_LIMIT

    # the identified bellows explain the records up to their noise: RMS of residual / standard error about 1
    # (1.05 here; a band of 0.5-2 leaves room for the chance of 56 residuals while excluding a misfit)
    assert full.at_bound == () and 0.5 < full.noise_ratio < 2 and full.problems() == []
    # Coulomb friction cannot follow the quasi-static stiffness (the paper's Figure 8): its residuals above
    # 0.8 Hz are ~150 times the noise; the search itself converged, the fit is still not a good one
    assert coulomb.converged and coulomb.noise_ratio > 10 * NOISE_RATIO_LIMIT
    assert any("times the records' noise" in p for p in coulomb.problems())


def test_identified_bellows_quasi_static_stiffness(identified_bellows):
    # the bellows alone at 0.1 Hz, at the rig amplitudes: identified (DMA + pleat) vs truth, within 3 %
    ref = _reference()
    truth = _truth()
    for a in (0.3e-3, 1e-3, 2e-3, 3e-3):
        got = characterize(ref.replace(elements=identified_bellows), a, 0.1).cdyn_elements
        want = characterize(truth, a, 0.1).cdyn_elements
        assert got == pytest.approx(want, rel=0.03)


def test_coulomb_model_misses_the_quasi_static_stiffness(coulomb, rig):
    # Figure 8: calibrated above 0.8 Hz it fits there, but at 0.1 Hz the measured stiffness is far
    # above the simulated one (the paper: 45.4 vs 24.4 N/mm at 3 mm). At low frequency the open valve
    # leaves only the soft gas spring (c0/kappa..c0, ~20-27 N/mm) and a Coulomb slider adds no
    # stiffness once it slips (F_c/a), while the real bellows (Masing + Maxwell) stays stiff.
    t = coulomb.table
    slow = t[t["frequency_hz"] < 0.2]
    ratio = slow["cdyn_measured_n_per_mm"] / slow["cdyn_simulated_n_per_mm"]
    assert np.all(ratio > 1.5)
    fitted = t[t["fitted"]]
    assert np.median(np.abs(fitted["cdyn_error_pct"])) < 10.0
    assert coulomb.parameters()["coulomb.slip_force"][0] > 0


def test_fragment_round_trip(full, coulomb):
    import tomllib

    from airspring.io.config import fragment_to_toml

    frag = tomllib.loads(fragment_to_toml(full.to_toml_fragment()))
    data = merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), frag)
    m = build_model(data)
    assert m.valves[0].discharge_coefficient == pytest.approx(full.values[0], rel=1e-5)
    assert m.heat_transfer_coefficient == pytest.approx(full.values[1], rel=1e-5)
    # a fitted bellows parameter writes the calibrated elements
    frag = tomllib.loads(fragment_to_toml(coulomb.to_toml_fragment()))
    m = build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), frag))
    assert m.elements[0].slip_force == pytest.approx(coulomb.values[2], rel=1e-5)


def test_figure8_plot(full, coulomb, tmp_path):
    from airspring.identification.calibration import simulated_curves
    from airspring.plotting_records import plot_calibration

    # the models' curves on a dense grid (12 per decade over 0.1-15 Hz: 28 points per amplitude
    # against the 7 measured frequencies), not straight lines between the measured ones
    curves = [simulated_curves(full), simulated_curves(coulomb)]
    for cv in curves:
        assert cv["converged"].all()
        assert cv.groupby("amplitude_mm").size().min() >= 4 * full.table.groupby("amplitude_mm").size().max()
    # on the dense grid the bellows model passes through its own values at the records' frequencies
    dense = curves[0][np.isclose(curves[0]["amplitude_mm"], full.table["amplitude_mm"].iloc[0])]
    row = full.table.iloc[0]
    at = dense.iloc[int(np.argmin(np.abs(np.log(dense["frequency_hz"] / row["frequency_hz"]))))]
    assert at["frequency_hz"] == pytest.approx(row["frequency_hz"], rel=1e-3)
    assert at["cdyn_n_per_mm"] == pytest.approx(row["cdyn_simulated_n_per_mm"], rel=1e-3)
    path = tmp_path / "fig8.png"
    plot_calibration([full, coulomb], path, title="Figure 8 (synthetic rig records)", curves=curves)
    assert path.stat().st_size > 10_000
