"""Measured records: reading (io.records), per-cycle characteristics (analysis.records), sweep plot."""

from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.harmonic import characterize
from airspring.analysis.records import (
    analyze_directory,
    analyze_record,
    loop_model_cdyn,
    nominal_from_name,
    smoothed_cdyn,
)
from airspring.io.records import Record, RecordError, read_dma, read_record
from airspring.physics.elements import Jenkins, Masing, Maxwell, Spring, jenkins_dissipation, jenkins_force
from airspring.plotting_records import plot_record_sweep
from helpers_models import reference

DATA = Path(__file__).resolve().parent / "data"  # synthetic (tests/data/README.md)
RIG = sorted((DATA / "rig").glob("*.csv"))
#: a known bellows (the generating one of tests/data/truth.toml): spring + Masing + Maxwell
KNOWN_BELLOWS = [
    Spring(8e3),
    Masing((2e5, 6e4, 1.5e4), (15.0, 25.0, 20.0)),
    Maxwell((6e3, 4e3, 3e3, 2e3), (0.002, 0.02, 0.2, 2.0)),
]


def harmonic_record(
    amplitude=1e-3, frequency=2.0, samples_per_cycle=200, cycles=3, k=50e3, d=0.0, jenkins=None, t0=0.0
):
    """F = k z + d zdot (+ a Jenkins element (kj, Fs), primed by one cycle) along z = a sin(w t)."""
    w = 2 * np.pi * frequency
    n = int(round(samples_per_cycle * cycles))
    t = t0 + np.arange(n) / (samples_per_cycle * frequency)
    z = amplitude * np.sin(w * (t - t0))
    f = k * z + d * amplitude * w * np.cos(w * (t - t0))
    if jenkins is not None:
        kj, fs = jenkins
        zp = amplitude * np.sin(2 * np.pi * np.arange(int(samples_per_cycle)) / samples_per_cycle)
        state, z_prev, out = 0.0, 0.0, np.empty(n)
        for zz in zp:  # priming cycle: from here on the loop is the periodic one
            state = jenkins_force(state, z_prev, zz, kj, fs)
            z_prev = zz
        for i, zz in enumerate(z):
            state = jenkins_force(state, z_prev, zz, kj, fs)
            z_prev = zz
            out[i] = state
        f = f + out
    return Record(time=t, displacement=z, force=f)


def write_csv(path, t, z_mm, f, header="# test record"):
    lines = [header, "time_s,displacement_mm,force_n"]
    lines += [f"{a},{b},{c}" for a, b, c in zip(t, z_mm, f)]
    path.write_text("\n".join(lines) + "\n")
    return path


# --- closed forms ------------------------------------------------------------------------------


def test_spring_damper_loop_matches_closed_forms():
    a, f, k, d = 1e-3, 2.0, 50e3, 2e3
    w = 2 * np.pi * f
    res = analyze_record(harmonic_record(a, f, k=k, d=d))
    s = res.summary()
    assert res.amplitude == pytest.approx(a, rel=1e-6)
    assert res.frequency == pytest.approx(f, rel=1e-6)
    assert s["cycles"] == 3 and not s["drift"] and not res.resampled
    assert np.all(np.abs(res.cdyn / np.hypot(k, d * w) - 1) < 5e-3)
    assert np.all(np.abs(res.wd / (np.pi * d * w * a**2) - 1) < 5e-3)
    assert s["loss_angle_deg"] == pytest.approx(np.rad2deg(np.arctan2(d * w, k)), rel=5e-3)


