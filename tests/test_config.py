"""The configuration loader: units at the edges, validation messages, round trips."""

import copy
import dataclasses
import tomllib

import numpy as np
import pytest

from airspring.io.config import (
    ConfigError,
    build_model,
    fragment_to_toml,
    load_config,
    load_toml,
    merge_fragment,
    model_to_dict,
    model_to_toml,
)
from airspring.io.quantities import describe, format_quantity, format_toml, parse_quantity, to_unit, unit_registry
from airspring.physics.elements import Coulomb, Jenkins, Masing, Maxwell, Spring
from airspring.physics.valves import LinearValve, OrificeValve, PressureLimitingValve


@pytest.fixture
def reference(reference_config_path):
    return load_toml(reference_config_path)


@pytest.fixture
def truth(data_dir):
    frag = load_toml(data_dir / "truth.toml")
    frag.pop("noise")  # noise levels of the synthetic data, not model parameters
    return frag


# -- quantities --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, unit, si",
    [
        ("1.5 L", "m^3", 1.5e-3),
        ("200 cm^2", "m^2", 0.02),
        ("-120 cm^2", "m^2", -0.012),
        ("4 mm^2", "m^2", 4e-6),
        ("9 bar", "Pa", 9e5),
        ("20 degC", "K", 293.15),
        ("68 degF", "K", 293.15),
        ("293.15 K", "K", 293.15),
        ("8 N/mm", "N/m", 8000.0),
        ("6.4 kN", "N", 6400.0),
        ("287.05 J/(kg*K)", "J/(kg*K)", 287.05),
        ("20 W/(m^2*K)", "W/(m^2*K)", 20.0),
        ("1e-8 kg/(s*Pa)", "kg/(s*Pa)", 1e-8),
        ("2e-11 m^2/Pa", "m^2/Pa", 2e-11),
        ("2 ms", "s", 0.002),
        ("-40 mm", "m", -0.04),
        (0.85, "", 0.85),
        ("0.85", "", 0.85),
        ("85 %", "", 0.85),
        (3, "", 3.0),
    ],
)
def test_parse_quantity_exact_si(text, unit, si):
    assert parse_quantity(text, unit, "k") == si


def test_parse_quantity_accepts_dimensionality_and_pint_quantities():
    ureg = unit_registry()
    assert ureg is unit_registry()
    assert parse_quantity("1.5 L", ureg.get_dimensionality("[length]**3"), "k") == 1.5e-3
    assert parse_quantity(ureg.Quantity(2, "bar"), "Pa", "k") == 2e5
    import pint

    other = pint.UnitRegistry()  # a user's own registry (float magnitudes)
    assert parse_quantity(other.Quantity(1.5, "L"), "m^3", "k") == 1.5e-3
    assert parse_quantity(other.Quantity(20, "degC"), "K", "k") == 293.15


@pytest.mark.parametrize(
    "text, unit, parts",
    [
        ("1.5 bar", "m^3", ['chamber[1].volume = "1.5 bar"', 'expected a volume (like "1.5 L")', "got a pressure"]),
        ("1.5", "m^3", ['"1.5"', "missing unit", "expected a volume"]),
        (1.5, "m^3", ["= 1.5:", "missing unit"]),
        ("1.5 lt", "m^3", ['unknown unit "lt"', "expected a volume"]),
        ("2 mm", "", ["expected a plain number", "got a length"]),
        (True, "Pa", ["= true", "expected a pressure"]),
        (["1 L"], "m^3", ["expected a single value", "got a list"]),
    ],
)
def test_parse_quantity_errors(text, unit, parts):
    with pytest.raises(ConfigError) as err:
        parse_quantity(text, unit, "chamber[1].volume")
    for part in parts:
        assert part in str(err.value)
    assert isinstance(err.value, ValueError)


def test_format_quantity_round_trips_exactly():
    rng = np.random.default_rng(1)
    for unit in ("Pa", "m^3", "m^2", "K", "N/m", "s", "kg/(s*Pa)", "m^2/Pa", "W/(m^2*K)", "J/(kg*K)"):
        for x in rng.standard_normal(50) * 10.0 ** rng.integers(-12, 8, 50):
            assert parse_quantity(format_quantity(x, unit), unit, "k") == x
    assert to_unit(9e5, "bar") == 9.0
    assert describe("N/m") == 'a stiffness (like "8 N/mm")'


