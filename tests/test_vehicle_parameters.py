"""The vehicle's parameters are declared once (vehicle/parameters.py): the configuration, the design variables'
units and the cars' checks follow the declaration, and there is one gravity constant."""

import pytest

from airspring.analysis import coupled
from airspring.io.errors import ConfigError
from airspring.numerics.mechanics import quarter_car as quarter_car_mechanics
from airspring.physics.constants import STANDARD_GRAVITY
from airspring.vehicle import config, design, parameters
from airspring.vehicle.car import QuarterCar
from airspring.vehicle.full_car import FullCar
from helpers_models import reference


def test_one_gravity_constant():
    assert STANDARD_GRAVITY == 9.80665  # ISO 80000-3
    assert parameters.DEFAULTS["gravity"] is STANDARD_GRAVITY
    assert quarter_car_mechanics.DEFAULTS["gravity"] is STANDARD_GRAVITY
    assert coupled.G is STANDARD_GRAVITY
    assert QuarterCar.__dataclass_fields__["gravity"].default is STANDARD_GRAVITY
    assert FullCar.__dataclass_fields__["gravity"].default is STANDARD_GRAVITY


def test_the_configuration_and_the_design_units_follow_the_declaration():
    assert config.VEHICLE_KEYS == tuple(p.key for p in parameters.QUARTER_CAR)
    for p in (*parameters.QUARTER_CAR, *parameters.FULL_CAR, *parameters.AXLE):
        assert design.unit_of(f"vehicle.{p.key}") == p.unit == parameters.UNITS[p.key]
    data = {"vehicle": {"body_mass": "600 kg", "wheel_mass": "55 kg", "tire_stiffness": "280 kN/m"}}
    v = config.vehicle_parameters(data)
    assert v["tire_damping"] == 0.0 and v["gravity"] == STANDARD_GRAVITY  # the declared defaults
    with pytest.raises(ConfigError, match=r"vehicle\.tire_damping.*expected a non-negative"):
        config.vehicle_parameters({"vehicle": {**data["vehicle"], "tire_damping": "-1 N*s/m"}})


@pytest.mark.parametrize(
    "key, value", [("body_mass", 0.0), ("tire_stiffness", -1.0), ("tire_damping", -0.5), ("gravity", float("nan"))]
)
def test_the_quarter_car_checks_the_declared_bounds(key, value):
    kw = {"body_mass": 600.0, "wheel_mass": 55.0, "tire_stiffness": 2.8e5, key: value}
    bound = next(p.bound for p in parameters.QUARTER_CAR if p.key == key)
    what = "positive" if bound == ">0" else "non-negative"
    with pytest.raises(ValueError, match=rf"{key} = .*expected a {what} finite value"):
        QuarterCar(reference(), **kw)
