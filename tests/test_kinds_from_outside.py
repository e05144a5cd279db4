"""A valve kind and an element kind added from the outside, in this test alone (no package edit).

A kind carries its own behaviour. Here a round orifice given by its diameter (it maps
itself onto the kernel's orifice law with the area pi d^2/4) and a standard linear solid element
(a spring and one Maxwell branch) are registered, written into a configuration and run through
``airspring check``, ``linear`` and ``harmonic``. Each is compared with the equivalent built-in
configuration (orifice of area pi d^2/4; spring + maxwell element) and with closed forms.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import ClassVar

import numpy as np
import pytest

from airspring.analysis import linear as L
from airspring.io.config import load_config, model_to_toml, quantity_units
from airspring.io.quantities import format_quantity
from airspring.physics.elements import (
    ELEMENT_KINDS,
    Element,
    Primitives,
    register_element_kind,
    unregister_element_kind,
)
from airspring.physics.valves import (
    ORIFICE,
    VALVE_KINDS,
    Valve,
    check_orifice_coefficients,
    check_value,
    law_parameters,
    register_valve_kind,
    unregister_valve_kind,
)

D = 2.5e-3  # orifice diameter [m]
AREA = math.pi * D**2 / 4  # its area, as the kind computes it [m^2], 4.909 mm^2
KS, KD, TAU = 20e3, 50e3, 0.02  # standard linear solid: static and dynamic stiffness [N/m], relaxation time [s]


@dataclasses.dataclass(frozen=True)
class RoundOrifice(Valve):
    """An orifice given by its diameter [m]: the kernel's orifice law with the area pi d^2/4."""

    diameter: float = 0.0
    discharge_coefficient: float = 1.0
    laminar_pressure_ratio: float = 0.999
    code: ClassVar[int] = ORIFICE
    kind: ClassVar[str] = "round_orifice"
    units: ClassVar[dict] = {"diameter": "m", "discharge_coefficient": "", "laminar_pressure_ratio": ""}
    optional: ClassVar[tuple] = ("discharge_coefficient", "laminar_pressure_ratio")
    sized_by_area: ClassVar[bool] = True

    def __post_init__(self):
        check_value("diameter", self.diameter, allow_zero=True)
        check_orifice_coefficients(self.discharge_coefficient, self.laminar_pressure_ratio)

    def parameters(self):
        return law_parameters(
            area=math.pi * self.diameter**2 / 4,
            discharge_coefficient=self.discharge_coefficient,
            laminar_pressure_ratio=self.laminar_pressure_ratio,
        )

    def with_area(self, area):
        return dataclasses.replace(self, diameter=math.sqrt(4 * area / math.pi))


@dataclasses.dataclass(frozen=True)
class StandardLinearSolid(Element):
    """Zener element: static stiffness k_s [N/m], dynamic stiffness k_d [N/m] (f -> inf), relaxation time [s]."""

    static_stiffness: float
    dynamic_stiffness: float
    relaxation_time: float
    kind: ClassVar[str] = "standard_linear_solid"
    units: ClassVar[dict] = {"static_stiffness": "N/m", "dynamic_stiffness": "N/m", "relaxation_time": "s"}

    def primitives(self):
        return Primitives(
            stiffness=self.static_stiffness,
            maxwell=((self.dynamic_stiffness - self.static_stiffness, self.relaxation_time),),
        )


@pytest.fixture
def outside_kinds():
    register_valve_kind(RoundOrifice)
    register_element_kind(StandardLinearSolid)
    try:
        yield
    finally:
        unregister_valve_kind("round_orifice")
        unregister_element_kind("standard_linear_solid")


def _config(reference_config_path, valve: str, element: str) -> str:
    text = reference_config_path.read_text()
    head, _ = text.split("[[valve]]")
    return head + '[[valve]]\nbetween = ["upper", "lower"]\n' + valve + "\n" + element