# -- the reference file ------------------------------------------------------------------------


def test_reference_file_loads_exactly(reference_config_path):
    m = load_config(reference_config_path)
    assert m.name == "reference two-chamber LFD"
    assert m.n_chambers == 2 and m.chamber_names == ["upper", "lower"]
    assert [c.volume for c in m.chambers] == [1.5e-3, 1.5e-3]
    assert m.chambers[0].displacement_area(0.0) == 0.02 and m.chambers[1].displacement_area(0.0) == -0.012
    assert m.chambers[0].bearing_area(0.0) == 0.02 and m.chambers[1].bearing_area(0.0) == -0.012
    assert [c.wall_area for c in m.chambers] == [0.08, 0.08]
    assert m.initial_pressure == 9e5 and m.ambient_pressure == 1e5
    assert m.initial_temperature == 293.15 and m.ambient_temperature == 293.15
    assert m.heat_transfer_coefficient == 20.0
    assert m.gas.kappa == 1.4 and m.gas.gas_constant == 287.05
    (v,) = m.valves
    assert isinstance(v, OrificeValve) and v.between == (0, 1)
    assert v.area == 4e-6 and v.discharge_coefficient == 1.0 and v.laminar_pressure_ratio == 0.999
    assert m.static_force() == pytest.approx((9e5 - 1e5) * 0.008, rel=1e-9)
    assert m.elements == ()


def test_load_levelling(reference):
    data = copy.deepcopy(reference)
    del data["initial"]["pressure"]
    data["initial"]["load"] = "6.4 kN"
    m = build_model(data)
    assert m.initial_pressure == pytest.approx(9e5, rel=1e-12)
    assert m.static_force() == pytest.approx(6400.0, rel=1e-9)


def test_bearing_area_defaults_and_wall_area_default(reference):
    data = copy.deepcopy(reference)
    del data["chamber"][0]["bearing_area"], data["chamber"][0]["wall_area"]
    m = build_model(data)
    assert m.chambers[0].bearing_area(0.01) == 0.02 and m.chambers[0].wall_area == 0.0


def test_area_table_volume_integral(reference):
    data = copy.deepcopy(reference)
    data["chamber"][0]["displacement_area"] = {
        "z": ["-40 mm", "0 mm", "40 mm"],
        "value": ["108 cm^2", "110 cm^2", "112 cm^2"],
    }
    c = build_model(data).chambers[0]
    assert c.displacement_area(0.02) == pytest.approx(0.0111, rel=1e-12)
    assert c.volume_at(0.02) == pytest.approx(1.5e-3 - 0.02 * (0.011 + 0.0111) / 2, rel=1e-12)
    assert c.volume_at(-0.04) == pytest.approx(1.5e-3 + 0.04 * (0.011 + 0.0108) / 2, rel=1e-12)
    # held beyond the last knot
    assert c.volume_at(0.05) == pytest.approx(1.5e-3 - 0.04 * (0.011 + 0.0112) / 2 - 0.01 * 0.0112, rel=1e-12)
    assert c.bearing_area(0.02) == 0.02  # given separately, constant


