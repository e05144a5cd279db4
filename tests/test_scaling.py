"""Dimensional-analysis laws (airspring.analysis.scaling), eqs. (19)-(23).

Reference two-chamber LFD as in test_linear.py (kappa 1.4, p0 9 bar, A = (200, -120) cm^2,
V = (1.5, 1.5) L, orifice 4 mm^2). The laws carry constants derived from the describing function
(square-root law); they are compared with the describing-function fixed point evaluated with the
full valve law, which differs by the laminar core and by compressibility (explained per test).
"""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from airspring import LFD
from airspring.analysis import linear as L
from airspring.analysis import scaling as S
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import OrificeValve, PressureLimitingValve

KAPPA, R, P0, PA, T0 = 1.4, 287.05, 9e5, 1e5, 293.15
C = AreaTable.constant


def model(valve=None, v=(1.5e-3, 1.5e-3), a=(0.02, -0.012), at=None, p0=P0, t0=T0):
    at = a if at is None else at
    ch = [Chamber("upper", v[0], C(a[0]), C(at[0]), 0.08), Chamber("lower", v[1], C(a[1]), C(at[1]), 0.08)]
    valve = OrificeValve(("upper", "lower"), area=4e-6) if valve is None else valve
    return LFD(ch, [valve], ambient_pressure=PA, initial_pressure=p0, initial_temperature=t0)


def plv_model(s=1e-10, **kw):
    return model(PressureLimitingValve(("upper", "lower"), area_resilience=s, max_area=1.0), **kw)


def test_describing_function_gain():
    for n in (0.0, 0.5, 1.0, 1.5, 2.0):
        quad = (
            2 / math.pi * integrate.quad(lambda t, n=n: math.sin(t) ** (n + 1), 0, math.pi, epsabs=0, epsrel=1e-13)[0]
        )
        assert S.describing_function_gain(n) == pytest.approx(quad, rel=1e-12)
    assert S.describing_function_gain(0.0) == pytest.approx(4 / math.pi, rel=1e-12)  # relay
    assert S.describing_function_gain(1.0) == pytest.approx(1.0, rel=1e-12)
    assert S.ORIFICE_LAW_CONSTANT == pytest.approx(0.29787, rel=1e-4)
    assert S.PRESSURE_LIMITING_LAW_CONSTANT == pytest.approx(0.17324, rel=1e-4)


def test_displacement_volume():
    m = model()
    # excess volume of the upper chamber over the common compression: a (A1 V2 - A2 V1)/V
    assert S.displacement_volume(m, 1e-3) == pytest.approx(1e-3 * (0.02 * 1.5e-3 + 0.012 * 1.5e-3) / 3e-3, rel=1e-12)
    assert S.displacement_volume(m, 1e-3) == pytest.approx(1.6e-5, rel=1e-12)
    assert S.displacement_volume(m, 1e-3, kind="sum") == pytest.approx(3.2e-5, rel=1e-12)
    v, a = (1.1e-3, 2.3e-3), (0.021, -0.009)
    m2 = model(v=v, a=a)
    assert S.displacement_volume(m2, 2e-3) == pytest.approx(2e-3 * (a[0] * v[1] - a[1] * v[0]) / sum(v), rel=1e-12)
    assert S.reduced_volume(m2) == pytest.approx(v[0] * v[1] / sum(v), rel=1e-12)
    with pytest.raises(ValueError):
        S.displacement_volume(m, 1e-3, kind="other")


def test_wd_max_law_is_the_zener_value():
    v, a, at = (1.1e-3, 2.3e-3), (0.021, -0.009), (0.019, -0.010)
    m, amp = model(v=v, a=a, at=at), 2e-3
    model_md = (
        math.pi
        / 2
        * KAPPA
        * P0
        * amp**2
        * (at[0] * v[1] - at[1] * v[0])
        * (a[0] * v[1] - a[1] * v[0])
        / (v[0] * v[1] * sum(v))
    )
    assert S.wd_max_law(m, amp) == pytest.approx(model_md, rel=1e-12)
    assert S.wd_max_law(m, amp) == pytest.approx(L.zener(m).wd_max(amp), rel=1e-12)
    # W_d,max = (pi/2) kappa p0 dV^2 / V' (A_T = A); equal volumes: the paper's dV = a sum|A_i| with V
    m = model()
    dv, dvs = S.displacement_volume(m, amp), S.displacement_volume(m, amp, kind="sum")
    assert S.wd_max_law(m, amp) == pytest.approx(math.pi / 2 * KAPPA * P0 * dv**2 / S.reduced_volume(m), rel=1e-12)
    assert S.wd_max_law(m, amp) == pytest.approx(math.pi / 2 * KAPPA * P0 * dvs**2 / 3e-3, rel=1e-12)
    # independent of the valve: the same for a pressure-limiting valve (eq. (23))
    assert S.wd_max_law(plv_model(), amp) == pytest.approx(S.wd_max_law(m, amp), rel=1e-12)


