"""Identification of the bellows: Maxwell model from the DMA, Masing model from the pleat tests.

The bundled data in tests/data are synthetic (truth.toml): bellows = spring 8 N/mm + Masing (k = 200, 60,
15 N/mm; F_s = 15, 25, 20 N) + Maxwell (c = 6, 4, 3, 2 N/mm; tau = 0.002, 0.02, 0.2, 2 s).
Noise: DMA storage 0.3 %, loss angle 0.05 deg; pleat force 0.5 N, displacement 0.001 mm (1 sigma).
"""

from pathlib import Path

import numpy as np
import pytest

from airspring.identification import fit_masing, fit_maxwell, fit_maxwell_record, harmonic_loop
from airspring.identification.pleat import bellows_force, jenkins_unit_forces, maxwell_path_force
from airspring.io.records import Record, read_dma
from airspring.physics.elements import Masing, Maxwell, jenkins_dynamic_stiffness

DATA = Path(__file__).resolve().parent / "data"  # synthetic (tests/data/README.md)

TRUTH_SPRING = 8e3
TRUTH_MASING = Masing((200e3, 60e3, 15e3), (15.0, 25.0, 20.0))
TRUTH_MAXWELL = Maxwell((6e3, 4e3, 3e3, 2e3), (0.002, 0.02, 0.2, 2.0), elastic_stiffness=TRUTH_SPRING)
PLEAT_NOISE = 0.5  # N


@pytest.fixture(scope="module")
def dma_fit():
    return fit_maxwell_record(read_dma(DATA / "dma" / "bellows_dma.csv"))


@pytest.fixture(scope="module")
def pleat_fit(dma_fit):
    return fit_masing(DATA / "pleat", maxwell=dma_fit.maxwell)


# --- DMA -------------------------------------------------------------------------------------


def test_maxwell_exact_on_its_own_grid():
    """Noise-free data of a Prony series whose times lie on the grid: recovered exactly."""
    f = np.logspace(-1, 1.7, 30)
    tau = np.logspace(-3, 1, 9)
    true = Maxwell((0, 5e3, 0, 2e3, 0, 0, 3e3, 0, 1e3), tau, elastic_stiffness=7e3)
    fit = fit_maxwell(
        f,
        true.storage_stiffness(f),
        np.arctan2(true.loss_stiffness(f), true.storage_stiffness(f)),
        relaxation_times=tau,
    )
    assert fit.elastic_stiffness == pytest.approx(7e3, rel=1e-6)
    assert fit.maxwell.relaxation_time == pytest.approx((tau[1], tau[3], tau[6], tau[8]))
    assert fit.maxwell.stiffness == pytest.approx((5e3, 2e3, 3e3, 1e3), rel=1e-6)
    assert fit.storage_rms_error < 1e-8 and fit.loss_angle_rms_error_deg < 1e-6


def test_dma_fit_within_noise(dma_fit):
    # The data carry 0.3 % (storage) and 0.05 deg (loss angle) noise. The fit keeps the number of
    # branches the corrected Akaike criterion picks (here the generating 4) and its residual is the
    # noise: sqrt(chi^2/dof) ~ 1 +- 0.11 (41 dof); 1.3 is ~3 sigma of that. Before (a fixed grid of
    # two per decade): 0.37 % / 0.087 deg, 1.2 / 1.7 x the noise.
    assert dma_fit.n_branches == 4
    assert dma_fit.noise_ratio < 1.3
    assert dma_fit.storage_rms_error < 1.3 * 0.003
    assert dma_fit.loss_angle_rms_error_deg < 1.3 * 0.05
    assert all(c > 0 for c in dma_fit.maxwell.stiffness)
    assert dma_fit.notes == ()


