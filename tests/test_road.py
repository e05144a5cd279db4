"""Road profiles: ISO 8608 spectra, sine and bump closed forms, road files."""
import numpy as np
import pytest
from scipy.signal import welch

from airspring.excitation import Harmonic, Sampled
from airspring.io.records import RecordError
from airspring.vehicle.road import (ISO8608_CLASSES, bump, iso8608, iso8608_psd, read_road, sine, write_road)


def test_iso8608_class_values():
    # ISO 8608 Table 3: A 16e-6 m^3 at n0 = 0.1 cycles/m, x4 per class to H
    assert ISO8608_CLASSES["A"] == 16e-6 and ISO8608_CLASSES["D"] == pytest.approx(1024e-6)
    assert ISO8608_CLASSES["H"] == pytest.approx(16e-6 * 4 ** 7)
    assert iso8608_psd("B", 0.2) == pytest.approx(64e-6 / 4)      # waviness 2: (n/n0)^-2


def test_iso8608_welch_psd_within_10_percent_in_every_octave_band():
    # 8 seeds of a 1 km class C road, Welch with 100 m Hann segments (resolution 0.01 cycles/m,
    # fine enough that leakage of the n^-2 slope stays out of the lowest band). The band powers
    # of the mean estimate vs the integral of the class curve over the same bins: the issue's
    # 10 % (measured: < 2 %).
    step = 0.05
    mean = 0.0
    for seed in range(8):
        road = iso8608("C", 1000.0, step=step, seed=seed)
        n, s = welch(road.elevation, fs=1 / step, nperseg=int(round(100 / step)), window="hann")
        mean = mean + s / 8
    edges = [0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 2.0]
    for lo, hi in zip(edges[:-1], edges[1:]):
        m = (n >= lo) & (n < hi)
        ratio = np.trapezoid(mean[m], n[m]) / np.trapezoid(iso8608_psd("C", n[m]), n[m])
        assert abs(ratio - 1) < 0.10, (lo, hi, ratio)


