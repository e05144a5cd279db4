"""Heat-transfer kinds: the conduction law against its closed form, walls that store heat, configuration.

The closed form of the conduction law (docs/model.md, section 3): a closed chamber's stiffness is
kappa p0 A^2 / (V0 (1 + (kappa - 1) G)), G the mean-temperature response of the geometry at
sigma = i omega l^2 / a. The kernels run a passive rational realization of H(omega) (one state per pole),
the linear theory runs the exact H; both are checked here against that formula.
"""

import numpy as np
import pytest

import airspring as asp
from airspring.io.config import ConfigError, build_model, model_to_toml
from airspring.model import LFD
from airspring.numerics.kernels import pack
from airspring.physics.geometry import Chamber
from airspring.physics.heat import (
    GEOMETRIES,
    HEAT_KINDS,
    REALIZATION_RANGE,
    ConductionHeatTransfer,
    ConstantHeatTransfer,
    Wall,
    conduction_admittance,
    conduction_realization,
    mean_temperature_response,
)
from airspring.physics.valves import LinearValve

V, A, AW, P0, T0, LAMBDA = 1.5e-3, 0.02, 0.08, 9e5, 293.15, 0.026
FREQUENCIES = (1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 30.0)


def closed(geometry="slab", wall=None):
    return LFD(
        chambers=[Chamber("c", V, A, A, AW, wall=wall)],
        initial_pressure=P0,
        ambient_pressure=1e5,
        initial_temperature=T0,
        ambient_temperature=T0,
        heat_transfer=ConductionHeatTransfer(LAMBDA, geometry),
    )


def closed_form(model, frequency, geometry):
    """kappa p0 A^2 / (V0 (1 + (kappa - 1) G)) with a = lambda / (rho c_p) at p0, T0."""
    g = model.gas
    cp = g.kappa * g.cv
    a = LAMBDA / (P0 / (g.gas_constant * T0) * cp)
    ell = GEOMETRIES[geometry][0] * V / AW
    G = mean_temperature_response(2j * np.pi * np.asarray(frequency) * ell**2 / a, geometry)
    return g.kappa * P0 * A * A / (V * (1 + (g.kappa - 1) * G))


# -- the law's closed forms -----------------------------------------------------------------------------------


@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_mean_temperature_response_limits(geometry):
    """G -> 1 - sigma / h0 for small sigma (the steady Nusselt numbers 3, 8, 15) and -> c / sqrt(sigma)
    (c = 1, 2, 3: the boundary layer's share of the volume) for large |sigma|."""
    h0 = GEOMETRIES[geometry][1]
    sigma = 1e-4
    assert (1 - mean_temperature_response(sigma, geometry).real) / sigma == pytest.approx(1 / h0, rel=1e-3)
    big = 1e8j
    c = mean_temperature_response(big, geometry) * np.sqrt(big)
    assert c == pytest.approx(GEOMETRIES[geometry][0], rel=2e-4)  # next term O(1/sqrt(sigma)) = 1e-4


def test_admittance_steady_value_and_high_frequency_growth():
    """H(0) = h0 lambda A_W^2 / (c_g^2 V) (Newton's law with h = 3 lambda / l for the slab); |H| grows as
    omega^(1/2) and its phase tends to 45 degrees, so the loss angle falls as omega^(-1/2)."""
    m, cp = 10.0e-3, 1004.5
    h0 = conduction_admittance(0.0, LAMBDA, "slab", V, AW, m, cp)
    assert h0.real == pytest.approx(3 * LAMBDA * AW**2 / V, rel=1e-12)
    hi = conduction_admittance(np.array([2e6j, 8e6j]), LAMBDA, "slab", V, AW, m, cp)
    assert abs(hi[1]) / abs(hi[0]) == pytest.approx(2.0, rel=1e-3)
    assert np.degrees(np.angle(hi[1])) == pytest.approx(45.0, abs=0.05)


@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_realization_accuracy(geometry):
    """The passive realization: steady value exact, residues positive, within 1.2 % of the exact h(sigma) up to
    sigma = 1e6, and the complex stiffness it gives, 1 / (1 + (kappa-1) G), within 0.1 % (its docstring's claims;
    measured 0.077 %, at the top of the range)."""
    h0, poles, residues = conduction_realization(geometry)
    assert h0 == GEOMETRIES[geometry][1] and np.all(residues > 0) and np.all(poles > 0)
    s = 1j * np.logspace(-5, np.log10(REALIZATION_RANGE), 2000)
    g = mean_temperature_response(s, geometry)
    exact = s * g / (1 - g)
    approx = h0 + (residues * s[:, None] / (s[:, None] + poles)).sum(axis=1)
    assert np.abs(approx / exact - 1).max() < 0.012
    g_n = approx / (approx + s)
    assert np.abs((1 + 0.4 * g_n) / (1 + 0.4 * g) - 1).max() < 1e-3