def test_valve_kinds_schedule_elements_and_solver(reference):
    data = copy.deepcopy(reference)
    data["chamber"].append({"name": "reservoir", "volume": "0.5 L", "displacement_area": "0 m^2"})
    data["valve"] += [
        {"between": ["lower", "reservoir"], "kind": "linear", "conductance": "1e-8 kg/(s*Pa)"},
        {
            "between": ["upper", "reservoir"],
            "kind": "pressure_limiting",
            "opening_pressure": "0.5 bar",
            "area_resilience": "1e-11 m^2/Pa",
            "max_area": "10 mm^2",
            "leak_area": "0.1 mm^2",
        },
        {
            "between": ["upper", "reservoir"],
            "kind": "orifice",
            "schedule": {"time": ["0 s", "1 s"], "area": ["2 mm^2", "4 mm^2"]},
        },
    ]
    data["element"] = [
        {"kind": "spring", "stiffness": "8 N/mm"},
        {"kind": "coulomb", "slip_force": "30 N"},
        {"kind": "jenkins", "stiffness": "100 N/mm", "slip_force": "20 N"},
        {"kind": "masing", "stiffness": ["200 N/mm", "60 N/mm"], "slip_force": ["15 N", "25 N"]},
        {"kind": "maxwell", "stiffness": ["6 N/mm"], "relaxation_time": ["20 ms"], "elastic_stiffness": "1 N/mm"},
    ]
    data["solver"] = {"rtol": 1e-6, "max_newton": 20}
    m = build_model(data)
    lin, plv, sched = m.valves[1:]
    assert isinstance(lin, LinearValve) and lin.conductance == 1e-8 and lin.between == (1, 2)
    assert isinstance(plv, PressureLimitingValve)
    assert (plv.opening_pressure, plv.area_resilience, plv.max_area, plv.leak_area) == (5e4, 1e-11, 1e-5, 1e-7)
    assert plv.discharge_coefficient == 1.0
    t, a = sched.area_schedule()
    assert t.tolist() == [0.0, 1.0] and a.tolist() == [2e-6, 4e-6] and sched.area == 2e-6
    assert m.elements[0] == Spring(8000.0)
    assert m.elements[1] == Coulomb(30.0)
    assert m.elements[2] == Jenkins(1e5, 20.0)
    assert m.elements[3] == Masing((2e5, 6e4), (15.0, 25.0))
    assert m.elements[4] == Maxwell((6000.0,), (0.02,), 1000.0)
    assert m.solver.rtol == 1e-6 and m.solver.max_newton == 20 and m.solver.atol == 1e-10


def test_truth_bellows_parse_to_si(reference, truth):
    m = build_model(merge_fragment(reference, truth), source="truth")
    assert m.valves[0].discharge_coefficient == 0.85 and m.valves[0].area == 4e-6
    assert m.heat_transfer_coefficient == 12.0
    kinds = {e.kind: e for e in m.elements}
    assert kinds["masing"].stiffness == (2e5, 6e4, 1.5e4)
    assert kinds["masing"].slip_force == (15.0, 25.0, 20.0)
    assert kinds["spring"].stiffness == 8000.0
    assert kinds["maxwell"].stiffness == (6000.0, 4000.0, 3000.0, 2000.0)
    assert kinds["maxwell"].relaxation_time == (0.002, 0.02, 0.2, 2.0)
    assert kinds["maxwell"].elastic_stiffness == 0.0
    assert m.primitives.stiffness == 8000.0 and len(m.primitives.jenkins) == 3


# -- round trips -------------------------------------------------------------------------------


def _si(obj):
    """Every value of a model as nested plain data, arrays as lists (for exact comparison)."""
    if dataclasses.is_dataclass(obj):
        return (type(obj).__name__, {f.name: _si(getattr(obj, f.name)) for f in dataclasses.fields(obj)})
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (list, tuple)):
        return [_si(x) for x in obj]
    return obj


def test_model_to_toml_round_trip_reference(reference_config_path):
    m = load_config(reference_config_path)
    text = model_to_toml(m)
    assert _si(build_model(tomllib.loads(text))) == _si(m)


def test_model_to_toml_round_trip_everything(reference):
    data = copy.deepcopy(reference)
    data["chamber"][0]["displacement_area"] = {
        "z": ["-40 mm", "0 mm", "40 mm"],
        "value": ["108 cm^2", "110.3 cm^2", "112 cm^2"],
    }
    data["chamber"][1]["bearing_area"] = {"z": ["5 mm"], "value": ["-1.3 dm^2"]}
    data["chamber"].append({"name": 'res "3"', "volume": "0.7 L", "displacement_area": "0 m^2"})
    data["valve"] += [
        {"between": ["lower", 'res "3"'], "kind": "linear", "conductance": "1.3e-8 kg/(s*Pa)"},
        {
            "between": ["upper", 'res "3"'],
            "kind": "pressure_limiting",
            "opening_pressure": "0.37 bar",
            "area_resilience": "1.1e-11 m^2/Pa",
            "max_area": "10 mm^2",
            "discharge_coefficient": 0.7,
        },
        {
            "between": ["upper", 'res "3"'],
            "kind": "orifice",
            "schedule": {"time": ["0 s", "0.1 s"], "area": ["2 mm^2", "4.1 mm^2"]},
        },
    ]
    data["bellows"] = {
        "coulomb": {"slip_force": "31 N"},
        "jenkins": [{"stiffness": "1 N/mm", "slip_force": "2 N"}],
        "masing": {"stiffness": ["200 N/mm"], "slip_force": ["15 N"]},
        "maxwell": {
            "stiffness": ["6 N/mm", "4 N/mm"],
            "relaxation_time": ["2 ms", "0.3 s"],
            "elastic_stiffness": "7.7 N/mm",
        },
    }
    data["gas"]["kappa"] = 1.39
    data["ambient"]["temperature"] = "-3.3 degC"
    data["solver"] = {"shooting_tol": 3e-10, "warmup_cycles": 5}
    m = build_model(data)
    m2 = build_model(tomllib.loads(model_to_toml(m)))
    assert _si(m2) == _si(m)
    assert model_to_dict(m)["chamber"][0]["volume"] == "0.0015 m^3"


