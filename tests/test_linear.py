"""Linear theory (airspring.analysis.linear) against hand calculations and closed forms.

Reference model: examples/lfd_2chamber.toml, built by
hand: kappa = 1.4, p0 = 9 bar, pa = 1 bar, T0 = 20 degC, A = A_T = (200, -120) cm^2,
V = (1.5, 1.5) L, A_W = 800 cm^2 each, orifice 4 mm^2, alpha = 1, pi_lam = 0.999.
Tolerances: 1e-12 where both sides are the same closed form evaluated differently (rounding only),
1e-9 where a linear solve (state space) meets a closed form; looser ones are explained inline.
"""

import math

import numpy as np
import pytest
from scipy import optimize

from airspring import LFD
from airspring.analysis import linear as L
from airspring.physics.elements import Jenkins, Maxwell, Spring
from airspring.physics.geometry import AreaTable, Chamber
from airspring.physics.valves import LinearValve, OrificeValve, PressureLimitingValve, orifice_mass_flow

KAPPA, R, P0, PA, T0 = 1.4, 287.05, 9e5, 1e5, 293.15
A1, A2, V1, V2, AW, H = 0.02, -0.012, 1.5e-3, 1.5e-3, 0.08, 20.0
C = AreaTable.constant


def chambers(v=(V1, V2), a=(A1, A2), at=None, aw=AW):
    at = a if at is None else at
    return [Chamber("upper", v[0], C(a[0]), C(at[0]), aw), Chamber("lower", v[1], C(a[1]), C(at[1]), aw)]


def model(valves=None, ch=None, h=0.0, elements=()):
    if valves is None:
        valves = [OrificeValve(("upper", "lower"), area=4e-6, discharge_coefficient=1.0, laminar_pressure_ratio=0.999)]
    return LFD(
        chambers() if ch is None else ch,
        valves,
        elements,
        ambient_pressure=PA,
        ambient_temperature=T0,
        initial_pressure=P0,
        initial_temperature=T0,
        heat_transfer_coefficient=h,
    )


def g_orifice(area=4e-6, alpha=1.0, pil=0.999):
    psi = math.sqrt(KAPPA / (KAPPA - 1) * (pil ** (2 / KAPPA) - pil ** ((KAPPA + 1) / KAPPA)))
    return alpha * area * math.sqrt(2 / (R * T0)) * psi / (1 - pil)


def linear_model(g=None, **kw):
    return model([LinearValve(("upper", "lower"), conductance=g_orifice() if g is None else g)], **kw)


def test_reference_c0_c_inf_by_hand():
    m = model()
    c0 = KAPPA * P0 * (A1 + A2) ** 2 / (V1 + V2)  # eq. (1), A_T = A
    cinf = KAPPA * P0 * (A1**2 / V1 + A2**2 / V2)  # eq. (5)
    assert c0 == pytest.approx(26880.0, rel=1e-12)  # 26.88 N/mm
    assert cinf == pytest.approx(456960.0, rel=1e-12)  # 456.96 N/mm
    assert L.c0(m) == pytest.approx(c0, rel=1e-12)
    assert L.c_inf(m) == pytest.approx(cinf, rel=1e-12)


def test_orifice_conductance_is_the_laminar_slope():
    m = model()
    g = L.valve_conductance(m.valves[0], m)
    assert g == pytest.approx(g_orifice(), rel=1e-12)
    # inside the laminar branch the orifice law is exactly linear in the pressure difference
    for dp in (1.0, 100.0):
        mdot = orifice_mass_flow(P0, T0, P0 - dp, 4e-6, 1.0, KAPPA, R, 0.999)
        assert mdot / dp == pytest.approx(g, rel=1e-9)
    # pressure-limiting valve: leak area only at dp = 0
    plv = PressureLimitingValve((0, 1), opening_pressure=0.0, area_resilience=1e-9, max_area=1e-5, leak_area=1e-6)
    assert L.valve_conductance(plv, m) == pytest.approx(g_orifice(area=1e-6), rel=1e-12)


def test_zener_parameters_by_hand():
    zn = L.zener(model())
    tau = V1 * V2 / (KAPPA * R * T0 * g_orifice() * (V1 + V2))
    assert zn.tau == pytest.approx(tau, rel=1e-12)
    assert zn.f0 == pytest.approx(1 / (2 * math.pi * tau), rel=1e-12)
    assert zn.f0 == pytest.approx(15.408, rel=1e-4)  # the reference LFD tunes near 15 Hz (laminar G)
    assert zn.f_loss_max == pytest.approx(zn.f0 * math.sqrt(26880 / 456960), rel=1e-12)
    assert zn.tan_delta_max == pytest.approx((456960 - 26880) / (2 * math.sqrt(26880 * 456960)), rel=1e-12)