# -- the kernels against the closed form ----------------------------------------------------------------------


@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_closed_chamber_periodic_state_matches_the_closed_form(geometry):
    """A closed chamber at 0.01 mm (linear to ~1e-4) from 1e-4 to 30 Hz: c_dyn within 0.3 % and the loss angle
    within 3 % of the closed form (measured: 2e-4 and 0.8 %, the realization's error); the isothermal and the
    adiabatic limits are far apart (kappa = 1.4), so this is no coincidence of limits."""
    model = closed(geometry)
    for f in FREQUENCIES:
        r = asp.characterize(model, 1e-5, f)
        k = closed_form(model, f, geometry)
        assert r.converged and r.valid
        assert r.cdyn / abs(k) - 1 == pytest.approx(0.0, abs=3e-3), f
        assert r.loss_angle / np.angle(k) - 1 == pytest.approx(0.0, abs=0.03), f


def test_kernels_run_the_realization_the_linear_theory_describes():
    """The periodic state against the state space of the same realization (linear.state_space): the kernels'
    law, its Jacobian and the linearization agree to the small-amplitude nonlinearity (c_dyn 1e-4, angle 1e-3)."""
    model = closed("slab")
    ss = asp.state_space(model, minimal=True)
    for f in (1e-3, 0.1, 10.0):
        r = asp.characterize(model, 1e-5, f)
        k = ss.transfer(f)[0]
        assert r.cdyn / abs(k) - 1 == pytest.approx(0.0, abs=1e-4)
        assert r.loss_angle / np.angle(k) - 1 == pytest.approx(0.0, abs=1e-3)


@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_linear_theory_uses_the_exact_admittance(geometry):
    """complex_stiffness with the exact H(omega) reproduces the closed form to round-off at every frequency
    (1e-9: f = 0 goes through the SVD of the minimal realization, 1.4e-10 measured; the others are 1e-15)."""
    model = closed(geometry)
    f = np.array([0.0, *FREQUENCIES, 300.0])
    k = asp.complex_stiffness(model, f)
    np.testing.assert_allclose(k, closed_form(model, f, geometry), rtol=1e-9)


def _two_chamber(law, wall=None):
    ch = [Chamber("upper", V, A, A, AW, wall=wall), Chamber("lower", V, -0.012, -0.012, AW)]
    return LFD(
        chambers=ch,
        valves=[LinearValve(between=("upper", "lower"), conductance=3e-9)],
        initial_pressure=P0,
        ambient_pressure=1e5,
        initial_temperature=T0,
        ambient_temperature=T0,
        heat_transfer=law,
    )


def test_lfd_with_a_linear_valve_matches_the_exact_linear_theory():
    """Two chambers joined by a linear valve (the network's own relaxation near 3 Hz, the thermal one near
    0.005 Hz): the periodic state at 0.01 mm against complex_stiffness with the exact H, c_dyn within 0.3 %,
    loss angle within 3 %."""
    model = _two_chamber(ConductionHeatTransfer(LAMBDA, "cylinder"))
    for f in (1e-4, 1e-2, 0.3, 3.0, 30.0):
        r = asp.characterize(model, 1e-5, f)
        k = asp.complex_stiffness(model, f)
        assert r.converged
        assert r.cdyn / abs(k) - 1 == pytest.approx(0.0, abs=3e-3), f
        assert r.loss_angle / np.angle(k) - 1 == pytest.approx(0.0, abs=0.03), f


# -- walls that store heat --------------------------------------------------------------------------------


def test_wall_states_and_series_conductance():
    """A wall that stores heat is one state per chamber; its steady conductance is H(0) in series with h_o A_o,
    and the linear theory's wall is the exact series admittance (complex_stiffness vs closed form with
    H_eff = H (C s + G_o) / (C s + G_o + H))."""
    wall = Wall(heat_capacity=300.0, outer_coefficient=12.0)
    model = closed("slab", wall=wall)
    P = pack(model, None)
    assert P.n_walls == 1 and P.n_heat == len(conduction_realization("slab")[1])
    h0 = 3 * LAMBDA * AW**2 / V
    go = 12.0 * AW
    assert model.heat_conductance() == pytest.approx(h0 * go / (h0 + go), rel=1e-12)
    f = 0.01
    s = 2j * np.pi * f
    mass = P0 * V / (model.gas.gas_constant * T0)
    cp = model.gas.kappa * model.gas.cv
    h = conduction_admittance(s, LAMBDA, "slab", V, AW, mass, cp)
    h_eff = h * (300.0 * s + go) / (300.0 * s + go + h)
    g_eff = h_eff / (h_eff + s * mass * cp)  # G from H = s m c_p G / (1 - G)
    k = model.gas.kappa * P0 * A * A / (V * (1 + (model.gas.kappa - 1) * g_eff))
    assert asp.complex_stiffness(model, f) == pytest.approx(k, rel=1e-10)