@pytest.fixture
def configs(tmp_path, reference_config_path, outside_kinds):
    """The configuration with the new kinds, and the equivalent one with built-in kinds."""
    new = _config(
        reference_config_path,
        f'kind = "round_orifice"\ndiameter = "{D * 1e3!r} mm"\n',
        '[[element]]\nkind = "standard_linear_solid"\n'
        f'static_stiffness = "{KS * 1e-3!r} N/mm"\ndynamic_stiffness = "{KD * 1e-3!r} N/mm"\n'
        f'relaxation_time = "{TAU * 1e3!r} ms"\n',
    )
    old = _config(
        reference_config_path,
        f'kind = "orifice"\narea = "{format_quantity(AREA, "m^2")}"\n',
        f'[[element]]\nkind = "spring"\nstiffness = "{format_quantity(KS, "N/m")}"\n\n'
        f'[[element]]\nkind = "maxwell"\nstiffness = ["{format_quantity(KD - KS, "N/m")}"]\n'
        f'relaxation_time = ["{format_quantity(TAU, "s")}"]\n',
    )
    (tmp_path / "new.toml").write_text(new)
    (tmp_path / "old.toml").write_text(old)
    return tmp_path / "new.toml", tmp_path / "old.toml"


def test_the_new_kinds_load_with_their_units(configs):
    new, old = (load_config(p) for p in configs)
    (v,) = new.valves
    assert isinstance(v, RoundOrifice) and v.diameter == pytest.approx(D, rel=1e-15)  # "2.5 mm" parsed exactly
    assert v.parameters()[0] == pytest.approx(AREA, rel=1e-15)
    assert new.elements == (StandardLinearSolid(KS, KD, TAU),)
    # the unit table of the format is built from the registered kinds
    units = quantity_units()
    assert units["diameter"] == "m" and units["dynamic_stiffness"] == "N/m"
    # the kernels see the same law and parameters as for the equivalent built-in model (bit for bit)
    assert v.code == old.valves[0].code
    np.testing.assert_array_equal(v.parameters(), old.valves[0].parameters())
    assert new.primitives == old.primitives
    # and the model writes back with the kind's units
    assert 'diameter = "0.0025 m"' in model_to_toml(new)


def test_check_linear_harmonic_on_the_cli(cli, configs, tmp_path):
    new, old = configs
    r = cli("check", new)
    assert r.exit_code == 0, r.stderr
    assert "round_orifice" in r.stdout and "diameter 2.5 mm" in r.stdout
    assert "standard_linear_solid" in r.stdout and "configuration OK" in r.stdout

    lin = [json.loads(cli("linear", p, "--json").stdout) for p in (new, old)]
    for key in ("c0_n_per_mm", "c_inf_n_per_mm", "tau_s", "f0_hz"):
        assert lin[0][key] == pytest.approx(lin[1][key], rel=1e-12), key  # same law, same parameters
    assert lin[0]["f0_equivalent_hz"] == pytest.approx(lin[1]["f0_equivalent_hz"], rel=1e-12)
    # f0 by hand: G = alpha A sqrt(2/(R T0)) psi(pi_lam)/(1 - pi_lam), tau = V1 V2/(kappa R T0 G (V1 + V2))
    k, r_, t0, pil = 1.4, 287.05, 293.15, 0.999
    psi = math.sqrt(k / (k - 1) * (pil ** (2 / k) - pil ** ((k + 1) / k)))
    g = AREA * math.sqrt(2 / (r_ * t0)) * psi / (1 - pil)
    tau = 1.5e-3 * 1.5e-3 / (k * r_ * t0 * g * 3e-3)
    assert lin[0]["tau_s"] == pytest.approx(tau, rel=1e-12)  # two closed forms, rounding only

    summaries = []
    for p, name in ((new, "hn"), (old, "ho")):
        r = cli("harmonic", p, "-a", 1, "-f", 5, "--out", tmp_path / name)
        assert r.exit_code == 0, r.stderr
        summaries.append(json.loads((tmp_path / name / "summary.json").read_text()))
    a, b = summaries
    assert a["converged"] and b["converged"]
    for key in ("cdyn_n_per_mm", "wd_j", "cdyn_elements_n_per_mm", "wd_elements_j", "loss_angle_deg"):
        # identical kernel inputs give identical results; 1e-12 leaves room for nothing but rounding
        assert a[key] == pytest.approx(b[key], rel=1e-12), key
    # the element part is linear: |K_el(5 Hz)| of the standard linear solid; the Maxwell force is
    # integrated to rtol 1e-8 and the loop extremes are refined, so 1e-6 is ample
    kel = StandardLinearSolid(KS, KD, TAU).linearized().complex_stiffness(5.0)
    assert a["cdyn_elements_n_per_mm"] == pytest.approx(abs(kel) * 1e-3, rel=1e-6)  # measured 1.1e-8
    assert a["wd_elements_j"] == pytest.approx(math.pi * 1e-6 * kel.imag, rel=1e-6)


