"""The viscous damper element: closed forms of the dissipated energy, the table, the linear theory, the config."""

import numpy as np
import pytest

from airspring.analysis.harmonic import characterize
from airspring.analysis.linear import complex_stiffness
from airspring.io.config import build_model
from airspring.physics.elements import Damper, damper_dissipation
from helpers_models import reference

A, F = 2e-3, 3.0


def _wd_elements(damper):
    r = characterize(reference(elements=[damper]), A, F)
    assert r.converged
    return r.wd_elements


def test_linear_damper_dissipates_pi_c_omega_z2():
    c = 800.0
    # W_d = pi c omega z^2 = 0.0947 J; the elements' work quadrature is integrated to rtol 1e-8
    assert _wd_elements(Damper(c)) == pytest.approx(damper_dissipation(A, F, c), rel=1e-6)


def test_a_linear_table_is_the_linear_damper():
    c, vmax = 800.0, 2 * np.pi * F * A * 1.5  # the table spans the velocity range (held beyond it)
    one_sided = Damper(velocity=(0.0, vmax), force=(0.0, c * vmax))
    two_sided = Damper(velocity=(-vmax, 0.0, vmax), force=(-c * vmax, 0.0, c * vmax))
    assert one_sided.velocity == two_sided.velocity and one_sided.force == two_sided.force
    # piecewise-linear interpolation of a linear law is exact
    assert _wd_elements(one_sided) == pytest.approx(damper_dissipation(A, F, c), rel=1e-6)


def test_a_saturating_table_dissipates_like_coulomb_friction():
    # F = F0 beyond a small velocity v0: W_d -> 4 F0 z (Coulomb) up to the O(v0/v_max) ramp
    f0, v0 = 50.0, 1e-4
    wd = _wd_elements(Damper(velocity=(0.0, v0, 10.0), force=(0.0, f0, f0)))
    vmax = 2 * np.pi * F * A
    assert wd == pytest.approx(4 * f0 * A, rel=3 * v0 / vmax)


def test_linear_theory_adds_i_omega_c():
    f = np.array([0.5, 5.0, 50.0])
    k0 = complex_stiffness(reference(), f)
    k1 = complex_stiffness(reference(elements=[Damper(700.0)]), f)
    np.testing.assert_allclose(k1 - k0, 1j * 2 * np.pi * f * 700.0, rtol=1e-9)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"damping": -1.0}, "non-negative"),
        ({"velocity": (0.0, 1.0), "force": (0.0,)}, "equal length"),
        ({"velocity": (0.0, 1.0), "force": (5.0, 10.0)}, "zero velocity"),
        ({"velocity": (-1.0, 1.0), "force": (10.0, 10.0)}, "dissipative"),
        ({"velocity": (1.0, 0.5), "force": (1.0, 2.0)}, "increasing"),
    ],
)
def test_bad_dampers_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        Damper(**kw)


def test_damper_in_the_configuration():
    from pathlib import Path

    from airspring.io.config import load_toml

    data = load_toml(Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml")
    data["element"] = [
        {"kind": "damper", "damping": "0.3 kN*s/m", "velocity": ["0 m/s", "1 m/s"], "force": ["0 N", "0.8 kN"]}
    ]
    e = build_model(data).elements[0]
    assert e.damping == pytest.approx(300.0) and e.force == (-800.0, 0.0, 800.0)
    assert e.velocity == (-1.0, 0.0, 1.0)