@pytest.mark.parametrize("valve", ["linear", "orifice"])
def test_state_space_equals_zener(valve):
    m = linear_model() if valve == "linear" else model()
    zn = L.zener(m)
    f = np.logspace(-3, 3, 61) * zn.f0
    k = L.complex_stiffness(m, f)
    np.testing.assert_allclose(k, zn.stiffness(f), rtol=1e-9, atol=0)
    # the full (non-minimal) realization gives the same transfer function
    np.testing.assert_allclose(L.state_space(m).transfer(f), k, rtol=1e-9, atol=0)
    a, b, c, d = L.state_space(m)
    assert d[0, 0] == pytest.approx(zn.c_inf, rel=1e-12)
    assert L.relaxation_frequencies(m) == pytest.approx([zn.f0], rel=1e-9)


def test_velocity_input_realization():
    m = linear_model(h=H)
    f = np.logspace(-3, 3, 13)
    ss = L.state_space(m, input="velocity")
    np.testing.assert_allclose(ss.transfer(f) * 2j * np.pi * f, L.complex_stiffness(m, f), rtol=1e-9)


def test_peaks_of_dissipation_and_loss_angle():
    zn = L.zener(linear_model())
    m, a = linear_model(), 1e-3

    def wd(lf):
        return math.pi * a**2 * L.complex_stiffness(m, 10**lf).imag

    def delta(lf):
        return np.angle(L.complex_stiffness(m, 10**lf))

    lf0 = math.log10(zn.f0)
    r = optimize.minimize_scalar(
        lambda x: -wd(x), bounds=(lf0 - 2, lf0 + 2), method="bounded", options={"xatol": 1e-10}
    )
    # the maximum is flat: a location error e changes W_d by ~e^2, so 1e-6 on the location is safe
    assert 10**r.x == pytest.approx(zn.f0, rel=1e-6)
    assert -r.fun == pytest.approx(zn.wd_max(a), rel=1e-9)
    assert zn.wd_max(a) == pytest.approx(math.pi / 2 * (456960 - 26880) * a**2, rel=1e-12)
    r = optimize.minimize_scalar(
        lambda x: -delta(x), bounds=(lf0 - 3, lf0 + 1), method="bounded", options={"xatol": 1e-10}
    )
    assert 10**r.x == pytest.approx(zn.f0 * math.sqrt(26880 / 456960), rel=1e-6)
    assert math.tan(-r.fun) == pytest.approx(zn.tan_delta_max, rel=1e-9)


def test_wd_max_equals_model_md_two_chamber_formula():
    # asymmetric volumes and bearing areas unlike the displacement areas: a non-trivial check
    v, a, at = (1.1e-3, 2.3e-3), (0.021, -0.009), (0.019, -0.010)
    m = model(ch=chambers(v, a, at))
    amp = 2e-3
    vt = v[0] + v[1]
    formula = (
        math.pi
        / 2
        * KAPPA
        * P0
        * amp**2
        * (at[0] * v[1] - at[1] * v[0])
        * (a[0] * v[1] - a[1] * v[0])
        / (v[0] * v[1] * vt)
    )
    assert L.zener(m).wd_max(amp) == pytest.approx(formula, rel=1e-12)
    # and the Zener form itself holds for A_T != A (state space vs closed form)
    f = np.logspace(-2, 2, 9) * L.zener(m).f0
    np.testing.assert_allclose(L.complex_stiffness(m, f), L.zener(m).stiffness(f), rtol=1e-9)


def test_isothermal_limit_with_heat_transfer():
    m = linear_model(h=H)
    c_iso = P0 * (A1 + A2) ** 2 / (V1 + V2)  # c0 with kappa -> 1 (dA_T/dz = 0)
    assert c_iso == pytest.approx(L.c0(m) / KAPPA, rel=1e-12)
    assert L.complex_stiffness(m, 0.0).real == pytest.approx(c_iso, rel=1e-9)
    # thermal time constants m c_v/(h A_W) ~ 7 s: at 1e-5 Hz, omega tau ~ 5e-4 and K - c_iso = O(omega tau)
    k = L.complex_stiffness(m, np.array([1e-5, 1e-4, 1e-3]))
    err = np.abs(k - c_iso) / c_iso
    assert err[0] < 1e-3 and np.all(np.diff(err) > 0)
    # thermal relaxations lie at 0.001-0.1 Hz (docs/model.md, section 9), below the valve's f0
    fr = L.relaxation_frequencies(m)
    assert len(fr) == 3 and 1e-3 < fr[0] < fr[1] < 0.1 and fr[2] == pytest.approx(L.zener(m).f0, rel=2e-3)
    # with a valve 1000x wider, 1 Hz lies between the thermal (~0.02 Hz) and valve (~1.5e4 Hz)
    # relaxations: adiabatic and open, so K ~ c0 to O(1/(omega tau_th)^2 + omega tau_valve) ~ 1e-3
    wide = linear_model(g=1e3 * g_orifice(), h=H)
    assert abs(L.complex_stiffness(wide, 1.0)) == pytest.approx(L.c0(wide), rel=2e-3)


