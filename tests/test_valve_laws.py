"""The valve laws against closed forms (docs/model.md, section 4; paper eqs. (14)-(16), (23))."""

import math

import pytest

from airspring.physics.gas import critical_pressure_ratio
from airspring.physics.valves import (
    LINEAR,
    ORIFICE,
    PRESSURE_LIMITING,
    orifice_mass_flow,
    outflow_function,
    pressure_limiting_area,
    valve_mass_flow,
)

K, R = 1.4, 287.05
PU, TU, AREA, ALPHA, PILAM = 9e5, 293.15, 4e-6, 0.85, 0.999


def test_critical_ratio_of_air():
    # (2/2.4)^3.5 = 0.528282 (textbook value 0.528 quoted in the paper)
    assert critical_pressure_ratio(K) == pytest.approx(0.5282817877, rel=1e-9)


def test_choked_flow_equals_closed_form():
    # Choked: mdot = alpha A p_u sqrt(kappa/(R T_u)) (2/(kappa+1))^((kappa+1)/(2(kappa-1))), independent of p_d.
    closed = ALPHA * AREA * PU * math.sqrt(K / (R * TU)) * (2 / (K + 1)) ** ((K + 1) / (2 * (K - 1)))
    for pd in (0.0, 1e5, 0.3 * PU, 0.5 * PU, critical_pressure_ratio(K) * PU):
        assert orifice_mass_flow(PU, TU, pd, AREA, ALPHA, K, R, PILAM) == pytest.approx(closed, rel=1e-12)


def test_subsonic_flow_equals_saint_venant_wantzel():
    # Subsonic: mdot = alpha A p_u sqrt(2 kappa/((kappa-1) R T_u) (pi^(2/k) - pi^((k+1)/k)))
    pi = 0.8
    closed = ALPHA * AREA * PU * math.sqrt(2 * K / ((K - 1) * R * TU) * (pi ** (2 / K) - pi ** ((K + 1) / K)))
    assert orifice_mass_flow(PU, TU, pi * PU, AREA, ALPHA, K, R, PILAM) == pytest.approx(closed, rel=1e-12)


def test_outflow_function_is_continuous_and_flat_at_the_choke():
    pic = critical_pressure_ratio(K)
    a, b = outflow_function(pic * (1 - 1e-9), K), outflow_function(pic * (1 + 1e-9), K)
    assert a == pytest.approx(b, rel=1e-12)  # psi has its maximum at pi*: C1 there


def test_laminar_region_is_continuous_and_linear():
    below = orifice_mass_flow(PU, TU, PU * (PILAM - 1e-12), AREA, ALPHA, K, R, PILAM)
    at = orifice_mass_flow(PU, TU, PU * PILAM, AREA, ALPHA, K, R, PILAM)
    assert below == pytest.approx(at, rel=1e-8)
    # linear in (1 - pi) above pi_lam: half the distance to 1 gives half the flow
    half = orifice_mass_flow(PU, TU, PU * (1 - (1 - PILAM) / 2), AREA, ALPHA, K, R, PILAM)
    assert half == pytest.approx(at / 2, rel=1e-9)
    assert orifice_mass_flow(PU, TU, PU, AREA, ALPHA, K, R, PILAM) == 0.0


def test_flow_reversal_has_finite_equal_slopes():
    # Signed flow through p_i = p +- dp: antisymmetric, slope d mdot/d dp finite and the same on both sides.
    args = (AREA, ALPHA, PILAM, 0.0, 0.0, 0.0, 0.0, 0.0)
    p = PU
    slopes = []
    for dp in (1e-3, 1e-1, 10.0):
        plus = valve_mass_flow(ORIFICE, *args, p + dp, TU, p, TU, K, R)
        minus = valve_mass_flow(ORIFICE, *args, p - dp, TU, p, TU, K, R)
        assert plus == pytest.approx(-minus, rel=2e-4 * max(dp / 10.0, 1e-6) + 1e-6)
        slopes.append(plus / dp)
    # laminar slope: mdot(pi_lam)/((1 - pi_lam) p_u), finite (the raw nozzle law would diverge)
    expected = orifice_mass_flow(p, TU, PILAM * p, AREA, ALPHA, K, R, PILAM) / ((1 - PILAM) * p)
    assert slopes == pytest.approx([expected] * 3, rel=2e-5)


def test_linear_valve_law():
    g = 3e-9
    assert valve_mass_flow(LINEAR, 0, 1, 0.999, g, 0, 0, 0, 0, 9e5, 300.0, 8e5, 280.0, K, R) == pytest.approx(g * 1e5)


@pytest.mark.parametrize("dp, expected", [(0.5e5, 1e-7), (1.5e5, 1e-7 + 2e-11 * 0.5e5), (10e5, 1e-7 + 5e-6)])
def test_pressure_limiting_area(dp, expected):
    # A = A_leak + min(A_max, s max(0, dp - dp_open)), dp_open = 1 bar, s = 2e-11 m^2/Pa, A_max = 5 mm^2
    assert pressure_limiting_area(dp, 1e5, 2e-11, 5e-6, 1e-7) == pytest.approx(expected, rel=1e-12)


def test_pressure_limiting_valve_uses_the_open_area():
    args = (0.0, ALPHA, PILAM, 0.0, 1e5, 2e-11, 5e-6, 1e-7)
    m = valve_mass_flow(PRESSURE_LIMITING, *args, 6e5, TU, 4e5, TU, K, R)
    area = 1e-7 + 2e-11 * 1e5
    assert m == pytest.approx(orifice_mass_flow(6e5, TU, 4e5, area, ALPHA, K, R, PILAM), rel=1e-12)
