"""The pluggable mechanics: declarations generate the layout, the scales and the compiled dispatcher."""

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics import mechanics
from airspring.numerics.kernels import MASS_ON_BASE, MULTIBODY, PRESCRIBED, QUARTER_CAR, layout, pack
from airspring.numerics.solve import state_scales
from helpers_models import reference


def test_dispatcher_is_generated_from_the_registered_modules():
    # a new mechanics module must be listed in MODULES and the dispatcher regenerated
    assert mechanics.DISPATCHER.read_text() == mechanics.generate_dispatcher()


def test_codes_and_names_are_unique_and_dense():
    codes = [m.CODE for m in mechanics.MODULES]
    assert codes == list(range(len(codes)))
    assert len({m.NAME for m in mechanics.MODULES}) == len(codes)
    assert (PRESCRIBED, MASS_ON_BASE, QUARTER_CAR, MULTIBODY) == (0, 1, 2, 3)


@pytest.mark.parametrize(
    "mode, params",
    [
        (PRESCRIBED, {}),
        (MASS_ON_BASE, {"mass": 600.0, "weight": 6e3}),
        (QUARTER_CAR, {"body_mass": 600.0, "wheel_mass": 55.0, "tire_stiffness": 2.8e5}),
    ],
)
def test_layout_and_scales_follow_the_declarations(mode, params):
    model = reference()
    P = pack(model, Harmonic(1e-3, 2.0), mode=mode, **params)
    sp = mechanics.spec(mode)
    lay = layout(P.n, P.nq, mode)
    assert lay["mechanics"].stop - lay["mechanics"].start == len(sp.states)
    assert lay["size"] == 2 * P.n + P.nq + len(sp.states) + 4 + len(sp.quadratures)
    s = state_scales(model, P, 2e-3)
    for k, (_, kind) in enumerate(sp.states):
        expected = 2e-3 if kind == "position" else 2 * np.pi * 10 * 2e-3
        assert s[lay["mechanics"].start + k] == pytest.approx(expected, rel=1e-15)
    # the float block holds the parameters with the defaults filled in, in FLOATS order
    from airspring.numerics._slots import SYS_MECH_FLOATS

    fo = P.i[SYS_MECH_FLOATS]
    block = P.f[fo : fo + len(sp.floats)]
    assert np.allclose(block, [({**sp.defaults, **params})[k] for k in sp.floats])


def test_parameters_are_validated_by_name():
    with pytest.raises(TypeError, match="unknown parameters"):
        pack(
            reference(),
            Harmonic(1e-3, 2.0),
            mode=QUARTER_CAR,
            body_mass=1.0,
            wheel_mass=1.0,
            tire_stiffness=1.0,
            mass=3.0,
        )
    with pytest.raises(ValueError, match="tire_stiffness"):
        pack(reference(), Harmonic(1e-3, 2.0), mode=QUARTER_CAR, body_mass=1.0, wheel_mass=1.0, tire_stiffness=0.0)
    with pytest.raises(ValueError, match="positive mass"):
        pack(reference(), Harmonic(1e-3, 2.0), mode=MASS_ON_BASE, mass=0.0)