def three_chamber(h=0.0, slope=0.0):
    ch = [
        Chamber("a", 1.0e-3, C(0.02), AreaTable([-0.1, 0.1], [0.02 - 0.1 * slope, 0.02 + 0.1 * slope]), AW),
        Chamber("b", 2.0e-3, C(-0.012), C(-0.012), AW),
        Chamber("c", 0.5e-3, C(0.004), C(0.004), AW),
    ]
    valves = [LinearValve(("a", "b"), conductance=5e-7), LinearValve(("b", "c"), conductance=2e-8)]
    return LFD(
        ch, valves, ambient_pressure=PA, initial_pressure=P0, initial_temperature=T0, heat_transfer_coefficient=h
    )


def test_three_chamber_chain_extremes():
    m = three_chamber()
    a, at, v = np.array([0.02, -0.012, 0.004]), np.array([0.02, -0.012, 0.004]), np.array([1e-3, 2e-3, 0.5e-3])
    c0 = KAPPA * P0 * at.sum() * a.sum() / v.sum()
    cinf = KAPPA * P0 * np.sum(at * a / v)
    assert L.c0(m) == pytest.approx(c0, rel=1e-12) and L.c_inf(m) == pytest.approx(cinf, rel=1e-12)
    assert L.complex_stiffness(m, 0.0).real == pytest.approx(c0, rel=1e-9)
    assert L.state_space(m).D[0, 0] == pytest.approx(cinf, rel=1e-12)
    fr = L.relaxation_frequencies(m)
    assert len(fr) == 2
    # beyond the relaxations K deviates from its limits by O(f/f_min) resp. O(f_max/f): 1e-4 -> 2e-4 tolerance
    assert abs(L.complex_stiffness(m, 1e-4 * fr[0])) == pytest.approx(c0, rel=2e-4 * cinf / c0)
    assert abs(L.complex_stiffness(m, 1e4 * fr[1])) == pytest.approx(cinf, rel=2e-4)
    # independent frequency-domain solution of the adiabatic chain equations
    g = np.array([[-5e-7, 5e-7, 0], [5e-7, -5e-7 - 2e-8, 2e-8], [0, 2e-8, -2e-8]])
    for f in (0.1, 3.0, 40.0):
        s = 2j * math.pi * f
        p = np.linalg.solve(s * np.eye(3) - (KAPPA * R * T0 / v)[:, None] * g, s * KAPPA * P0 * a / v)
        assert L.complex_stiffness(m, f) == pytest.approx(at @ p, rel=1e-9)
    # n chambers: sum of relaxations, so pi a^2 max Im K stays below (pi/2)(c_inf - c0) a^2
    s = L.linear_summary(m, [1e-3])
    assert s["tau"] is None and s["f0"] is None and len(s["relaxation_frequencies"]) == 2
    assert 0 < s["wd_max"][0] < math.pi / 2 * (cinf - c0) * 1e-6


def test_position_dependent_bearing_area():
    slope = 0.05  # dA_T,a/dz [m]
    m0, m = three_chamber(), three_chamber(slope=slope)
    assert L.c0(m) - L.c0(m0) == pytest.approx((P0 - PA) * slope, rel=1e-9)
    assert L.c_inf(m) - L.c_inf(m0) == pytest.approx((P0 - PA) * slope, rel=1e-9)
    assert L.complex_stiffness(m, 0.0).real == pytest.approx(L.c0(m), rel=1e-9)
    assert L.state_space(m).D[0, 0] == pytest.approx(L.c_inf(m), rel=1e-12)
    # independent check: central differences of the adiabatic force, closed valves resp. one common pressure
    dz = 1e-6

    def force(z, closed):
        v0 = np.array([c.volume for c in m.chambers])
        vz = np.array([c.volume_at(z) for c in m.chambers])
        p = P0 * (v0 / vz) ** KAPPA if closed else np.full(3, P0 * (v0.sum() / vz.sum()) ** KAPPA)
        return sum((pi - PA) * c.bearing_area(z) for pi, c in zip(p, m.chambers))

    # truncation O(dz^2 F''') ~ 1e-9 relative, rounding ~ eps F/dz ~ 1e-11 relative
    for closed, c in ((True, L.c_inf(m)), (False, L.c0(m))):
        assert (force(dz, closed) - force(-dz, closed)) / (2 * dz) == pytest.approx(c, rel=1e-7)