@pytest.mark.parametrize("samples_per_cycle", [200, 157.3])
def test_spring_jenkins_damper_loop_matches_closed_forms(samples_per_cycle):
    """Spring + Jenkins: peaks coincide at z = +-a, c_dyn = k + F_s/a; W_d adds up (damper + Jenkins).

    157.3 samples per cycle exercises the cubic-spline resampling of each cycle.
    """
    a, f, k, kj, fs = 1e-3, 0.5, 20e3, 200e3, 30.0
    rec = harmonic_record(a, f, samples_per_cycle, 3, k=k, jenkins=(kj, fs), t0=1.25)
    res = analyze_record(rec)
    assert res.resampled == (samples_per_cycle != 200)
    assert len(res.loops) == 3
    assert np.all(np.abs(res.cdyn / (k + fs / a) - 1) < 5e-3)
    assert np.all(np.abs(res.wd / jenkins_dissipation(a, kj, fs) - 1) < 5e-3)
    d = 1e3  # with a damper too: W_d is additive
    rec = harmonic_record(a, f, samples_per_cycle, 3, k=k, d=d, jenkins=(kj, fs))
    wd = analyze_record(rec).wd
    assert np.all(np.abs(wd / (jenkins_dissipation(a, kj, fs) + np.pi * d * 2 * np.pi * f * a**2) - 1) < 5e-3)


def test_drift_flag_and_tables():
    rec = harmonic_record(k=50e3, d=2e3)
    growing = Record(rec.time, rec.displacement, rec.force * (1 + 0.02 * rec.time / rec.time[-1]))
    assert analyze_record(growing).drift
    assert not analyze_record(growing, cdyn_tolerance=0.05, wd_tolerance=0.1).drift
    res = analyze_record(rec)
    df = res.to_pandas()
    assert list(df.columns) == ["cycle", "cdyn_n_per_mm", "wd_j", "loss_angle_deg"]
    assert list(df["cycle"]) == [1, 2, 3]
    assert df["cdyn_n_per_mm"].iloc[0] == pytest.approx(res.cdyn[0] * 1e-3)
    s = res.summary()
    for key in ("amplitude_mm", "frequency_hz", "cdyn_n_per_mm", "wd_j", "loss_angle_deg", "cycles", "drift"):
        assert key in s
    assert s["amplitude_mm"] == pytest.approx(1.0, rel=1e-6)


# --- unbiased c_dyn with an honest interval: Monte Carlo on records made by the model ----------------

MC_FREQUENCIES = (0.1, 1.0, 5.0)


@pytest.fixture(scope="module")
def small_amplitude_loops():
    """Periodic loops of the reference LFD with a Masing + Maxwell bellows at 0.3 mm: (f, z, force, c_dyn)."""
    model = reference(h=12.0, alpha=0.85, elements=KNOWN_BELLOWS)
    out = []
    for f in MC_FREQUENCIES:
        r = characterize(model, 0.3e-3, f)
        assert r.converged
        out.append((f, r.z, r.force, r.cdyn))
    return out


def _noisy_records(rng, z, force, f, count=100):
    """``count`` records of 3 cycles of the loop ``z`` [m], ``force`` [N] at ``f`` [Hz] with 0.002 mm and 2 N of
    white noise (the rig data's), each analyzed (:func:`analyze_record`)."""
    n = len(z)
    t = np.arange(3 * n) / (n * f)
    for _ in range(count):
        yield analyze_record(
            Record(
                t,
                np.tile(z, 3) + 2e-6 * rng.standard_normal(3 * n),
                np.tile(force, 3) + 2.0 * rng.standard_normal(3 * n),
            )
        )


