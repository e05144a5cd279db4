"""The worked numbers of docs/model.md, recomputed (a worked example in the manner of fluids).

Each number is quoted in the document to the digits it gives; the tolerance is half a unit of its
last digit, so the document and the code cannot drift apart unnoticed.
"""

import math

import pytest

import airspring as asp
from airspring.analysis.linear import c0, c_inf, complex_stiffness, relaxation_frequencies, valve_conductance, zener
from airspring.physics.gas import critical_pressure_ratio
from airspring.physics.valves import orifice_mass_flow, outflow_function


@pytest.fixture(scope="module")
def ref():
    from pathlib import Path

    return asp.load_config(Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml")


def test_valve_numbers():
    assert critical_pressure_ratio(1.4) == pytest.approx(0.5283, abs=5e-5)
    assert outflow_function(0.3, 1.4) == pytest.approx(0.4842, abs=5e-5)  # choked: psi(pi*)
    assert outflow_function(0.999, 1.4) == pytest.approx(0.03161, abs=5e-6)
    # 4 mm^2 choked from 9 bar at 20 degC: 8.50 g/s
    assert orifice_mass_flow(9e5, 293.15, 1e5, 4e-6, 1.0, 1.4, 287.05, 0.999) == pytest.approx(8.50e-3, abs=5e-6)


def test_reference_lfd_numbers(ref):
    assert ref.static_force() == pytest.approx(6400.0, rel=1e-12)
    assert ref.initial_masses()[0] == pytest.approx(16.04e-3, abs=5e-6)
    assert ref.initial_masses()[0] * ref.gas.cv / (20.0 * 0.08) == pytest.approx(7.2, abs=0.05)
    assert valve_conductance(ref.valves[0], ref) == pytest.approx(6.163e-7, abs=5e-11)
    zn = zener(ref)
    assert c0(ref) * 1e-3 == pytest.approx(26.88, abs=5e-3)
    assert c_inf(ref) * 1e-3 == pytest.approx(456.96, abs=5e-3)
    assert zn.tau * 1e3 == pytest.approx(10.33, abs=5e-3)
    assert zn.f0 == pytest.approx(15.41, abs=5e-3)
    assert zn.wd_max(1e-3) == pytest.approx(0.676, abs=5e-4)
    assert zn.f_loss_max == pytest.approx(3.74, abs=5e-3)
    assert math.degrees(math.atan(zn.tan_delta_max)) == pytest.approx(62.7, abs=0.05)
    fr = relaxation_frequencies(ref)
    assert fr[:2] == pytest.approx([0.0158, 0.0221], abs=5e-5)
    assert fr[2] == pytest.approx(15.41, abs=5e-3)  # the valve mode, shifted slightly by the walls
    # isothermal limit with wall heat transfer: c0 / kappa = 19.2 N/mm
    assert complex_stiffness(ref, 0.0).real * 1e-3 == pytest.approx(26.88 / 1.4, abs=0.05)


def test_conduction_numbers(ref):
    """Section 3, heat-transfer laws: the reference chamber as a slab of still air."""
    from airspring.physics.heat import conduction_admittance, conduction_realization

    g, c = ref.gas, ref.chambers[0]
    cp = g.kappa * g.cv
    rho = ref.initial_pressure / (g.gas_constant * ref.initial_temperature)
    a = 0.026 / (rho * cp)
    ell = c.volume / c.wall_area
    assert rho == pytest.approx(10.70, abs=5e-3)
    assert a == pytest.approx(2.420e-6, abs=5e-10)
    assert ell * 1e3 == pytest.approx(18.75, abs=5e-3)
    assert ell * ell / a == pytest.approx(145.3, abs=0.05)
    h0 = conduction_admittance(0.0, 0.026, "slab", c.volume, c.wall_area, ref.initial_masses()[0], cp)
    assert h0.real == pytest.approx(0.3328, abs=5e-5)
    assert ref.heat_transfer_coefficient * c.wall_area == pytest.approx(1.6, abs=5e-2)
    assert [len(conduction_realization(k)[1]) for k in ("slab", "cylinder", "sphere")] == [13, 13, 12]
