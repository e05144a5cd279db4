"""The Python API of ``characterize``: inputs with units, clear errors for bad ones, and the
two protocols behind one builder of the characteristics."""

from __future__ import annotations

import math

import numpy as np
import pint
import pytest

import airspring as asp
from airspring.analysis import harmonic
from airspring.analysis.harmonic import characterize
from airspring.io.errors import ConfigError
from helpers_models import reference


@pytest.fixture(scope="module")
def model():
    return reference()


@pytest.fixture(scope="module")
def plain(model):
    return characterize(model, 1e-3, 2.0)


@pytest.mark.parametrize("amplitude, frequency", [("1 mm", "2 Hz"), ("0.1 cm", 2.0), (1e-3, "2 1/s")])
def test_quantities_with_units(model, plain, amplitude, frequency):
    # a string with units is converted to SI: the same point to the last bit
    r = characterize(model, amplitude, frequency)
    assert r.amplitude == pytest.approx(1e-3, rel=1e-15) and r.frequency == pytest.approx(2.0, rel=1e-15)
    assert r.cdyn == plain.cdyn and r.wd == plain.wd


def test_pint_quantity(model, plain):
    ureg = pint.UnitRegistry()
    r = characterize(model, 1.0 * ureg.mm, 2.0 * ureg.Hz, offset=0.0 * ureg.mm)
    assert r.cdyn == plain.cdyn


def test_numpy_scalar_is_a_number(model, plain):
    assert characterize(model, np.float64(1e-3), np.float32(2.0)).cdyn == pytest.approx(plain.cdyn, rel=1e-12)


@pytest.mark.parametrize("amplitude", [np.array([1e-3, 2e-3]), [1e-3], None, True])
def test_amplitude_of_the_wrong_type(model, amplitude):
    with pytest.raises(TypeError, match=r"amplitude = .*expected an amplitude.*'1 mm'.*airspring.sweep"):
        characterize(model, amplitude, 2.0)


def test_amplitude_with_the_wrong_unit(model):
    with pytest.raises(ConfigError, match=r"amplitude.*1 bar"):
        characterize(model, "1 bar", 2.0)


def test_offset_nan(model):
    with pytest.raises(ValueError, match=r"offset = nan m: expected a finite static compression"):
        characterize(model, 1e-3, 2.0, offset=math.nan)


def test_cycles_must_be_whole(model):
    with pytest.raises(ValueError, match=r"cycles = 2.5: expected a whole number of at least 2"):
        characterize(model, 1e-3, 2.0, protocol="cycles", cycles=2.5)
    with pytest.raises(ValueError, match=r"cycles = 1: expected a whole number of at least 2"):
        characterize(model, 1e-3, 2.0, protocol="cycles", cycles=1)
    assert characterize(model, 1e-3, 2.0, protocol="cycles", cycles=5.0).periods == 5  # 5.0 is whole


def test_cycles_without_the_cycles_protocol(model):
    # chosen and documented: an error, not silently ignored
    with pytest.raises(ValueError, match=r"cycles = 5 applies to protocol='cycles'"):
        characterize(model, 1e-3, 2.0, cycles=5)
    with pytest.raises(ValueError, match=r"cycles = 5 applies to protocol='cycles'"):
        asp.sweep(model, [1e-3], [1.0], cycles=5, workers=1, progress=False)


def test_cycles_protocol_default(model):
    assert characterize(model, 1e-3, 2.0, protocol="cycles").periods == harmonic.DEFAULT_CYCLES


def test_unknown_protocol(model):
    with pytest.raises(ValueError, match=r"protocol = 'cycle'.*did you mean 'cycles'"):
        characterize(model, 1e-3, 2.0, protocol="cycle")


# -- one function per protocol, one builder of the characteristics -------------------------------


def test_protocols_share_the_builder(model, monkeypatch):
    # both protocols hand their recorded period to the same builder (_result), which computes the
    # loop characteristics and the validity; the cycles protocol's W_d comes from its samples
    seen = []
    real = harmonic._result

    def spy(model, exc, protocol, run, *a):
        seen.append((protocol, run.wd_gas is None))
        return real(model, exc, protocol, run, *a)

    monkeypatch.setattr(harmonic, "_result", spy)
    characterize(model, 1e-3, 2.0)
    characterize(model, 1e-3, 2.0, protocol="cycles", cycles=3)
    assert seen == [("periodic", False), ("cycles", True)]


def test_rig_protocol_last_cycle_against_the_periodic_state(model, plain):
    # 40 cycles from rest at 2 Hz, thermal time constant m c_v/(h A_W) = 7 s = 14 cycles: the last
    # cycle is within 1e-3 of the periodic state (measured 6.5e-5 in c_dyn, 2.5e-5 in W_d)
    rig = characterize(model, 1e-3, 2.0, protocol="cycles", cycles=40)
    assert rig.converged and rig.valid and rig.protocol == "cycles" and rig.state is None
    assert rig.cdyn == pytest.approx(plain.cdyn, rel=1e-3)
    assert plain.state is not None and plain.jacobian is not None and plain.protocol == "periodic"


def test_result_reports_validity(plain):
    s = plain.summary()
    assert s["converged"] is True and s["valid"] is True and s["validity"] == ""
    assert plain.ok and plain.warning() == "" and plain.thermal is None