def test_fragment_to_toml_and_merge(reference):
    fragment = {
        "valve": {"discharge_coefficient": 0.85},
        "heat_transfer": {"coefficient": "12 W/(m^2*K)"},
        "bellows": {"spring": {"stiffness": 8000.0}, "masing": {"stiffness": [2e5, 6e4], "slip_force": ["15 N", 25.0]}},
    }
    text = fragment_to_toml(fragment)
    assert "[valve]" in text and "[bellows.masing]" in text and '"8000.0 N/m"' in text
    parsed = tomllib.loads(text)
    assert parsed["bellows"]["masing"]["slip_force"] == ["15 N", "25.0 N"]
    base = copy.deepcopy(reference)
    base["element"] = [{"kind": "coulomb", "slip_force": "30 N"}]
    merged = merge_fragment(base, parsed)
    assert base["element"] and "bellows" not in base  # inputs unchanged
    m = build_model(merged)
    assert m.valves[0].discharge_coefficient == 0.85 and m.heat_transfer_coefficient == 12.0
    assert [e.kind for e in m.elements] == ["spring", "masing"]
    assert m.elements[1].stiffness == (2e5, 6e4)


def test_merge_rules(reference):
    two = copy.deepcopy(reference)
    two["valve"].append(dict(two["valve"][0], area="2 mm^2"))
    merged = merge_fragment(two, {"valve": {"discharge_coefficient": 0.9}, "initial": {"load": "6.4 kN"}})
    assert [v["discharge_coefficient"] for v in merged["valve"]] == [0.9, 0.9]
    assert [v["area"] for v in merged["valve"]] == ["4 mm^2", "2 mm^2"]
    assert "pressure" not in merged["initial"] and merged["initial"]["temperature"] == "20 degC"
    assert build_model(merged).initial_pressure == pytest.approx(9e5, rel=1e-12)
    no_valve = {k: v for k, v in reference.items() if k != "valve"}
    with pytest.raises(ConfigError, match="has none"):
        merge_fragment(no_valve, {"valve": {"discharge_coefficient": 0.9}})


def test_format_toml_shapes():
    text = format_toml({"a": 1, "t": {"x": "1 m", "sub": {"y": True}}, "arr": [{"k": {"z": [1.0, 2.0]}}]})
    assert tomllib.loads(text) == {"a": 1, "t": {"x": "1 m", "sub": {"y": True}}, "arr": [{"k": {"z": [1.0, 2.0]}}]}


# -- bad input ---------------------------------------------------------------------------------


def _set(path, value):
    """A mutation of the reference dict: set (or with value ... delete) the entry at ``path``."""

    def mutate(d):
        *head, last = path
        for k in head:
            d = d[k]
        if value is ...:
            del d[last]
        else:
            d[last] = value

    return mutate


