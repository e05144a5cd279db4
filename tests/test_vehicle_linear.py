"""The quarter car in the linear limit: the periodic steady state against the exact two-mass formulas.

An LFD with a linear valve and wall heat transfer (so that the periodic state is a true thermal
balance), levelled on the body, under a 0.01 mm harmonic road: body, wheel and stroke
transmissibilities and the wheel-load ratio must equal the quarter-car formulas with the LFD's
complex stiffness K(f) from ``analysis.linear.complex_stiffness``
(:func:`airspring.vehicle.linear_response`).
"""

import numpy as np
import pytest

from airspring.physics.elements import Damper, Maxwell, Spring
from airspring.physics.valves import LinearValve
from airspring.vehicle import QuarterCar, linear_response, response
from helpers_models import reference

AMPLITUDE = 1e-5  # 0.01 mm road
FREQS = np.geomspace(0.5, 30.0, 9)


def _car(elements=(), tire_damping=0.0):
    lfd = reference(h=20.0, valve=LinearValve(between=("upper", "lower"), conductance=3e-9), elements=elements)
    return QuarterCar.levelled(lfd, body_mass=600.0, wheel_mass=55.0, tire_stiffness=2.8e5, tire_damping=tire_damping)


@pytest.mark.parametrize(
    "elements, tire_damping",
    [((), 0.0), ((Spring(5e3), Maxwell((4e3,), (0.01,)), Damper(300.0)), 150.0)],
    ids=["gas only", "spring+maxwell+damper, damped tire"],
)
def test_linear_limit_matches_the_two_mass_formulas(elements, tire_damping):
    car = _car(elements, tire_damping)
    table = response(car, [AMPLITUDE], FREQS, workers=1, progress=False).table
    assert table["converged"].all()
    lin = linear_response(car, FREQS)
    # 0.2 %: the nonlinearity at 0.01 mm is ~ z/L ~ 1e-4 (L ~ 75 mm of chamber length) and the
    # integration/shooting error ~1e-6 relative; a sign or coupling error is O(1)
    for col, key in (("body_gain", "body"), ("wheel_gain", "wheel"), ("stroke_gain", "stroke")):
        np.testing.assert_allclose(table[col], np.abs(lin[key]), rtol=2e-3, err_msg=col)
    np.testing.assert_allclose(
        table["wheel_load_ratio"], np.abs(lin["tire_force"]) * AMPLITUDE / car.static_wheel_load, rtol=2e-3
    )
    np.testing.assert_allclose(
        table["body_accel_m_s2"], (2 * np.pi * FREQS) ** 2 * np.abs(lin["body"]) * AMPLITUDE, rtol=2e-3
    )


def test_linear_response_limits():
    # below the body mode everything follows the road; far above it the body stays still and the
    # wheel-hop mode sqrt((k_t + K)/m) lies between
    car = _car()
    lin = linear_response(car, [1e-3, 200.0])
    # at 1 mHz the deviation from 1 is omega^2 M / K ~ 1e-6
    assert abs(lin["body"][0]) == pytest.approx(1.0, rel=1e-5)
    assert abs(lin["wheel"][0]) == pytest.approx(1.0, rel=1e-5)
    assert abs(lin["body"][1]) < 1e-3