def test_iso8608_variance_is_the_discrete_spectrum_exactly():
    # Parseval on the synthesis grid: var(h) = sum_k a_k^2 / 2 = sum_k G_d(n_k) dn (exact, any seed)
    step, length = 0.1, 300.0
    road = iso8608("D", length, step=step, seed=7)
    n_samples = len(road.distance)
    dn = 1 / (n_samples * step)
    n = np.arange(1, n_samples // 2 + 1) * dn
    n = n[(n >= 0.01) & (n <= 5.0) & (n < 0.5 / step)]
    assert np.var(road.elevation) == pytest.approx(np.sum(iso8608_psd("D", n) * dn), rel=1e-9)
    assert abs(np.mean(road.elevation)) < 1e-12


def test_iso8608_seeded_reproducible_and_scaled_by_class():
    a = iso8608("A", 100.0, seed=3)
    assert np.array_equal(a.elevation, iso8608("A", 100.0, seed=3).elevation)
    assert not np.array_equal(a.elevation, iso8608("A", 100.0, seed=4).elevation)
    # same seed, class C = 16 x class A in PSD -> exactly 4 x in height
    assert np.allclose(iso8608("C", 100.0, seed=3).elevation, 4 * a.elevation, rtol=0, atol=1e-15)
    assert a.distance[-1] == 100.0 and np.allclose(np.diff(a.distance), 0.05)


def test_iso8608_bad_input():
    with pytest.raises(ValueError, match="road class 'Z'.*A, B, C"):
        iso8608("Z", 100.0)
    with pytest.raises(ValueError, match="length = -1"):
        iso8608("A", -1.0)
    with pytest.raises(ValueError, match="step = 50"):
        iso8608("A", 100.0, step=50.0)


def test_sampled_road_excitation_is_the_profile_in_time():
    road = iso8608("B", 50.0, seed=1)
    v = 25.0
    exc = road.excitation(v)
    assert isinstance(exc, Sampled)
    x = np.linspace(0, 50, 777)
    # the same cubic spline in x and in t = x / v (to rounding)
    assert np.allclose(exc.at(x / v), road.height(x), rtol=0, atol=1e-12)
    assert road.duration(v) == pytest.approx(2.0)
    with pytest.raises(ValueError, match="speed = 0"):
        road.excitation(0.0)


def test_sine_road_closed_form():
    road = sine(wavelength=4.0, amplitude=0.002, length=40.0)
    x = np.linspace(0, 40, 101)
    assert np.allclose(road.height(x), 0.002 * np.sin(2 * np.pi * x / 4.0), rtol=0, atol=1e-15)
    exc = road.excitation(30.0)
    assert isinstance(exc, Harmonic) and exc.frequency == pytest.approx(7.5) and exc.amplitude == 0.002
    t = np.linspace(0, 1, 50)
    assert np.allclose(exc.at(t), road.height(30.0 * t), rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match="wavelength = 0"):
        sine(0.0, 0.001, 10.0)


def test_bump_closed_form():
    road = bump(0.8, 0.03, start=2.0, run_out=3.0)
    assert road.length == pytest.approx(5.8)
    x = np.array([0.0, 1.99, 2.0, 2.2, 2.4, 2.6, 2.8, 3.0, 5.8])
    exact = np.where((x >= 2.0) & (x <= 2.8), 0.015 * (1 - np.cos(2 * np.pi * (x - 2.0) / 0.8)), 0.0)
    # on and between the samples (step l/40) the cubic spline of the profile: inside the bump
    # its error is ~ H (2 pi step / l)^4 / 384 ~ 1e-7 H; the curvature of 1-cos jumps at its
    # ends (0 -> 2 pi^2 H / l^2), where the spline rings by ~ 3e-4 H on the flat road beside it
    assert np.allclose(road.height(x), exact, rtol=0, atol=5e-4 * 0.03)
    assert road.height(2.4) == pytest.approx(0.03, abs=1e-12)
    with pytest.raises(ValueError, match="height = 0"):
        bump(1.0, 0.0)


def test_road_file_round_trip(tmp_path):
    road = iso8608("C", 30.0, step=0.1, seed=2)
    p = tmp_path / "road.csv"
    write_road(road, p)
    assert p.read_text().startswith("# ISO 8608 class C, seed 2\ndistance_m,height_mm\n")
    back = read_road(p)
    # 9 significant digits in the file
    assert np.allclose(back.distance, road.distance, rtol=1e-8, atol=1e-12)
    assert np.allclose(back.elevation, road.elevation, rtol=1e-8, atol=1e-14)
    frame = back.to_pandas()
    assert list(frame.columns) == ["distance_m", "height_mm"]


def test_measured_road_with_comments_and_offset(tmp_path):
    p = tmp_path / "measured.csv"
    p.write_text("# laser profilometer, synthetic\nheight_mm,distance_m,quality\n"
                 "1.0,10.0,1\n2.0,10.5,1\n-1.0,11.0,1\n0.5,11.5,1\n")
    road = read_road(p)
    assert road.length == pytest.approx(1.5)          # shifted to start at 0
    assert road.height(0.5) == pytest.approx(0.002)


@pytest.mark.parametrize("text,match", [
    ("distance_m,height\n0,1\n1,2\n2,3\n3,4\n", r"bad\.csv: missing column\(s\) height_mm"),
    ("distance_m,height_mm\n0,1\n1,nan\n2,3\n3,4\n", r"bad\.csv: row 2 .*height_mm = 'nan' is not a finite"),
    ("distance_m,height_mm\n0,1\n1,2\n1,3\n3,4\n", r"bad\.csv: distance_m not strictly increasing at row 3"),
    ("distance_m,height_mm\n0,1\n1,2\n", r"bad\.csv: 2 data row\(s\); at least 4"),
])
def test_bad_road_files(tmp_path, text, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(RecordError, match=match):
        read_road(p)


def test_binary_road_file(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))
    with pytest.raises(RecordError, match=r"bad\.csv: not a text CSV file"):
        read_road(p)
    with pytest.raises(RecordError, match="cannot be read"):
        read_road(tmp_path / "missing.csv")
