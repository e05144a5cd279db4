"""Design variables: configuration paths, bounds with units, the setter round trip."""

import pytest

from airspring.io.config import build_model
from airspring.io.errors import ConfigError
from airspring.io.quantities import load_toml
from airspring.vehicle.design import column_name, get_value, parse_vary, set_value


@pytest.fixture
def data(reference_config_path):
    return load_toml(reference_config_path)


@pytest.mark.parametrize(
    "path,value,attribute",
    [
        ("valve[0].area", 7.25e-6, lambda m: m.valves[0].area),
        ("chamber[lower].volume", 2.125e-3, lambda m: m.chambers[1].volume),
        ("chamber[0].wall_area", 0.0913, lambda m: m.chambers[0].wall_area),
        ("heat_transfer.coefficient", 37.5, lambda m: m.heat_transfer_coefficient),
        ("initial.pressure", 8.75e5, lambda m: m.initial_pressure),
        ("valve[0].discharge_coefficient", 0.61, lambda m: m.valves[0].discharge_coefficient),
    ],
)
def test_set_value_round_trips_through_the_configuration_reader(data, path, value, attribute):
    changed = set_value(data, path, value)
    # written in the SI unit with repr precision: the reader gives back the identical float
    assert attribute(build_model(changed)) == value
    assert get_value(changed, path) == value
    assert get_value(data, path) != value  # the input is not changed


def test_set_value_creates_an_optional_vehicle_key(data):
    data = {**data, "vehicle": {"body_mass": "600 kg"}}
    assert get_value(data, "vehicle.tire_damping") is None
    changed = set_value(data, "vehicle.tire_damping", 120.0)
    assert changed["vehicle"]["tire_damping"] == "120.0 N*s/m"
    assert "tire_damping" not in data["vehicle"]


def test_element_paths(data):
    data = {
        **data,
        "element": [
            {"kind": "spring", "stiffness": "5 N/mm"},
            {"kind": "jenkins", "stiffness": "200 N/mm", "slip_force": "20 N"},
        ],
    }
    v = parse_vary("element[1].slip_force=5N:60N", data)
    assert (v.low, v.high, v.unit) == (5.0, 60.0, "N")
    assert build_model(set_value(data, v.path, 33.0)).elements[1].slip_force == 33.0


def test_parse_vary_bounds_and_columns(data):
    v = parse_vary("valve[0].area=1mm^2:20mm^2", data)
    assert (v.low, v.high, v.unit, v.column) == (pytest.approx(1e-6), pytest.approx(2e-5), "mm^2", "valve[0].area_mm2")
    assert v.display(4e-6) == pytest.approx(4.0)
    v = parse_vary("chamber[upper].volume = 1 L : 2.5 L", data)
    assert v.low == pytest.approx(1e-3) and v.column == "chamber[upper].volume_l"
    assert column_name("heat_transfer.coefficient", "W/(m^2*K)") == "heat_transfer.coefficient_w_per_m2_k"


@pytest.mark.parametrize(
    "text,match",
    [
        ("valve[0].aera=1mm^2:2mm^2", r"valve\[0\]\.aera: unknown key; did you mean 'area'\?"),
        ("chamber[lowr].volume=1L:2L", r"no \[\[chamber\]\] named 'lowr'; did you mean 'lower'\?"),
        ("chamber[5].volume=1L:2L", r"index 5 out of range: the configuration has 2 \[\[chamber\]\]"),
        ("vehicel.body_mass=1kg:2kg", r"no \[vehicel\] table.*did you mean 'vehicle'\?"),
        ("valve[0].area=1bar:2bar", r"valve\[0\]\.area = \"1bar\": expected an area .*got a pressure"),
        ("valve[0].area=1:2", r"missing unit; expected an area"),
        ("valve[0].area=2mm^2:1mm^2", "expected LOW < HIGH"),
        ("valve[0].area=1mm^2", "expected LOW:HIGH"),
        ("valve[0].area", "expected PATH=LOW:HIGH"),
        ("valve[0].kind=1:2", "not a quantity"),
        ("element[0].slip_force=1N:2N", r"no \[\[element\]\] tables"),
        ("valve[0]..area=1mm^2:2mm^2", "expected a configuration path"),
    ],
)
def test_parse_vary_errors(data, text, match):
    with pytest.raises(ConfigError, match=match):
        parse_vary(text, data)
