"""``check_validity``: every reason a result cannot be physical, on hand-made loops."""

from __future__ import annotations

import numpy as np
import pytest

from airspring.analysis.thermal import MAX_TEMPERATURE, check_validity, thermal_balance, wd_roundoff
from helpers_models import reference

N = 16


def _check(model, t=(300.0, 300.0), p=(9e5, 9e5), masses=(), wd=1.0, periodic=True, **kw):
    temperature = np.tile(np.asarray(t, float), (N, 1))
    pressure = np.tile(np.asarray(p, float), (N, 1))
    return check_validity(
        model,
        temperature=temperature,
        pressure=pressure,
        mean_temperature=temperature.mean(axis=0),
        masses=masses,
        wd_parts={"": wd, "_gas": wd, "_bellows": 0.0},
        roundoff=1e-6,
        periodic=periodic,
        **kw,
    )


@pytest.fixture(scope="module")
def model():
    return reference()


def test_a_plausible_loop_is_valid(model):
    assert _check(model) == (True, "")


@pytest.mark.parametrize(
    "kw, reason",
    [
        ({"t": (300.0, -1.0)}, "chamber 'lower': temperature -1 K"),
        ({"t": (300.0, 0.0)}, "chamber 'lower': temperature 0 K"),
        ({"p": (-5.0, 9e5)}, "chamber 'upper': temperature 300 K, pressure -5 Pa"),
        ({"t": (np.nan, 300.0)}, "chamber 'upper': non-finite temperature or pressure"),
        ({"masses": (np.array([1e-3, -1e-6]),)}, "chamber 'lower': negative mass -1e-06 kg"),
        ({"wd": -1e-3}, "W_d = -0.001 J < 0 beyond round-off"),
        ({"t": (430.0, 300.0)}, "chamber 'upper': mean gas temperature 430 K above the bound 423.1 K (150 degC)"),
        ({"t": (250.0, 250.0)}, "wall-weighted mean gas temperature 250 K below the ambient 293.1 K"),
    ],
)
def test_invalid(model, kw, reason):
    valid, why = _check(model, **kw)
    assert not valid and reason in why


def test_round_off_and_bounds(model):
    assert _check(model, wd=-0.5e-6)[0]  # within the round-off: valid
    assert _check(model, t=(430.0, 300.0), max_temperature=450.0)[0]
    assert _check(model, t=(250.0, 250.0), periodic=False)[0]  # from rest, not a periodic state: no balance
    assert MAX_TEMPERATURE == pytest.approx(273.15 + 150.0)
    # 4 zhat |F|max bounds the integral of |F zdot| over the period: the scale of the W_d quadrature
    assert wd_roundoff(1e-3, 6400.0) == pytest.approx(1e-6 * 4 * 1e-3 * 6400.0)


def test_thermal_balance_needs_whole_cycles(model):
    with pytest.raises(ValueError, match=r"cycles = 2: expected a whole number of at least 3"):
        thermal_balance(model, 1e-3, 1.0, cycles=2)
    with pytest.raises(ValueError, match=r"cycles = 3.5"):
        thermal_balance(model, 1e-3, 1.0, cycles=3.5)