def test_bellows_elements_add_in_parallel():
    els = [Spring(1e4), Jenkins(3e4, 50.0), Maxwell((2e4, 5e3), (0.01, 1.0), elastic_stiffness=4e3)]
    m, gas = linear_model(h=H, elements=els), linear_model(h=H)
    f = np.logspace(-3, 3, 25)
    w = 2 * np.pi * f
    mx = sum(c * 1j * w * t / (1 + 1j * w * t) for c, t in ((2e4, 0.01), (5e3, 1.0)))
    expected = L.complex_stiffness(gas, f) + 1e4 + 3e4 + 4e3 + mx  # Jenkins stuck: its stiffness
    np.testing.assert_allclose(L.complex_stiffness(m, f), expected, rtol=1e-9)
    np.testing.assert_allclose(L.complex_stiffness(m, f, elements=False), L.complex_stiffness(gas, f), rtol=1e-12)


def test_closed_valve_and_no_valve():
    m = model([PressureLimitingValve((0, 1), area_resilience=1e-10, max_area=1.0)])  # no leak: G = 0
    zn = L.zener(m)
    assert math.isinf(zn.tau) and zn.f0 == 0.0
    assert L.complex_stiffness(m, 1.0) == pytest.approx(L.c_inf(m), rel=1e-12)
    assert L.relaxation_frequencies(m).size == 0


def test_linear_summary_two_chambers():
    m = model()
    s = L.linear_summary(m, [1e-3, 2e-3])
    assert s["c0"] == pytest.approx(26880.0) and s["c_inf"] == pytest.approx(456960.0)
    assert s["f0"] == pytest.approx(L.zener(m).f0) and s["tau"] == pytest.approx(L.zener(m).tau)
    assert s["wd_max"] == pytest.approx([math.pi / 2 * 430080 * a * a for a in (1e-3, 2e-3)], rel=1e-12)
    # the turbulent orifice tunes lower at larger amplitude, well below the laminar f0
    fe = s["f0_equivalent"]
    assert fe[1] < fe[0] < s["f0"]


def test_first_harmonic_conductance_limits():
    m = model()
    v = m.valves[0]
    g_lam = g_orifice()
    # below the laminar kink dp_lam = 2 p0 (1 - pi_lam)/(1 + pi_lam) = 900 Pa the law is linear
    assert L.first_harmonic_conductance(v, m, 500.0) == pytest.approx(g_lam, rel=1e-10)
    # far above: N_1/2 alpha A sqrt(2 rho0 / dp); the laminar core (900 Pa of 40 kPa) and
    # compressibility (dp/p0 ~ 4 %) move it by about a percent
    rho0 = P0 / (R * T0)
    n_half = 2 / math.pi * 1.7480383695280799  # (2/pi) int_0^pi sin^1.5
    sqrt_law = n_half * 4e-6 * math.sqrt(2 * rho0 / 4e4)
    assert L.first_harmonic_conductance(v, m, 4e4) == pytest.approx(sqrt_law, rel=1.5e-2)
    # an orifice of twice the area conducts exactly twice
    m2 = model([OrificeValve(("upper", "lower"), area=8e-6)])
    assert L.first_harmonic_conductance(m2.valves[0], m2, 4e4) == pytest.approx(
        2 * L.first_harmonic_conductance(v, m, 4e4), rel=1e-10
    )


@pytest.mark.parametrize("amplitude, frequency", [(1e-3, 4.0), (3e-4, 20.0), (3e-3, 1.0)])
def test_equivalent_conductance_is_a_zener_fixed_point(amplitude, frequency):
    m = model()
    g = L.equivalent_conductance(OrificeValve(("upper", "lower"), area=4e-6), m, amplitude, frequency)
    assert g == L.equivalent_conductance(0, m, amplitude, frequency)
    zn = L.zener(m, conductance=g)
    wt = 2 * math.pi * frequency * zn.tau
    dp = KAPPA * P0 * abs(A1 / V1 - A2 / V2) * amplitude * wt / math.sqrt(1 + wt * wt)  # Zener |p1 - p2|
    assert g == pytest.approx(L.first_harmonic_conductance(m.valves[0], m, dp), rel=1e-9)
    assert g < g_orifice()  # turbulent flow conducts less than laminar
    lin = linear_model()
    assert L.equivalent_conductances(lin, amplitude, frequency) == pytest.approx([g_orifice()], rel=1e-12)


def test_reference_config_if_loader_exists():
    config = pytest.importorskip("airspring.io.config")
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml"
    loaded = config.load_config(path)
    if not isinstance(loaded, LFD):
        pytest.skip("load_config does not return an LFD")
    assert L.c0(loaded) == pytest.approx(26880.0, rel=1e-9)
    assert L.c_inf(loaded) == pytest.approx(456960.0, rel=1e-9)
    assert L.zener(loaded).f0 == pytest.approx(L.zener(model()).f0, rel=1e-6)
