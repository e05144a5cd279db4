"""Road profiles: ISO 8608 spectra, sine and bump closed forms, road files."""

import numpy as np
import pytest
from scipy.signal import coherence, csd, welch

from airspring.excitation import Harmonic, Sampled, Tracks
from airspring.io.records import RecordError
from airspring.vehicle.road import (
    ISO8608_CLASSES,
    MAX_GAP_STEPS,
    SampledRoad,
    bump,
    iso8608,
    iso8608_psd,
    isotropic_coherence,
    read_road,
    sine,
    write_road,
)


def test_iso8608_class_values():
    # ISO 8608 Table 3: A 16e-6 m^3 at n0 = 0.1 cycles/m, x4 per class to H
    assert ISO8608_CLASSES["A"] == 16e-6 and ISO8608_CLASSES["D"] == pytest.approx(1024e-6)
    assert ISO8608_CLASSES["H"] == pytest.approx(16e-6 * 4**7)
    assert iso8608_psd("B", 0.2) == pytest.approx(64e-6 / 4)  # waviness 2: (n/n0)^-2


def test_iso8608_welch_psd_within_10_percent_in_every_octave_band():
    # 8 seeds of a 1 km class C road, Welch with 100 m Hann segments (resolution 0.01 cycles/m,
    # fine enough that leakage of the n^-2 slope stays out of the lowest band). The band powers
    # of the mean estimate vs the integral of the class curve over the same bins: the required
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
    p.write_text(
        "# laser profilometer, synthetic\nheight_mm,distance_m,quality\n"
        "1.0,10.0,1\n2.0,10.5,1\n-1.0,11.0,1\n0.5,11.5,1\n"
    )
    road = read_road(p)
    assert road.length == pytest.approx(1.5)  # shifted to start at 0
    assert road.height(0.5) == pytest.approx(0.002)


@pytest.mark.parametrize(
    "text,match",
    [
        ("distance_m,height\n0,1\n1,2\n2,3\n3,4\n", r"bad\.csv: missing column\(s\) height_mm"),
        ("distance_m,height_mm\n0,1\n1,nan\n2,3\n3,4\n", r"bad\.csv: row 2 .*height_mm = 'nan' is not a finite"),
        ("distance_m,height_mm\n0,1\n1,2\n1,3\n3,4\n", r"bad\.csv: distance_m not strictly increasing at row 3"),
        ("distance_m,height_mm\n0,1\n1,2\n", r"bad\.csv: 2 data row\(s\); at least 4"),
        # two tracks: both columns needed, not beside height_mm; the row checks as for one track
        ("distance_m,left_mm\n0,1\n1,2\n2,3\n3,4\n", r"bad\.csv: missing column\(s\) right_mm"),
        (
            "distance_m,height_mm,left_mm,right_mm\n0,1,1,1\n1,2,2,2\n2,3,3,3\n3,4,4,4\n",
            r"bad\.csv: both height_mm and left_mm, right_mm",
        ),
        ("distance_m,left_mm,right_mm\n0,1,1\n1,2,nan\n2,3,3\n3,4,4\n", r"bad\.csv: row 2 .*right_mm = 'nan'"),
        ("distance_m,left_mm,right_mm\n0,1,1\n1,2,2\n1,3,3\n3,4,4\n", r"distance_m not strictly increasing at row 3"),
    ],
)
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


# -- roads of two tracks ------------------------------------------------------------------------------


def test_one_track_road_unchanged_by_the_two_track_option():
    # the one-track synthesis before two tracks existed gave these heights [m] for class C, 200 m, seed 1
    # (the same draws and the same FFT: equal to the last bit)
    road = iso8608("C", 200.0, seed=1)
    assert road.elevation[[0, 1, 1000, 2500, 4000]].tolist() == [
        -0.0062259945801918385,
        -0.006291847571253967,
        -0.0005792920730181598,
        0.00021457272421344941,
        -0.004953257269653645,
    ]
    assert road.n_tracks == 1 and road.track_width is None and road.elevation.shape == (4001,)
    assert isinstance(road.excitation(10.0), Sampled)
    assert list(road.to_pandas().columns) == ["distance_m", "height_mm"]
    two = iso8608("C", 200.0, seed=1, tracks=2)
    # the left track is the one-track road of the same seed (its phases are drawn first), to the bit
    assert np.array_equal(two.elevation[0], road.elevation)
    assert np.array_equal(two.track(0).height(np.linspace(0, 200, 333)), road.height(np.linspace(0, 200, 333)))