BAD = [
    (
        "wrong dimension",
        _set(("chamber", 1, "volume"), "1.5 bar"),
        ['chamber[1].volume = "1.5 bar"', 'expected a volume (like "1.5 L")', "got a pressure"],
    ),
    ("missing unit", _set(("chamber", 0, "volume"), 1.5), ["chamber[0].volume = 1.5", "missing unit", "volume"]),
    ("missing unit str", _set(("initial", "pressure"), "9"), ['initial.pressure = "9"', "missing unit", "pressure"]),
    ("unknown unit", _set(("ambient", "pressure"), "1 barr"), ['ambient.pressure = "1 barr"', "unknown unit"]),
    ("unknown section", _set(("chambers",), []), ["chambers", "unknown section", "did you mean 'chamber'?"]),
    (
        "unknown key",
        _set(("chamber", 0, "volum"), "1 L"),
        ['chamber[0].volum = "1 L"', "unknown key", "did you mean 'volume'?"],
    ),
    ("unknown gas key", _set(("gas", "kapa"), 1.4), ["gas.kapa = 1.4", "did you mean 'kappa'?"]),
    (
        "missing key",
        _set(("chamber", 0, "volume"), ...),
        ["chamber[0].volume", "missing required key", 'expected a volume (like "1.5 L")'],
    ),
    ("missing name", _set(("chamber", 1, "name"), ...), ["chamber[1].name", "missing required key"]),
    ("missing chambers", _set(("chamber",), ...), ["chamber", "missing required section"]),
    ("single chamber table", _set(("chamber",), {"name": "a"}), ["chamber", "expected an array of tables"]),
    (
        "non-positive volume",
        _set(("chamber", 0, "volume"), "-1 L"),
        ['chamber[0].volume = "-1 L"', 'expected a positive volume (like "1.5 L")'],
    ),
    ("zero volume", _set(("chamber", 0, "volume"), "0 L"), ['chamber[0].volume = "0 L"', "expected a positive volume"]),
    (
        "negative wall",
        _set(("chamber", 0, "wall_area"), "-1 m^2"),
        ['chamber[0].wall_area = "-1 m^2"', "expected a non-negative area"],
    ),
    ("duplicate chamber", _set(("chamber", 1, "name"), "upper"), ['chamber[1].name = "upper"', "unique"]),
    (
        "unknown chamber",
        _set(("valve", 0, "between"), ["upper", "lowr"]),
        ['valve[0].between = ["upper", "lowr"]', "unknown chamber 'lowr'", "did you mean 'lower'?"],
    ),
    ("same chamber", _set(("valve", 0, "between"), ["upper", "upper"]), ["valve[0].between", "two different"]),
    ("between shape", _set(("valve", 0, "between"), "upper"), ['valve[0].between = "upper"', "two chamber names"]),
    (
        "unknown valve kind",
        _set(("valve", 0, "kind"), "orifise"),
        ['valve[0].kind = "orifise"', "unknown valve kind", "did you mean 'orifice'?", "pressure_limiting"],
    ),
    ("missing valve kind", _set(("valve", 0, "kind"), ...), ["valve[0].kind", "missing required key", "orifice"]),
    ("missing valve area", _set(("valve", 0, "area"), ...), ["valve[0].area", "missing required key", "area"]),
    ("wrong valve key", _set(("valve", 0, "conductance"), "1e-8 kg/(s*Pa)"), ["valve[0].conductance", "unknown key"]),
    (
        "dimensionless with unit",
        _set(("valve", 0, "discharge_coefficient"), "1 mm"),
        ['valve[0].discharge_coefficient = "1 mm"', "expected a plain number", "got a length"],
    ),
    (
        "physics error wrapped",
        _set(("valve", 0, "laminar_pressure_ratio"), 0.3),
        ["valve[0]", "laminar_pressure_ratio = 0.3", "critical ratio"],
    ),
    (
        "unknown element kind",
        _set(("element",), [{"kind": "maxwel", "stiffness": ["1 N/mm"]}]),
        ['element[0].kind = "maxwel"', "unknown element kind", "did you mean 'maxwell'?"],
    ),
    (
        "unknown bellows kind",
        _set(("bellows",), {"masng": {"stiffness": ["1 N/mm"], "slip_force": ["1 N"]}}),
        ["bellows.masng", "unknown element kind", "did you mean 'masing'?"],
    ),
    (
        "list lengths",
        _set(("bellows",), {"masing": {"stiffness": ["1 N/mm", "2 N/mm"], "slip_force": ["1 N"]}}),
        ["bellows.masing", "list lengths differ", "stiffness has 2", "slip_force has 1", "equal length"],
    ),
    (
        "element missing key",
        _set(("element",), [{"kind": "jenkins", "stiffness": "1 N/mm"}]),
        ["element[0].slip_force", "missing required key", "a force"],
    ),
    (
        "element list unit",
        _set(("element",), [{"kind": "masing", "stiffness": ["1 N", "2 N/mm"], "slip_force": ["1 N", "1 N"]}]),
        ['element[0].stiffness[0] = "1 N"', "expected a stiffness", "got a force"],
    ),
    (
        "element and bellows",
        lambda d: d.update(
            element=[{"kind": "spring", "stiffness": "1 N/mm"}], bellows={"spring": {"stiffness": "1 N/mm"}}
        ),
        ["bellows", "not both"],
    ),
    ("pressure and load", _set(("initial", "load"), "6.4 kN"), ["initial", "pressure", "load", "not both"]),
    ("neither pressure nor load", _set(("initial", "pressure"), ...), ["initial.pressure", "missing", "load"]),
    (
        "temperature absolute",
        _set(("initial", "temperature"), "-300 degC"),
        ['initial.temperature = "-300 degC"', "expected a positive (absolute) temperature"],
    ),
    (
        "area table lengths",
        _set(("chamber", 0, "displacement_area"), {"z": ["0 mm", "1 mm"], "value": ["1 cm^2"]}),
        ["chamber[0].displacement_area", "list lengths differ"],
    ),
    (
        "area table order",
        _set(("chamber", 0, "displacement_area"), {"z": ["1 mm", "0 mm"], "value": ["1 cm^2", "1 cm^2"]}),
        ['chamber[0].displacement_area.z = ["1 mm", "0 mm"]', "strictly increasing"],
    ),
    (
        "area table key",
        _set(("chamber", 0, "displacement_area"), {"z": ["1 mm"], "values": ["1 cm^2"]}),
        ["chamber[0].displacement_area.values", "did you mean 'value'?"],
    ),
    (
        "schedule lengths",
        _set(("valve", 0, "schedule"), {"time": ["0 s", "1 s"], "area": ["1 mm^2"]}),
        ["valve[0].schedule", "list lengths differ"],
    ),
    (
        "schedule order",
        _set(("valve", 0, "schedule"), {"time": ["1 s", "0 s"], "area": ["1 mm^2", "1 mm^2"]}),
        ["valve[0].schedule.time", "increasing"],
    ),
    ("solver type", _set(("solver",), {"max_newton": 2.5}), ["solver.max_newton = 2.5", "integer"]),
    ("solver key", _set(("solver",), {"rtoll": 1e-6}), ["solver.rtoll", "did you mean 'rtol'?"]),
    ("name type", _set(("name",), 3), ["name = 3", "string"]),
]