def test_small_amplitude_cdyn_is_unbiased_and_its_interval_covers(small_amplitude_loops):
    """0.3 mm, 2 N force and 0.002 mm displacement noise (the rig data's), 3 cycles of 200 samples.

    100 seeded records per frequency (0.1, 1 and 5 Hz: open valve, tuning region, closed valve).
    """
    rng = np.random.default_rng(8)
    covered, raw_bias, smooth_bias = [], [], []
    for f, z, force, truth in small_amplitude_loops:
        est, se, wd, wd_se = [], [], [], []
        for a in _noisy_records(rng, z, force, f):
            est.append(a.cdyn_record)
            se.append(a.cdyn_se)
            wd.append(np.mean(a.wd))
            wd_se.append(a.wd_se)
            raw_bias.append(np.mean(a.cdyn) / truth - 1)
            smooth_bias.append(smoothed_cdyn(a.cycle_force, a.amplitude) / truth - 1)
        est, se = np.array(est), np.array(se)
        # bias below 0.3 %: a systematic residual of at most 0.1 % (1000 records each: -0.08, -0.01,
        # -0.03 %) plus 3 sigma of the Monte Carlo mean of 100 records (0.02-0.055 %); measured here
        # -0.13, +0.03, -0.01 %
        assert abs(np.mean(est) / truth - 1) < 0.003
        # the stated standard error is the scatter's (within 25 %: the sample std of 100 values is
        # good to ~7 %)
        assert np.mean(se) == pytest.approx(np.std(est), rel=0.25)
        # W_d's standard error (linear in the force noise: closed form) is its scatter too (300 records:
        # 0.91-0.97 of it; the rest is the displacement noise, which the closed form leaves out)
        assert np.mean(wd_se) == pytest.approx(np.std(wd), rel=0.25)
        covered.extend(np.abs(est - truth) < 1.96 * se)
    # 95 % intervals cover the truth in 90-99 % of the 300 records (binomial sd 1.3 %; 900 records: 94.9 %)
    assert 0.90 <= np.mean(covered) <= 0.99
    # the test can tell: eq. (18) on the raw samples reads 2.3-6.8 % high, the fixed 20-harmonic
    # low-pass of earlier versions 0.1-0.7 %
    assert np.mean(raw_bias) > 0.02 and np.mean(smooth_bias) > 0.003


#: bellows whose loops have friction corners at 0.3 mm: a stiff Jenkins element (slips after 15 um of its
#: 300 um stroke) and a Masing element with a stiff first branch; 25-50 N force amplitude at 0.1-1 Hz
CORNER_BELLOWS = {
    "jenkins": [Spring(8e3), Jenkins(1e6, 15.0)],
    "masing": [Spring(8e3), Masing((1e6, 2e5, 6e4), (10.0, 15.0, 10.0))],
}


@pytest.fixture(scope="module")
def corner_loops():
    """Periodic loops at 0.3 mm of the reference LFD with each of :data:`CORNER_BELLOWS`: (name, f, z, force, c_dyn)."""
    out = []
    for name, bellows in CORNER_BELLOWS.items():
        model = reference(h=12.0, alpha=0.85, elements=bellows)
        for f in MC_FREQUENCIES:
            r = characterize(model, 0.3e-3, f)
            assert r.converged and r.valid
            out.append((name, f, r.z, r.force, r.cdyn))
    return out