def test_isotropic_coherence_is_the_kamash_robson_integral():
    # independent formulation: rho(n) = int (n^2+m^2)^(-3/2) cos(2 pi m B) dm / int (n^2+m^2)^(-3/2) dm, the
    # cross-spectrum of two tracks B apart on an isotropic surface whose track PSD is ~ n^-2, by quadrature
    from scipy.integrate import quad

    B = 1.6
    for n in (0.005, 0.03, 0.1, 0.2, 0.5):
        num = quad(lambda m, n=n: (n * n + m * m) ** -1.5, 0, np.inf, weight="cos", wvar=2 * np.pi * B)[0]
        den = quad(lambda m, n=n: (n * n + m * m) ** -1.5, 0, np.inf)[0]  # = 1/n^2
        assert isotropic_coherence(n, B) == pytest.approx(num / den, rel=1e-7, abs=1e-10), n
    # limits: 1 at n -> 0 (beta K1(beta) -> 1), and a function of n B only
    assert isotropic_coherence(0.0, B) == 1.0 and isotropic_coherence(1e-9, B) == pytest.approx(1.0, abs=1e-15)
    assert isotropic_coherence(0.2, 0.8) == pytest.approx(float(isotropic_coherence(0.1, 1.6)), rel=1e-14)
    with pytest.raises(ValueError, match="track_width = 0"):
        isotropic_coherence(0.1, 0.0)


def test_two_track_synthesis_shares_rho_of_every_left_line():
    # exact, any seed: on the synthesis grid the right line is rho_k (left line) + sqrt(1 - rho_k^2) a_k e^(i psi_k),
    # so |R_k - rho_k L_k| = sqrt(1 - rho_k^2) |L_k| line by line (to the FFT's rounding)
    step, B = 0.1, 1.3
    road = iso8608("B", 400.0, step=step, seed=11, tracks=2, track_width=B)
    left, right = (np.fft.rfft(h) for h in road.elevation)
    n = np.fft.rfftfreq(road.elevation.shape[1], step)
    rho = isotropic_coherence(n, B)
    big = np.abs(left) > 1e-6 * np.abs(left).max()
    assert big.sum() > 1000
    assert np.allclose(np.abs(right - rho * left)[big], (np.sqrt(1 - rho**2) * np.abs(left))[big], rtol=1e-8)
    assert np.all(np.abs(right[~big]) < 1e-6 * np.abs(left).max())  # outside the band: nothing in either


@pytest.fixture(scope="module")
def long_two_track_road():
    # 50 km of class C at 0.1 m (500k samples per track): 200 m Welch segments give 499 segments (50 % overlap)
    # at a resolution of 0.005 cycles/m, and every 0.005 cycles/m holds 250 lines of the synthesis
    return iso8608("C", 50_000.0, step=0.1, seed=3, tracks=2, track_width=1.6)


def test_two_track_psd_of_each_track_is_the_class(long_two_track_road):
    # Welch (200 m Hann segments) of each track against the class curve, octave band powers. The left track
    # has exact line amplitudes; the right track's line powers are random (mean a_k^2, the common and the
    # independent part add with random phase) -- over the 1000 lines of the narrowest band the band power
    # scatters by ~ 1/sqrt(1000) = 3 %; the Hann window leaks the steep n^-2 slope into 0.02-0.04 cycles/m
    # by a few % on both tracks: 10 % as the one-track test (measured: left <= 4.0 % in 0.02-0.04 and
    # <= 1.0 % above, right <= 2.3 %).
    road, step = long_two_track_road, 0.1
    for track in (0, 1):
        n, s = welch(road.elevation[track], fs=1 / step, nperseg=2000, window="hann")
        for lo, hi in zip([0.02, 0.04, 0.08, 0.16, 0.32, 0.64, 1.28], [0.04, 0.08, 0.16, 0.32, 0.64, 1.28, 2.56]):
            m = (n >= lo) & (n < hi)
            ratio = np.trapezoid(s[m], n[m]) / np.trapezoid(iso8608_psd("C", n[m]), n[m])
            assert abs(ratio - 1) < 0.10, (track, lo, hi, ratio)