def test_dma_fit_matches_truth(dma_fit):
    f = np.logspace(-1, np.log10(50), 60)
    k1 = dma_fit.storage_stiffness(f) / TRUTH_MAXWELL.storage_stiffness(f) - 1
    k2 = dma_fit.loss_stiffness(f) / TRUTH_MAXWELL.loss_stiffness(f) - 1
    # K'(f) and K''(f) inside the measured window against the generating model: K' to 0.5 %
    # (0.3 % noise on 25 points), K'' (its noise ~0.6 % from the loss angle's 0.05 deg at ~9 deg)
    # to 0.5 % RMS, 1 % at worst. Today 0.15 %, 0.38 % and 0.72 %.
    assert np.max(np.abs(k1)) < 0.005
    assert np.sqrt(np.mean(k2**2)) < 0.005 and np.max(np.abs(k2)) < 0.01
    # The elastic part is the static limit: with the branches' times free the slow branch (2 s)
    # is found and the elastic part is no longer confused with it; 2 % (today 8.007 N/mm, +0.1 %).
    assert dma_fit.elastic_stiffness == pytest.approx(TRUTH_SPRING, rel=0.02)


def _random_dma_table(seed, n_frequencies=25):
    """A DMA table of a random 3-5 branch Maxwell series, times off any grid, 0.3 % / 0.05 deg noise."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 6))
    f = np.logspace(-1, np.log10(50), n_frequencies)
    lo, hi = np.log10(1 / (2 * np.pi * f[-1])), np.log10(1 / (2 * np.pi * f[0]))
    while True:  # times log-uniform inside the window, at least 0.4 decade apart (separable)
        lt = np.sort(rng.uniform(lo, hi, n))
        if np.all(np.diff(lt) > 0.4):
            break
    true = Maxwell(tuple(rng.uniform(1e3, 8e3, n)), tuple(10**lt), elastic_stiffness=rng.uniform(4e3, 10e3))
    k1 = true.storage_stiffness(f)
    delta = np.arctan2(true.loss_stiffness(f), k1)
    noisy = (k1 * (1 + 0.003 * rng.standard_normal(f.size)), delta + np.deg2rad(0.05) * rng.standard_normal(f.size))
    return f, noisy, true


@pytest.mark.parametrize("seed", range(10))
def test_dma_fit_reaches_the_noise_on_generated_tables(seed):
    """3-5 branches off any grid, 0.3 % / 0.05 deg noise, 25 frequencies 0.1-50 Hz."""
    f, (k1, delta), true = _random_dma_table(seed)
    fit = fit_maxwell(f, k1, delta)
    # residual at the noise: sqrt(chi^2/dof) ~ 1 +- 0.12 (~38 dof), 1.3 ~ 2.5 sigma (40 seeds: 0.78-1.24)
    assert fit.noise_ratio < 1.3
    # the fitted curve against the noise-free one over the window: 0.5 % and 0.15 deg at worst
    # (the required bound). Over 40 seeds the worst is 0.30 % and 0.14 deg; the worst points are the
    # window's ends, where a branch just outside it can follow the last sample's noise.
    ff = np.logspace(-1, np.log10(50), 200)
    k_true = true.storage_stiffness(ff)
    d_true = np.arctan2(true.loss_stiffness(ff), k_true)
    assert np.max(np.abs(fit.storage_stiffness(ff) / k_true - 1)) < 0.005
    assert np.max(np.abs(np.rad2deg(fit.loss_angle(ff) - d_true))) < 0.15
    # no branch is invented where the data hold none: at most one more than the truth
    assert fit.n_branches <= len(true.stiffness) + 1


def test_dma_fit_with_three_rows_limits_the_branches():
    """3 rows are 6 numbers; the fit takes 1 branch (3 parameters) and says so."""
    d = read_dma(DATA / "dma" / "bellows_dma.csv")
    rows = slice(0, 9, 4)
    fit = fit_maxwell(d.frequency[rows], d.storage_stiffness[rows], d.loss_angle[rows])
    assert fit.n_branches == 1 and 2 * fit.n_branches + 1 <= 3
    assert len(fit.notes) == 1 and "limited by the data" in fit.notes[0] and "3 frequencies" in fit.notes[0]


def test_dma_toml_fragment_and_plot(dma_fit, tmp_path):
    frag = dma_fit.to_toml_fragment()["bellows"]
    assert set(frag) == {"maxwell", "spring"}
    n = len(dma_fit.maxwell.stiffness)
    assert len(frag["maxwell"]["stiffness"]) == len(frag["maxwell"]["relaxation_time"]) == n
    assert frag["maxwell"]["stiffness"][0].endswith(" N/mm") and frag["maxwell"]["relaxation_time"][0].endswith(" s")
    assert float(frag["spring"]["stiffness"].split()[0]) == pytest.approx(dma_fit.elastic_stiffness * 1e-3, rel=1e-5)
    out = tmp_path / "dma.png"
    dma_fit.plot(out, title="synthetic DMA of the bellows rubber", reference=TRUTH_MAXWELL)
    assert out.stat().st_size > 0


# --- primitives along a path -------------------------------------------------------------------


def test_path_primitives_are_periodic():
    n, T, a = 400, 2.0, 1e-3
    t = T * np.arange(3 * n) / n
    z = a * np.sin(2 * np.pi * t / T)
    phi, slipped = jenkins_unit_forces(t, z, np.array([1e-4, 5e-4, 2e-3]), T)
    assert np.allclose(phi[:n], phi[n : 2 * n]) and list(slipped) == [True, True, False]
    fm = maxwell_path_force(t, z, TRUTH_MAXWELL, T)
    assert np.allclose(fm[:n], fm[2 * n :], atol=1e-9 * np.abs(fm).max())
    # the steady harmonic response a (K' sin + K'' cos), to the step's accuracy
    w = 2 * np.pi / T
    ref = a * (
        TRUTH_MAXWELL.storage_stiffness(1 / T) * np.sin(w * t) + TRUTH_MAXWELL.loss_stiffness(1 / T) * np.cos(w * t)
    )
    assert np.max(np.abs(fm - ref)) < 2e-3 * np.abs(ref).max()
    # quasi-static loop of spring + Masing: the closed forms add up (all peaks at z = +-a)
    for amp in (5e-5, 3e-4, 1e-3, 3e-3):
        cd = TRUTH_SPRING + np.sum(
            jenkins_dynamic_stiffness(amp, np.array(TRUTH_MASING.stiffness), np.array(TRUTH_MASING.slip_force))
        )
        assert harmonic_loop(amp, TRUTH_SPRING, TRUTH_MASING).cdyn == pytest.approx(cd, rel=1e-3)


def test_masing_exact_on_its_own_grid():
    """Noise-free records of a Masing model whose slip displacements lie on the grid: recovered."""
    grid = np.logspace(-5, np.log10(4e-3), 12)
    true = Masing((150e3, 40e3, 10e3), (150e3 * grid[2], 40e3 * grid[5], 10e3 * grid[9]))
    recs = []
    for a in (5e-5, 2e-4, 1e-3, 3e-3):
        t = 2.0 * np.arange(1200) / 400
        z = a * np.sin(np.pi * t)
        recs.append(Record(t, z, bellows_force(t, z, 2.0, 5e3, true, TRUTH_MAXWELL)))
    fit = fit_masing(recs, maxwell=TRUTH_MAXWELL, slip_grid=grid)
    assert fit.residual_rms < 1e-6
    assert fit.masing.stiffness == pytest.approx(true.stiffness, rel=1e-6)
    assert fit.masing.slip_force == pytest.approx(true.slip_force, rel=1e-6)
    assert fit.spring_stiffness == pytest.approx(TRUTH_SPRING + 5e3, rel=1e-6)
    assert fit.residual_stiffness == pytest.approx(5e3, rel=1e-6)


# --- pleat tests -------------------------------------------------------------------------------


def test_pleat_force_residual_at_noise(pleat_fit):
    # The residual holds the 0.5 N force noise and the force the 0.001 mm displacement noise causes
    # along the path (up to ~290 N/mm while the elements stick: ~0.3 N); grid and DMA-model
    # mismatch must stay small beside them. Today 0.56 N.
    assert pleat_fit.residual_rms < 1.5 * PLEAT_NOISE
    assert pleat_fit.noise == pytest.approx(PLEAT_NOISE, rel=0.15)
    assert pleat_fit.masing is not None and len(pleat_fit.masing.stiffness) >= 3


def test_pleat_characteristics_reproduced(pleat_fit):
    tb = pleat_fit.table
    assert len(tb) == 7 and list(tb["amplitude_mm"]) == sorted(tb["amplitude_mm"])
    # c_dyn by eq. (18) on raw noisy samples reads high (by ~1 sigma per peak: 4 % at 0.05 mm where
    # the loop is 30 N tall); the smoothed estimate (cycle average, 20 harmonics) removes that bias.
    # Fitted (noise-free) against measured: today within 0.9 %; 1.5 % allows the corners of the
    # friction loop that 20 harmonics round off.
    assert np.all(np.abs(tb["cdyn_error_pct"]) < 1.5)
    # W_d is linear in the force, so the noise does not bias it, but it scatters it: at 0.05 mm the
    # loop is almost elastic (W_d ~ 15 uJ, standard error ~6 uJ). 2 %, or 3 standard errors where
    # those are larger.
    err = np.abs(tb["wd_fitted_j"] - tb["wd_measured_j"])
    assert np.all(err <= np.maximum(0.02 * tb["wd_measured_j"], 3 * tb["wd_noise_se_j"]))
    assert np.all(np.abs(tb["wd_error_pct"][tb["amplitude_mm"] >= 0.1]) < 2.0)


def test_pleat_quasi_static_cdyn_matches_truth(pleat_fit):
    amps = pleat_fit.table["amplitude_mm"].to_numpy() * 1e-3
    truth = np.array([harmonic_loop(a, TRUTH_SPRING, TRUTH_MASING).cdyn for a in amps])
    fitted = pleat_fit.quasi_static_cdyn(amps)
    assert np.all(np.abs(fitted / truth - 1) < 0.03)  # today within 1 %
    # bellows spring: the DMA's elastic part plus what the pleat tests leave on top (little)
    assert pleat_fit.spring_stiffness == pytest.approx(TRUTH_SPRING, rel=0.05)


def test_pleat_without_maxwell_lumps_it(dma_fit):
    """Without the DMA model the Maxwell part at 0.5 Hz hides in spring and Masing: worse quasi-statics."""
    fit = fit_masing(DATA / "pleat")
    amps = fit.table["amplitude_mm"].to_numpy() * 1e-3
    truth = np.array([harmonic_loop(a, TRUTH_SPRING, TRUTH_MASING).cdyn for a in amps])
    assert np.max(np.abs(fit.quasi_static_cdyn(amps) / truth - 1)) > 0.03
    assert fit.maxwell is None and "maxwell" not in fit.to_toml_fragment()["bellows"]


def test_pleat_toml_fragment_and_plot(pleat_fit, tmp_path):
    frag = pleat_fit.to_toml_fragment()["bellows"]
    assert set(frag) == {"spring", "masing", "maxwell"}
    m = frag["masing"]
    assert len(m["stiffness"]) == len(m["slip_force"]) == len(pleat_fit.masing.stiffness)
    assert m["stiffness"][0].endswith(" N/mm") and m["slip_force"][0].endswith(" N")
    out = tmp_path / "pleat.png"
    fig = pleat_fit.plot(out, title="synthetic pleat tests: Masing fit")
    assert out.stat().st_size > 0 and len(fig.axes) == 3