def test_small_amplitude_cdyn_of_cusp_loops_is_unbiased(corner_loops):
    """0.3 mm, 2 N force and 0.002 mm displacement noise, 3 cycles of 200 samples, 400 seeded records per loop.

    The loops turn sharply at the stroke's ends (the friction sticks): a Fourier series truncated at
    any practical number of harmonics rings there or misjudges the noise lift of the flat slipping
    top, and the Fourier estimator (``method="fourier"``) read high: +0.18 to +0.21 % at 0.1 and
    1 Hz over 1000 records per loop, +0.5 to +1.3 % without its Fejér mean (``taper=False``). The
    local fits with a knot at the turning point represent the corner.
    """
    rng = np.random.default_rng(23)
    bias, fourier, untapered, covered = [], [], [], []
    for name, f, z, force, truth in corner_loops:
        est, se, four, old = [], [], [], []
        for a in _noisy_records(rng, z, force, f, count=400):
            est.append(a.cdyn_record)
            se.append(a.cdyn_se)
            four.append(loop_model_cdyn(a.cycle_force, a.amplitude, a.force_noise, method="fourier")[0])
            old.append(loop_model_cdyn(a.cycle_force, a.amplitude, a.force_noise, method="fourier", taper=False)[0])
        est, se = np.array(est), np.array(se)
        b = np.mean(est) / truth - 1
        # each loop within 0.25 %: a systematic residual of at most 0.1 % (1000 records per loop:
        # -0.07 .. +0.04 %, each within 2.8 Monte Carlo sigmas) plus 3 sigma of the Monte Carlo mean of
        # 400 records (0.01-0.05 %: the stiff Jenkins loop at 0.1 Hz scatters 1.0 % per record); measured
        # here +0.14 % (that loop), -0.00, -0.03 % (Jenkins at 1 and 5 Hz), +0.05, -0.02, -0.02 % (Masing)
        assert abs(b) < 0.0025, (name, f, b)
        # the stated standard error is the scatter's (within 15 %: the sample std of 400 values is good
        # to ~4 %; 1000 records: se / std = 0.97-1.01)
        assert np.mean(se) == pytest.approx(np.std(est), rel=0.15)
        bias.append(b)
        fourier.append(np.mean(four) / truth - 1)
        untapered.append(np.mean(old) / truth - 1)
        covered.extend(np.abs(est - truth) < 1.96 * se)
    # over the six loops within 0.1 %: the Monte Carlo error of the mean is ~0.015 %; measured +0.02 %
    assert abs(np.mean(bias)) < 0.001
    # the test can tell: on the same records the Fourier estimator reads higher, by 0.16 % (+0.34 % on the
    # stiff Jenkins loop at 0.1 Hz), without the Fejér mean by 0.49 % (+1.17 % there)
    assert np.mean(fourier) - np.mean(bias) > 0.0008
    assert np.mean(untapered) - np.mean(bias) > 0.003
    # 95 % intervals cover the truth in 93-97 % of the 2400 records (binomial sd 0.45 %; measured 94.2 %,
    # 6000 records: 95.0 %)
    assert 0.93 <= np.mean(covered) <= 0.97


def test_cdyn_of_a_friction_corner_matches_closed_form():
    """Spring + Jenkins without noise: c_dyn = k + F_s/a exactly (the peaks lie at the corners, z = +-a).

    The local fits meet the corner with its knot at the turning point found from the displacement's
    phase; without the knot (``turning=None``) one quadratic across the corner misses it by > 1 %.
    157.3 samples per cycle: the cubic-spline resampled cycles, with the turning point off the grid.
    """
    a, f, k, kj, fs = 1e-3, 0.5, 20e3, 200e3, 30.0
    for samples_per_cycle in (200, 157.3):
        res = analyze_record(harmonic_record(a, f, samples_per_cycle, 3, k=k, jenkins=(kj, fs), t0=0.3))
        # measured -0.03 %: the quadratic's model error within the window (the stick lasts 25 of 200 samples)
        assert res.cdyn_record / (k + fs / a) == pytest.approx(1.0, abs=1e-3)
        plain = loop_model_cdyn(res.cycle_force, res.amplitude, res.force_noise)[0]
        assert plain / (k + fs / a) - 1 > 0.01  # measured +1.4 and +1.8 %


# --- the bundled synthetic rig records (tests/data) ----------------------------------------------------------


@pytest.mark.parametrize("path", RIG, ids=lambda p: p.name)
def test_rig_records_recognized(path):
    rec = read_record(path)
    assert rec.synthetic
    res = analyze_record(rec)
    a, f = nominal_from_name(path.name)
    assert res.amplitude == pytest.approx(a, rel=5e-3)
    assert res.frequency == pytest.approx(f, rel=5e-3)
    assert len(res.loops) == 3
    assert not res.drift  # recorded at the periodic state: the cycle-to-cycle scatter is noise
    assert 1.5 < res.force_noise < 2.5  # truth: 2 N (1 sigma)


def test_analyze_directory_and_sweep_plot(tmp_path):
    df = analyze_directory(DATA / "rig")
    assert len(df) == len(RIG)
    assert "file" in df.columns and df["synthetic"].all()
    key = list(zip(df["amplitude_class_mm"], df["frequency_hz"]))
    assert key == sorted(key)
    assert df["amplitude_class_mm"].nunique() == 4
    out = tmp_path / "sweep.png"
    fig = plot_record_sweep(df, out, "Figure 6 (synthetic rig data): c_dyn and W_d")
    assert out.stat().st_size > 0 and len(fig.axes) == 2
    with pytest.raises(ValueError, match="synthetic"):
        plot_record_sweep(df, tmp_path / "x.png", "rig data")