def test_two_track_coherence_is_the_isotropic_model(long_two_track_road):
    # scipy.signal.coherence (magnitude-squared, 499 segments of 200 m) against rho^2, octave-band means.
    # Error budget of a band mean of rho^2: the spread of the synthesis, ~ 2 rho sqrt(1-rho^2)/sqrt(2 L dn)
    # <= 0.006 for L = 50 km, dn >= 0.02 cycles/m; the estimator's bias ~ (1 - rho^2)^2 / 499 = 0.002 where
    # rho -> 0; the Hann resolution (0.005 cycles/m) on the slope of rho^2, < 0.003 at 0.02 cycles/m.
    # 0.02 is three times that budget (measured: |error| <= 0.0051 on this road, <= 0.012 over 6 other seeds).
    road, step, B = long_two_track_road, 0.1, 1.6
    n, c = coherence(*road.elevation, fs=1 / step, nperseg=2000)
    _, p_lr = csd(*road.elevation, fs=1 / step, nperseg=2000)
    _, p_ll = welch(road.elevation[0], fs=1 / step, nperseg=2000)
    _, p_rr = welch(road.elevation[1], fs=1 / step, nperseg=2000)
    rho = isotropic_coherence(n, B)
    for lo, hi in [(0.02, 0.04), (0.04, 0.08), (0.08, 0.16), (0.16, 0.32), (0.32, 0.64)]:
        m = (n >= lo) & (n < hi)
        assert abs(c[m].mean() - (rho[m] ** 2).mean()) < 0.02, (lo, hi, c[m].mean(), (rho[m] ** 2).mean())
        # the sign too (|.|^2 cannot see it): the normalised real cross-spectrum is rho, the imaginary ~ 0
        # (no phase between the tracks of an isotropic surface); the same budget without the 1/K bias
        q = p_lr[m] / np.sqrt(p_ll[m] * p_rr[m])
        assert abs(q.real.mean() - rho[m].mean()) < 0.02 and abs(q.imag.mean()) < 0.02, (lo, hi)
    # well beyond n B = 1 the tracks are independent
    assert c[(n > 1.0) & (n < 2.0)].mean() < 0.01


def test_two_track_road_excitation_height_and_errors():
    road = iso8608("B", 60.0, seed=2, tracks=2, track_width=1.5)
    assert road.n_tracks == 2 and road.track_width == 1.5 and road.elevation.shape == (2, 1201)
    assert "two tracks 1.5 m apart" in road.name
    v, x = 20.0, np.linspace(0, 60, 501)
    exc = road.excitation(v)
    assert isinstance(exc, Tracks) and len(exc.tracks) == 2
    for j in (0, 1):
        # the same cubic spline in x and in t = x / v, per track (to rounding)
        assert np.allclose(exc.at(x / v, track=j), road.height(x, track=j), rtol=0, atol=1e-12)
        assert np.allclose(road.height(x)[j], road.height(x, track=j), rtol=0, atol=0)
        assert np.array_equal(road.track(j).elevation, road.elevation[j])
    assert not np.allclose(road.elevation[0], road.elevation[1])
    # the range of the excitation spans both tracks (samples and turning points of both splines)
    ranges = [t.range for t in exc.tracks]
    assert exc.range == (min(r[0] for r in ranges), max(r[1] for r in ranges))
    assert exc.range[0] <= road.elevation.min() and exc.range[1] >= road.elevation.max()
    with pytest.raises(ValueError, match="track = 2"):
        road.height(1.0, track=2)
    with pytest.raises(ValueError, match="tracks = 3: expected 1 or 2"):
        iso8608("B", 60.0, tracks=3)
    with pytest.raises(ValueError, match="track_width = 0 m"):
        iso8608("B", 60.0, tracks=2, track_width=0.0)
    with pytest.raises(ValueError, match="3 tracks: expected 1 or 2"):
        SampledRoad(np.arange(5.0), np.zeros((3, 5)))


def test_two_track_road_file_round_trip(tmp_path):
    road = iso8608("C", 30.0, step=0.1, seed=2, tracks=2)
    p = tmp_path / "road2.csv"
    write_road(road, p)
    assert p.read_text().startswith(
        "# ISO 8608 class C, seed 2, two tracks 1.6 m apart (isotropic)\ndistance_m,left_mm,right_mm\n"
    )
    back = read_road(p)
    # 9 significant digits in the file
    assert back.n_tracks == 2 and back.track_width is None  # the width is not in the file
    assert np.allclose(back.distance, road.distance, rtol=1e-8, atol=1e-12)
    assert np.allclose(back.elevation, road.elevation, rtol=1e-8, atol=1e-14)
    assert list(back.to_pandas().columns) == ["distance_m", "left_mm", "right_mm"]
    assert isinstance(back.excitation(10.0), Tracks)


def test_two_track_road_file_gap_check(tmp_path):
    # the gap check of one-track files holds for two tracks: MAX_GAP_STEPS median steps pass, more do not
    def write(name, gap):
        x = np.concatenate((np.arange(100) * 0.05, 4.95 + gap * 0.05 + np.arange(100) * 0.05))
        p = tmp_path / name
        p.write_text("distance_m,left_mm,right_mm\n" + "".join(f"{v:.6f},1,2\n" for v in x))
        return p

    assert read_road(write("ok.csv", MAX_GAP_STEPS)).n_tracks == 2
    with pytest.raises(RecordError, match=r"bad\.csv: a gap of"):
        read_road(write("bad.csv", MAX_GAP_STEPS + 1))