def test_walls_warm_to_the_balance_of_dissipation_and_outer_heat_flow():
    """Periodic state of a two-chamber LFD whose upper wall stores heat: over a period the heat the walls give
    the ambient equals the work dissipated (the gas's and the wall's energy return), so
    h_o A_o (mean T_W - T_a) + h A_W (mean T_lower - T_a) = W_d f within the shooting tolerance (1 %)."""
    wall = Wall(heat_capacity=200.0, outer_coefficient=10.0)
    model = asp.load_config("examples/lfd_2chamber.toml")
    ch = list(model.chambers)
    ch[0] = Chamber(ch[0].name, ch[0].volume, ch[0].displacement_area, ch[0].bearing_area, ch[0].wall_area, wall=wall)
    model = model.replace(chambers=ch)
    r = asp.characterize(model, 3e-3, 10.0)
    assert r.converged and r.valid
    tw = r.mean_wall_temperature[0]
    # the lower wall is held at ambient (the mean of 200 equal samples)
    assert r.mean_wall_temperature[1] == pytest.approx(model.ambient_temperature, rel=1e-14)
    assert "t_wall_upper_k" in r.to_pandas() and "t_wall_lower_k" not in r.to_pandas()
    ta = model.ambient_temperature
    out = 10.0 * ch[0].wall_area * (tw - ta) + 20.0 * ch[1].wall_area * (r.mean_temperature[1] - ta)
    assert out == pytest.approx(r.wd * 10.0, rel=0.01)


# -- configuration --------------------------------------------------------------------------------------------

BASE = {
    "initial": {"pressure": "9 bar"},
    "chamber": [
        {"name": "upper", "volume": "1.5 L", "displacement_area": "200 cm^2", "wall_area": "800 cm^2"},
        {"name": "lower", "volume": "1.5 L", "displacement_area": "-120 cm^2", "wall_area": "800 cm^2"},
    ],
    "valve": [{"between": ["upper", "lower"], "kind": "orifice", "area": "4 mm^2"}],
}


def _config(heat=None, **chamber0):
    data = {**BASE, "chamber": [dict(BASE["chamber"][0], **chamber0), dict(BASE["chamber"][1])]}
    if heat is not None:
        data["heat_transfer"] = heat
    return data


def test_configuration_round_trip_and_kinds():
    """[heat_transfer] kind = conduction with a per-chamber constant override and a wall reads and writes back."""
    import tomllib

    data = _config(
        {
            "kind": "conduction",
            "conductivity": "0.05 W/(m*K)",
            "geometry": "cylinder",
            "outer_coefficient": "15 W/(m^2*K)",
        },
        wall_heat_capacity="400 J/K",
    )
    data["chamber"][1]["heat_transfer"] = {"coefficient": "20 W/(m^2*K)"}
    model = build_model(data)
    assert model.heat_law(0) == ConductionHeatTransfer(0.05, "cylinder")
    assert model.heat_law(1) == ConstantHeatTransfer(20.0)
    assert model.chambers[0].wall == Wall(400.0, 15.0)
    assert build_model(tomllib.loads(model_to_toml(model))) == model
    assert set(HEAT_KINDS) >= {"constant", "conduction"}
    assert build_model(_config({"coefficient": "20 W/(m^2*K)"})) == asp.load_config(
        "examples/lfd_2chamber.toml"
    ).replace(
        name="LFD", initial_temperature=build_model(_config()).initial_temperature, valves=build_model(_config()).valves
    )