def test_linear_theory_uses_the_kinds_own_linearization(configs):
    new = load_config(configs[0])
    f = np.array([0.0, 0.3, 8.0, 100.0])
    # the bellows' part of K(f) is the element's own linearization, k_s + (k_d - k_s) i w tau/(1 + i w tau)
    bellows = L.complex_stiffness(new, f) - L.complex_stiffness(new, f, elements=False)
    iwt = 2j * np.pi * f * TAU
    np.testing.assert_allclose(bellows, KS + (KD - KS) * iwt / (1 + iwt), rtol=1e-9)  # linear solve vs closed form
    # the describing function of the round orifice is the orifice law's at the same area
    old = load_config(configs[1])
    for dp in (500.0, 2e4, 3e5):
        assert L.first_harmonic_conductance(new.valves[0], new, dp) == pytest.approx(
            L.first_harmonic_conductance(old.valves[0], old, dp), rel=1e-12
        )


def test_with_area_of_the_new_kind(configs):
    from airspring.analysis.sweep import with_valve_area

    m = with_valve_area(load_config(configs[0]), 2e-6)
    assert m.valves[0].parameters()[0] == pytest.approx(2e-6, rel=1e-14)


def test_registration_checks_what_the_configuration_and_kernels_need(outside_kinds):
    @dataclasses.dataclass(frozen=True)
    class NoUnits(Valve):
        width: float = 0.0
        code: ClassVar[int] = ORIFICE
        kind: ClassVar[str] = "no_units"

        def parameters(self):
            return np.zeros(8)

    with pytest.raises(TypeError, match="no unit for width"):
        register_valve_kind(NoUnits)

    @dataclasses.dataclass(frozen=True)
    class NewLaw(Valve):
        code: ClassVar[int] = 7
        kind: ClassVar[str] = "new_law"
        units: ClassVar[dict] = {}

        def parameters(self):
            return np.zeros(8)

    with pytest.raises(TypeError, match="expected a kernel law"):
        register_valve_kind(NewLaw)
    assert "no_units" not in VALVE_KINDS and "new_law" not in VALVE_KINDS
    assert "standard_linear_solid" in ELEMENT_KINDS


def test_the_configuration_reads_the_kinds_units_and_optional_keys(configs):
    from airspring.io.config import ConfigError, build_model, load_toml

    data = load_toml(configs[0])
    del data["valve"][0]["diameter"]
    with pytest.raises(
        ConfigError, match=r'valve\[0\].diameter: missing required key; expected a length \(like "40 mm"\)'
    ):
        build_model(data)
    data["valve"][0]["diameter"] = "2.5 bar"
    with pytest.raises(ConfigError, match=r"expected a length .*got a pressure"):
        build_model(data)
    data["valve"][0]["diameter"] = "2.5 mm"
    data["valve"][0]["discharge_coefficient"] = 1.5  # the kind's own check
    with pytest.raises(ConfigError, match="not physical"):
        build_model(data)
    del data["element"][0]["relaxation_time"]
    data["valve"][0]["discharge_coefficient"] = 0.8
    with pytest.raises(ConfigError, match=r"element\[0\].relaxation_time: missing required key; expected a time"):
        build_model(data)


def test_a_taken_name_is_refused(outside_kinds):
    @dataclasses.dataclass(frozen=True)
    class Impostor(RoundOrifice):
        pass

    with pytest.raises(ValueError, match="'round_orifice' is taken by .*RoundOrifice"):
        register_valve_kind(Impostor)
    register_valve_kind(RoundOrifice)  # the same class again: fine
    assert register_valve_kind(Impostor, replace=True) is Impostor and VALVE_KINDS["round_orifice"] is Impostor
