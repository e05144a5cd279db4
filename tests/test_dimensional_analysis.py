"""Dimensional-analysis laws (paper eqs. (19)-(23), docs/model.md section 10) measured on the simulated nonlinear model.

The tuning frequency f0 is located as the maximum of W_d over frequency (golden section on log f,
to 0.1 %) on the adiabatic reference LFD (h = 0, as in the dimensional analysis). These are
checks the model must pass; the model itself takes no shortcut from them.
"""

import math

import numpy as np
import pytest

from airspring.analysis.scaling import fit_power_law, tuning_frequency_law
from airspring.analysis.tuning import tuning_point
from airspring.physics.valves import PressureLimitingValve
from helpers_models import c0_closed, cinf_closed, reference

#: adiabatic models (the paper's linear theory): the cycle at the gas's energy at rest -- without a heat
#: path no periodic state exists, the dissipated work stays in the gas
FIXED = "fixed_energy"

AMPLITUDES = (1e-3, 2e-3, 4e-3)
AREAS = (2e-6, 4e-6, 8e-6)


def zener_wd_max(a):
    return math.pi / 2 * (cinf_closed() - c0_closed()) * a * a  # eq. (6)


@pytest.fixture(scope="module")
def orifice_points():
    return {
        (area, a): tuning_point(reference(h=0.0, area=area), a, protocol=FIXED)
        for area in AREAS
        for a in AMPLITUDES
        if area == 4e-6 or a == 1e-3
    }


def test_tuning_frequency_is_proportional_to_the_valve_area(orifice_points):
    # eq. (22): f0 ∝ alpha A_b a0 / sqrt(dV V); measured exponent 1 within 1 %
    f = [orifice_points[(area, 1e-3)].frequency for area in AREAS]
    exponent, _ = fit_power_law(AREAS, f)
    assert exponent == pytest.approx(1.0, abs=0.01)


def test_small_excitations_move_the_damping_to_higher_frequencies(orifice_points):
    # the turbulent orifice: conductance ~ 1/sqrt(dp) ~ amplitude^-1/2, so f0 ∝ amplitude^-1/2 (eq. (22))
    f = [orifice_points[(4e-6, a)].frequency for a in AMPLITUDES]
    exponent, _ = fit_power_law(AMPLITUDES, f)
    assert exponent == pytest.approx(-0.5, abs=0.02)
    assert f[0] > f[1] > f[2]


def test_dissipation_maximum_is_just_below_zener_and_independent_of_area(orifice_points):
    # eq. (20): W_d,max ∝ p0 dV^2 / V, independent of the valve area; 85 %..102 % of the Zener value (6)
    for (_area, a), tp in orifice_points.items():
        assert tp.converged
        assert 0.85 < tp.wd / zener_wd_max(a) < 1.02
    wd = [orifice_points[(area, 1e-3)].wd for area in AREAS]
    assert np.ptp(wd) / np.mean(wd) < 1e-3
    # ... and it grows with the square of the displacement volume (amplitude)
    exponent, _ = fit_power_law(AMPLITUDES, [orifice_points[(4e-6, a)].wd for a in AMPLITUDES])
    assert exponent == pytest.approx(2.0, abs=0.02)


def test_tuning_frequency_law_estimate(orifice_points):
    # the law of analysis.scaling (describing-function constant) predicts the simulated f0 within 5 %
    for (area, a), tp in orifice_points.items():
        assert tp.frequency == pytest.approx(tuning_frequency_law(reference(h=0.0, area=area), a), rel=0.05)


def test_pressure_limiting_valve():
    # eq. (23): f0 ∝ s (area resilience), W_d,max unchanged (just below Zener). The simulation also
    # shows f0 rising with the amplitude (about a^0.5), which the paper's f0 ∝ s p0 a0 does not state:
    # the valve opens further at larger pressure differences.
    res = (2e-11, 4e-11, 8e-11)
    pts = {}
    for s in res:
        for a in (1e-3, 2e-3):
            v = PressureLimitingValve(
                between=("upper", "lower"), opening_pressure=0.0, area_resilience=s, max_area=1e-3, leak_area=1e-8
            )
            pts[(s, a)] = tuning_point(reference(h=0.0, valve=v), a, f_lo=1e-2, f_hi=1e3, protocol=FIXED)
    exponent, _ = fit_power_law(res, [pts[(s, 1e-3)].frequency for s in res])
    assert exponent == pytest.approx(1.0, abs=0.02)
    for (_s, a), tp in pts.items():
        assert tp.converged
        assert 0.85 < tp.wd / zener_wd_max(a) < 1.02
    for s in res:
        ratio = pts[(s, 2e-3)].frequency / pts[(s, 1e-3)].frequency
        assert 1.3 < ratio < 1.5  # ~ sqrt(2)