@pytest.mark.parametrize(
    "heat, chamber, key",
    [
        ({"kind": "conduction", "conductivity": "0.05 W/(m*K)", "geometry": "cube"}, {}, "heat_transfer"),
        ({"kind": "conduction", "conductivity": "-1 W/(m*K)"}, {}, "heat_transfer.conductivity"),
        ({"kind": "conduction", "conductivity": "0 W/(m*K)"}, {}, "heat_transfer.conductivity"),
        ({"kind": "conductoin", "conductivity": "1 W/(m*K)"}, {}, "heat_transfer.kind"),
        ({"kind": "conduction"}, {}, "heat_transfer.conductivity"),
        ({"kind": "constant", "conductivity": "1 W/(m*K)"}, {}, "heat_transfer"),
        ({"outer_coefficient": "10 W/(m^2*K)"}, {}, "heat_transfer.outer_coefficient"),
        ({}, {"wall_heat_capacity": "400 J/K"}, "chamber[0].wall_heat_capacity"),
        ({"outer_coefficient": "10 W/(m^2*K)"}, {"wall_heat_capacity": "0 J/K"}, "chamber[0].wall_heat_capacity"),
        ({"outer_coefficient": "10 W/(m^2*K)"}, {"wall_heat_capacity": "-5 J/K"}, "chamber[0].wall_heat_capacity"),
        ({}, {"outer_area": "0.1 m^2"}, "chamber[0].outer_area"),
        ({"outer_coefficient": "10 W/(m^2*K)"}, {"wall_heat_capacity": "4 kg"}, "chamber[0].wall_heat_capacity"),
    ],
)
def test_bad_heat_configuration_names_the_key(heat, chamber, key):
    with pytest.raises(ConfigError) as err:
        build_model(_config(heat, **chamber))
    assert key in str(err.value)


# -- the analytic Jacobian of the heat laws and walls -----------------------------------------------------------


def _heated_reference():
    """The reference LFD with conduction (cylinder) in the upper chamber and a wall that stores heat on each."""
    from helpers_models import reference

    model = reference(elements=[])
    ch = list(model.chambers)
    ch[0] = Chamber(
        ch[0].name,
        ch[0].volume,
        ch[0].displacement_area,
        ch[0].bearing_area,
        ch[0].wall_area,
        heat_transfer=ConductionHeatTransfer(0.08, "cylinder"),
        wall=Wall(250.0, 9.0),
    )
    ch[1] = Chamber(
        ch[1].name,
        ch[1].volume,
        ch[1].displacement_area,
        ch[1].bearing_area,
        ch[1].wall_area,
        wall=Wall(120.0, 14.0, outer_area=0.05),
    )
    return model.replace(chambers=ch, heat_transfer_coefficient=25.0)


@pytest.mark.parametrize("mode", ["prescribed", "mass", "quarter_car"])
def test_heat_jacobian_matches_finite_differences(mode):
    """Every column (heat-law states, walls, gas, mechanics by the chain rule) and df/dt against forward
    differences (step 1.5e-8 relative: error ~1e-7 of the column scale), away from equilibrium: gas 4 K warmer,
    walls 3 and -2 K off, boundary-layer states non-zero."""
    from airspring.excitation import Harmonic
    from test_jacobian import MODES, _assert_columns_close, _derivatives, _state

    model = _heated_reference()
    P = pack(model, Harmonic(2e-3, 3.0), **MODES[mode])
    y = _state(model, P, 0.05, dT=4.0)
    lay = P.layout
    y[lay["heat"]] = np.linspace(-1.5, 2.0, P.n_heat)
    y[lay["wall"]] = T0 + np.array([3.0, -2.0])
    if mode == "quarter_car":
        y[lay["mechanics"]] = [1e-3, -0.05, 3e-3, 0.12]
    hist = np.zeros(P.nj + 1)
    ja, fa, used = _derivatives(model, P, y, hist, 0.03, True)
    jf, ff, _ = _derivatives(model, P, y, hist, 0.03, False)
    assert used == 0
    _assert_columns_close(P, ja, jf, 2e-5)
    assert np.max(np.abs(fa - ff)) < 2e-5 * np.abs(ff).max()


def test_energy_invariant_with_heat_states_and_walls():
    """U - W_pV - Q_in is conserved to round-off with the heat-law and wall states (Q_in the heat into the gas),
    and the walls' energy C_W T_W changes by minus the heat they gave the gas and the ambient."""
    from airspring.excitation import Harmonic
    from airspring.numerics.solve import advance, rest_state, state_scales

    model = _heated_reference()
    P = pack(model, Harmonic(3e-3, 4.0))
    y0 = rest_state(model, P)
    lay = P.layout
    opts = model.solver
    hist = np.zeros(P.nj + 1)
    y1, _, _ = advance(
        P, hist, y0.copy(), 0.0, 2.0, opts.rtol, opts.atol * state_scales(model, P), 1e-4, 0.05, np.zeros(0)
    )
    u0, u1 = y0[lay["energy"]].sum(), y1[lay["energy"]].sum()
    assert u1 - u0 - y1[lay["w_pv"]] - y1[lay["q_in"]] == pytest.approx(0.0, abs=1e-9 * u0)
    assert y1[lay["wall"]].min() > T0  # the walls took heat from the compressed, warmed gas
