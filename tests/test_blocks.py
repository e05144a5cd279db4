"""The named slots of the packed system: declared once (numerics/blocks.py), generated, and filled by name."""

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics import _slots, blocks
from airspring.numerics.header import strut_header
from airspring.numerics.kernels import QUARTER_CAR, pack, pack_system
from airspring.numerics.mechanics import spec
from airspring.physics.valves import (
    PARAMETER_LAYOUT,
    LinearValve,
    OrificeValve,
    PressureLimitingValve,
    law_parameters,
    psi_given_critical,
)
from helpers_models import reference


def test_slots_are_generated_from_the_records():
    # a changed record must be regenerated: python -m airspring.numerics.blocks
    assert blocks.SLOTS.read_text() == blocks.generate_slots()


def test_every_slot_has_one_name_and_a_description():
    constants = [rec.constant(name) for rec in blocks.RECORDS for name in rec.names]
    assert len(constants) == len(set(constants))
    for rec in blocks.RECORDS:
        assert len(set(rec.names)) == rec.size
        assert all(doc for _, doc in rec.slots), rec.title
        for k, name in enumerate(rec.names):
            assert getattr(_slots, rec.constant(name)) == k == rec.index(name)
    with pytest.raises(ValueError, match="no slot 'kapa'"):
        blocks.STRUT_FLOATS.index("kapa")


def test_the_valve_block_is_the_law_by_keyword():
    # the kernels read a valve's parameters through the VALVE slots, which are the law's keywords
    assert blocks.VALVE.names[: len(PARAMETER_LAYOUT)] == PARAMETER_LAYOUT
    par = law_parameters(area=4e-6, leak_area=1e-7, opening_pressure=2e3)
    assert par[_slots.VP_AREA] == 4e-6 and par[_slots.VP_LEAK_AREA] == 1e-7 and par[_slots.VP_OPENING_PRESSURE] == 2e3
    assert par[_slots.VP_DISCHARGE_COEFFICIENT] == 1.0 and par[_slots.VP_LAMINAR_PRESSURE_RATIO] == 0.999
    with pytest.raises(TypeError):
        law_parameters(4e-6)  # keywords only


@pytest.mark.parametrize(
    "valve",
    [
        OrificeValve(("upper", "lower"), area=3e-6, discharge_coefficient=0.8),
        LinearValve(("upper", "lower"), conductance=2e-9),
        PressureLimitingValve(
            ("upper", "lower"), opening_pressure=2e3, area_resilience=2e-11, max_area=5e-6, leak_area=1e-7
        ),
    ],
    ids=["orifice", "linear", "limiting"],
)
def test_pack_fills_every_block_by_name(valve):
    model = reference(valve=valve, h=17.0)
    P = pack(
        model,
        Harmonic(1e-3, 2.0, offset=2e-4),
        mode=QUARTER_CAR,
        body_mass=600.0,
        wheel_mass=55.0,
        tire_stiffness=2.8e5,
    )
    f, ip = P.f, P.i
    assert [f[getattr(_slots, blocks.EXCITATION.constant(k))] for k in ("amplitude", "frequency", "offset")] == [
        1e-3,
        2.0,
        2e-4,
    ]
    sh = strut_header(ip, 0)
    fo = ip[sh + _slots.ST_FLOATS]
    g = model.gas
    assert f[fo + _slots.SF_KAPPA] == g.kappa and f[fo + _slots.SF_GAS_CONSTANT] == g.gas_constant
    assert f[fo + _slots.SF_AMBIENT_PRESSURE] == model.ambient_pressure
    ho = ip[sh + _slots.ST_HEAT_PARAMETERS]
    assert [f[ho + r * _slots.HT_SIZE + _slots.HT_COEFFICIENT] for r in range(2)] == [17.0, 17.0]
    assert list(ip[ip[sh + _slots.ST_HEAT_LAW] + np.arange(2)]) == [0, 0]  # the constant law
    assert ip[sh + _slots.ST_HEAT_STATES] == ip[sh + _slots.ST_STATES_END]  # no heat states, no walls
    assert ip[sh + _slots.ST_CHAMBERS] == 2 and ip[sh + _slots.ST_VALVES] == 1
    assert list(f[ip[sh + _slots.ST_VOLUME] : ip[sh + _slots.ST_VOLUME] + 2]) == [c.volume for c in model.chambers]
    o = ip[sh + _slots.ST_VALVE_PARAMETERS]
    for name, value in zip(PARAMETER_LAYOUT, valve.parameters()):
        assert f[o + blocks.VALVE.index(name)] == value, name
    pic = f[fo + _slots.SF_CRITICAL_RATIO]
    assert f[o + _slots.VP_PSI_LAMINAR] == psi_given_critical(f[o + _slots.VP_LAMINAR_PRESSURE_RATIO], g.kappa, pic)
    assert ip[ip[sh + _slots.ST_VALVE_LAW]] == valve.code
    mf = ip[_slots.SYS_MECH_FLOATS]
    sp = spec(QUARTER_CAR)
    assert f[mf + sp.floats.index("tire_stiffness")] == 2.8e5 and f[mf + sp.floats.index("gravity")] == 9.80665


def test_struts_are_laid_out_one_after_another():
    # two struts on one (multibody) mechanics: each strut's header points to its own spans
    from airspring.numerics.mechanics.multibody import Multibody

    mb = Multibody(
        dofs=("body", "wheel"),
        mass=[600.0, 55.0],
        struts=[[-1.0, 1.0], [-1.0, 1.0]],
        contacts=[[0.0, 1.0]],
        preload=[2 * 6e3],
        contact_stiffness=[2.8e5],
    )
    a, b = reference(), reference(area=9e-6)
    sysm = pack_system([a, b], Harmonic(1e-3, 2.0), spec("multibody").block(system=mb))
    ip = sysm.P.i
    spans = []
    for s, st in enumerate(sysm.struts):
        sh = strut_header(ip, s)
        assert ip[sh + _slots.ST_MASS] == st.mass.start and ip[sh + _slots.ST_QUADRATURES] == st.quadratures
        assert ip[sh + _slots.ST_HISTORY] == st.history.start and ip[sh + _slots.ST_OUTPUTS] == st.outputs
        o = ip[sh + _slots.ST_VALVE_PARAMETERS]
        spans.append(sysm.P.f[o + _slots.VP_AREA])
    assert spans == [4e-6, 9e-6]
    assert ip[_slots.SYS_STRUTS] == 2 and ip[_slots.SYS_VALVE_SWITCHES] == 2 * blocks.VALVE_SWITCHES.size
    assert sysm.struts[1].states.start == sysm.struts[0].states.stop
    assert sysm.layout["mechanics"].start == sysm.struts[1].states.stop
    assert np.array_equal(sysm.history([1e-3, 2e-3]), [1e-3, 2e-3])  # no Jenkins: z_0 per strut
