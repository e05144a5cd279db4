"""Measured records: reading (io.records), per-cycle characteristics (analysis.records), sweep plot."""
from pathlib import Path

import numpy as np
import pytest

from airspring.analysis.records import analyze_directory, analyze_record, nominal_from_name
from airspring.io.records import Record, RecordError, read_dma, read_record
from airspring.physics.elements import jenkins_dissipation, jenkins_force
from airspring.plotting_records import plot_record_sweep

DATA = Path(__file__).resolve().parent / "data"   # synthetic (tests/data/README.md)
RIG = sorted((DATA / "rig").glob("*.csv"))


def harmonic_record(amplitude=1e-3, frequency=2.0, samples_per_cycle=200, cycles=3, k=50e3, d=0.0,
                    jenkins=None, t0=0.0):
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
    assert np.all(np.abs(res.wd / (np.pi * d * w * a ** 2) - 1) < 5e-3)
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
    assert np.all(np.abs(wd / (jenkins_dissipation(a, kj, fs) + np.pi * d * 2 * np.pi * f * a ** 2) - 1) < 5e-3)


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