def test_orifice_law_by_hand():
    m, amp = model(), 1e-3
    a0 = math.sqrt(KAPPA * R * T0)
    expected = S.ORIFICE_LAW_CONSTANT * 1.0 * 4e-6 * a0 / math.sqrt(1.6e-5 * 0.75e-3)
    assert S.tuning_frequency_law(m, amp) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(3.733, rel=1e-3)  # vs 15.4 Hz of the laminar conductance


def test_orifice_law_against_describing_function():
    m = model()
    amps = np.array([3e-4, 1e-3, 3e-3])
    law = np.array([S.tuning_frequency_law(m, a) for a in amps])
    df = np.array([S.equivalent_tuning_frequency(m, a) for a in amps])
    # Delta p at f0 is 5.7, 19 and 57 kPa: the laminar core (|dp| < 0.9 kPa) lowers the flow by a
    # fraction of a percent, compressibility (dp/p0 up to 6 %) by about 1.5 %
    np.testing.assert_allclose(df / law, 1.0, atol=2e-2)
    n, _ = S.fit_power_law(amps, law)
    assert n == pytest.approx(-0.5, abs=1e-12)
    n, _ = S.fit_power_law(amps, df)
    assert n == pytest.approx(-0.5, abs=2e-2)  # small excitations tune higher (micro juddering)
    # exact similarities of the full law: f0 ~ A_b, f0 ~ a0 ~ sqrt(T0), f0 independent of p0
    f = S.equivalent_tuning_frequency(m, 1e-3)
    assert S.equivalent_tuning_frequency(model(OrificeValve((0, 1), area=8e-6)), 1e-3) == pytest.approx(2 * f, rel=1e-9)
    assert S.equivalent_tuning_frequency(model(t0=4 * T0), 1e-3) == pytest.approx(2 * f, rel=1e-9)
    assert S.equivalent_tuning_frequency(model(p0=2 * P0), 1e-3) == pytest.approx(f, rel=1e-9)


def test_describing_function_wd_peaks_at_the_tuning_frequency():
    m, amp = model(), 1e-3
    f0 = S.equivalent_tuning_frequency(m, amp)

    def wd(lf):
        g = L.equivalent_conductance(0, m, amp, 10**lf)
        return L.zener(m, conductance=g).dissipated_energy(10**lf, amp)

    r = optimize.minimize_scalar(
        lambda x: -wd(x), bounds=(math.log10(f0) - 1, math.log10(f0) + 1), method="bounded", options={"xatol": 1e-9}
    )
    # flat maximum: location to 1e-5 (W_d error ~ 1e-10), value to 1e-9
    assert 10**r.x == pytest.approx(f0, rel=1e-5)
    assert -r.fun == pytest.approx(S.wd_max_law(m, amp), rel=1e-9)


def test_pressure_limiting_law():
    m, amp = plv_model(), 1e-3
    a0 = math.sqrt(KAPPA * R * T0)
    expected = S.PRESSURE_LIMITING_LAW_CONSTANT * KAPPA * 1e-10 * P0 * a0 * math.sqrt(1.6e-5 / 0.75e-3**3)
    assert S.tuning_frequency_pressure_limiting(m, amp) == pytest.approx(expected, rel=1e-12)
    amps = np.array([3e-4, 1e-3, 3e-3])
    law = np.array([S.tuning_frequency_pressure_limiting(m, a) for a in amps])
    df = np.array([S.equivalent_tuning_frequency(m, a) for a in amps])
    # same corrections as for the orifice (laminar core, compressibility): within 2 %
    np.testing.assert_allclose(df / law, 1.0, atol=2e-2)
    n, _ = S.fit_power_law(amps, df)
    assert n == pytest.approx(0.5, abs=2e-2)  # opens with dp: larger excitations tune higher
    # exact similarities of the full law: f0 ~ s, f0 ~ p0 (the paper's f0 ~ s p0 a0)
    f = S.equivalent_tuning_frequency(m, amp)
    assert S.equivalent_tuning_frequency(plv_model(s=3e-10), amp) == pytest.approx(3 * f, rel=1e-9)
    assert S.equivalent_tuning_frequency(plv_model(p0=2 * P0), amp) == pytest.approx(2 * f, rel=1e-9)
    with pytest.raises(ValueError):
        S.tuning_frequency_law(m, amp)


def test_fit_power_law():
    x = np.logspace(-4, -2, 7)
    n, c = S.fit_power_law(x, 3.5 * x**-0.5)
    assert n == pytest.approx(-0.5, abs=1e-12) and c == pytest.approx(3.5, rel=1e-10)
    with pytest.raises(ValueError):
        S.fit_power_law([1.0, 2.0], [1.0, -1.0])