@pytest.mark.parametrize("mutate, parts", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_messages(reference, mutate, parts):
    data = copy.deepcopy(reference)
    mutate(data)
    with pytest.raises(ConfigError) as err:
        build_model(data, source="my.toml")
    msg = str(err.value)
    assert msg.startswith("my.toml: ")
    for part in parts:
        assert part in msg, msg


def test_file_errors_name_the_file(tmp_path, reference_config_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(ConfigError, match="nope.toml: configuration file not found"):
        load_config(missing)
    bad = tmp_path / "broken.toml"
    bad.write_text('name = "x"\n[gas]\nkappa 1.4\n')
    with pytest.raises(ConfigError) as err:
        load_config(bad)
    assert "broken.toml" in str(err.value) and "TOML syntax error" in str(err.value)
    assert "line 3" in str(err.value) and "kappa 1.4" in str(err.value)
    wrong = tmp_path / "wrong.toml"
    wrong.write_text(reference_config_path.read_text().replace('volume = "1.5 L"', 'volume = "1.5 bar"', 1))
    with pytest.raises(ConfigError) as err:
        load_config(wrong)
    assert str(err.value).startswith(str(wrong) + ': chamber[0].volume = "1.5 bar": expected a volume')
    assert err.value.key == "chamber[0].volume" and err.value.value == "1.5 bar"
    assert err.value.source == str(wrong)


def test_name_defaults_to_file_stem(tmp_path, reference_config_path):
    f = tmp_path / "my_lfd.toml"
    f.write_text(reference_config_path.read_text().replace('name = "reference two-chamber LFD"', ""))
    assert load_config(f).name == "my_lfd"
    assert build_model({k: v for k, v in load_toml(f).items()}).name == "LFD"