def test_read_dma_si_units():
    d = read_dma(DATA / "dma" / "bellows_dma.csv")
    assert d.frequency[0] == pytest.approx(0.1) and d.frequency[-1] == pytest.approx(50.0)
    assert d.storage_stiffness[0] == pytest.approx(9261.50)
    assert d.loss_angle[0] == pytest.approx(np.deg2rad(8.5814))
    assert d.synthetic


# --- bad records -------------------------------------------------------------------------------


def _good(n=100):
    t = np.arange(n) * 0.01
    return t, np.sin(2 * np.pi * t), 10 * np.sin(2 * np.pi * t)


def test_missing_column(tmp_path):
    p = tmp_path / "missing.csv"
    p.write_text("# x\ntime_s,displacement_mm,force\n0,0,0\n1,1,1\n2,2,2\n")
    with pytest.raises(RecordError, match=r"missing\.csv.*force_n.*found time_s, displacement_mm, force"):
        read_record(p)


def test_nan_value(tmp_path):
    t, z, f = _good()
    f = f.astype(object)
    f[7] = "nan"
    p = write_csv(tmp_path / "nans.csv", t, z, f)
    with pytest.raises(RecordError, match=r"nans\.csv: row 8 .*force_n"):
        read_record(p)
    p.write_text("time_s,displacement_mm,force_n\n0,0,0\n1,abc,1\n2,2,2\n")
    with pytest.raises(RecordError, match=r"nans\.csv: row 2 .*displacement_mm = 'abc'"):
        read_record(p)


def test_too_few_rows_and_time_not_increasing(tmp_path):
    p = tmp_path / "short.csv"
    p.write_text("time_s,displacement_mm,force_n\n0,0,0\n1,1,1\n")
    with pytest.raises(RecordError, match=r"short\.csv: 2 data row"):
        read_record(p)
    p = tmp_path / "back.csv"
    p.write_text("time_s,displacement_mm,force_n\n0,0,0\n1,1,1\n1,2,2\n")
    with pytest.raises(RecordError, match=r"back\.csv: time not strictly increasing at row 3"):
        read_record(p)


def test_too_few_samples_per_cycle(tmp_path):
    t = np.arange(60) * 0.01
    w = 2 * np.pi * 10.0  # 10 samples per cycle
    p = write_csv(tmp_path / "coarse.csv", t, np.sin(w * t), 5 * np.sin(w * t))
    with pytest.raises(RecordError, match=r"coarse\.csv: too few samples per cycle: 10\.0"):
        analyze_record(read_record(p))
    assert len(analyze_record(read_record(p), min_samples_per_cycle=8).loops) == 6


def test_no_periodic_excitation(tmp_path):
    rng = np.random.default_rng(1)
    t = np.arange(500) * 0.01
    p = write_csv(tmp_path / "noise.csv", t, rng.standard_normal(500), rng.standard_normal(500))
    with pytest.raises(RecordError, match=r"noise\.csv: no periodic excitation.*no dominant line"):
        analyze_record(read_record(p))
    z = np.sin(2 * np.pi * 0.15 * t)  # 0.75 of a cycle in 5 s
    p = write_csv(tmp_path / "partial.csv", t, z, 3 * z)
    with pytest.raises(RecordError, match=r"partial\.csv: no periodic excitation: less than one full cycle"):
        analyze_record(read_record(p))
    p = write_csv(tmp_path / "still.csv", t, np.zeros(500), np.ones(500))
    with pytest.raises(RecordError, match=r"still\.csv: no periodic excitation"):
        analyze_record(read_record(p))


def test_docstring_examples_run():
    import doctest

    import airspring.analysis.records as records
    import airspring.identification.dma as dma

    for module in (records, dma):
        result = doctest.testmod(module)
        assert result.failed == 0 and result.attempted > 0, module.__name__
