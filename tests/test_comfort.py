"""ISO 2631-1 frequency weightings: the standard's table, the digital filter, the weighted rms."""

import numpy as np
import pytest
from scipy import signal

from airspring.vehicle.comfort import psd, weighted_rms, weighting, weighting_filter

# ISO 2631-1:1997 Table 3: the weighting factors x 1000 at the nominal one-third-octave
# frequencies 0.1 ... 400 Hz, as printed (3 significant digits).
NOMINAL_HZ = [
    0.1,
    0.125,
    0.16,
    0.2,
    0.25,
    0.315,
    0.4,
    0.5,
    0.63,
    0.8,
    1,
    1.25,
    1.6,
    2,
    2.5,
    3.15,
    4,
    5,
    6.3,
    8,
    10,
    12.5,
    16,
    20,
    25,
    31.5,
    40,
    50,
    63,
    80,
    100,
    125,
    160,
    200,
    250,
    315,
    400,
]
TABLE = {
    "Wk": [
        "31.2",
        "48.6",
        "79.0",
        "121",
        "182",
        "263",
        "352",
        "418",
        "459",
        "477",
        "482",
        "484",
        "494",
        "531",
        "631",
        "804",
        "967",
        "1039",
        "1054",
        "1036",
        "988",
        "902",
        "768",
        "636",
        "513",
        "405",
        "314",
        "246",
        "186",
        "132",
        "88.7",
        "54.0",
        "28.5",
        "15.2",
        "7.90",
        "3.98",
        "1.95",
    ],
    "Wd": [
        "62.4",
        "97.3",
        "158",
        "243",
        "365",
        "530",
        "713",
        "853",
        "944",
        "992",
        "1011",
        "1008",
        "968",
        "890",
        "776",
        "642",
        "512",
        "409",
        "323",
        "253",
        "212",
        "161",
        "125",
        "100",
        "80.0",
        "63.2",
        "49.4",
        "38.8",
        "29.5",
        "21.1",
        "14.1",
        "8.63",
        "4.55",
        "2.43",
        "1.26",
        "0.64",
        "0.31",
    ],
}
# The Wd entry at 10 Hz is printed 212; the standard's own filter formulas (Annex A) give 201.7
# there (above f4 = 2 Hz, W_d ~ f4/f = 0.2), and the neighbours 253 at 8 Hz and 161 at 12.5 Hz
# follow the formulas to 0.1 %: a known misprint of Table 3, checked against the formula instead.
MISPRINTS = {("Wd", 10): 201.7}


def _half_digit(text: str) -> float:
    """Half a unit of the last printed digit of a table entry."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0**-decimals


@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_weighting_reproduces_iso2631_table(name):
    got = 1000 * weighting(name, NOMINAL_HZ)
    for f, text, g in zip(NOMINAL_HZ, TABLE[name], got):
        expected = MISPRINTS.get((name, f), float(text))
        # the table rounds to its last printed digit; 0.1 % more for the standard's own rounding
        # of the filter parameters (Wk at 0.2 Hz: 120.77 printed as 121)
        tol = (_half_digit(text) if (name, f) not in MISPRINTS else 0.05) + 1e-3 * expected
        assert abs(g - expected) <= tol, (name, f, g, expected)


def test_weighting_limits():
    # the closed forms far below f1 (all other factors at their DC gain, relative corrections
    # of order f/f1 = 2.5e-3 and smaller): W_d ~ (f/f1)^2, W_k ~ (f5/f6)^2 (f/f1)^2
    f = 1e-3
    assert weighting("Wd", f) == pytest.approx((f / 0.4) ** 2, rel=1e-4)
    assert weighting("Wk", f) == pytest.approx((2.37 / 3.35) ** 2 * (f / 0.4) ** 2, rel=1e-4)
    # far above f2 = 100 Hz: W_d ~ (f4^2/f3) f2^2 / f^3
    f = 1e5
    assert weighting("Wd", f) == pytest.approx(2.0**2 / 2.0 * 100.0**2 / f**3, rel=1e-4)


def test_unknown_weighting_did_you_mean():
    with pytest.raises(ValueError, match=r"unknown frequency weighting 'wk'.*did you mean 'Wk'"):
        weighting("wk", 5.0)
    with pytest.raises(ValueError, match="expected one of 'Wk', 'Wd'"):
        weighting_filter("Wb", 500.0)


@pytest.mark.parametrize("fs", [100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0, 10000.0])
@pytest.mark.parametrize("name", ["Wk", "Wd"])
def test_digital_filter_matches_analog_gain(name, fs):
    # the accuracy stated in weighting_filter's docstring
    f = np.logspace(-1, np.log10(min(fs / 20, 100.0)), 200)
    _, h = signal.sosfreqz(weighting_filter(name, fs), worN=f, fs=fs)
    assert np.max(np.abs(np.abs(h) / weighting(name, f) - 1)) < 0.01
    f = np.logspace(-1, np.log10(fs / 10), 200)
    _, h = signal.sosfreqz(weighting_filter(name, fs), worN=f, fs=fs)
    assert np.max(np.abs(np.abs(h) - weighting(name, f))) < 0.015


@pytest.mark.parametrize("name,f", [("Wk", 1.0), ("Wk", 6.3), ("Wk", 20.0), ("Wd", 2.0), ("Wd", 8.0)])
def test_weighted_rms_of_a_sine(name, f):
    fs = 500.0
    t = np.arange(0, 120, 1 / fs)
    a = 3.0 * np.sin(2 * np.pi * f * t)
    # steady state of a linear filter: gain |W(f)| on the rms 3/sqrt2. The filter starts at rest;
    # its transient (slowest pole 0.4 Hz, decay ~1 s) over a 120 s record and the digital gain
    # (< 1 % below fs/20, above) bound the difference: 1.5 %
    assert weighted_rms(a, fs, name) == pytest.approx(weighting(name, f) * 3 / np.sqrt(2), rel=0.015)


def test_weighted_rms_rejects_bad_signal():
    with pytest.raises(ValueError, match="finite"):
        weighted_rms([0.0, np.nan, 1.0], 100.0)


def test_psd_integrates_to_the_variance():
    x = np.random.default_rng(3).normal(0.0, 2.0, 40000)
    f, s = psd(x, 200.0)
    # Parseval with a Hann window: the integral of the one-sided density is the variance (4),
    # up to the sampling error of 40000 samples (~1 %)
    assert np.trapezoid(s, f) == pytest.approx(np.var(x), rel=0.02)
