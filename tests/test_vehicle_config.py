"""The [vehicle] table: levelling, explicit pressure, units and errors naming the key."""

from pathlib import Path

import pytest

from airspring.io.config import ConfigError, load_config, load_toml
from airspring.vehicle.config import build_quarter_car

ROOT = Path(__file__).resolve().parents[1]


def _data():
    return load_toml(ROOT / "examples" / "quarter_car.toml")


def test_the_bundled_quarter_car_is_the_reference_lfd_levelled_on_600_kg():
    car = build_quarter_car(_data())
    ref = load_config(ROOT / "examples" / "lfd_2chamber.toml")
    assert (car.body_mass, car.wheel_mass, car.tire_stiffness, car.tire_damping) == (600.0, 55.0, 2.8e5, 0.0)
    # levelled: p0 = p_a + M g / A_T(0), A_T = 200 - 120 cm^2
    assert car.lfd.initial_pressure == pytest.approx(1e5 + 600 * 9.80665 / 80e-4, rel=1e-12)
    assert car.static_force(0.0) == pytest.approx(600 * 9.80665, rel=1e-12)
    assert car.equilibrium_compression == 0.0
    assert [c.volume for c in car.lfd.chambers] == [c.volume for c in ref.chambers]
    # airspring.load_config reads the same file as the levelled LFD; the LFD reader alone (io.config) knows no
    # vehicle, and says where the levelling happens
    import airspring as asp

    assert asp.load_config(ROOT / "examples" / "quarter_car.toml").initial_pressure == car.lfd.initial_pressure
    with pytest.raises(ConfigError, match=r"initial\.pressure: missing required key.*levelled on its body"):
        load_config(ROOT / "examples" / "quarter_car.toml")


def test_units_are_converted():
    d = _data()
    d["vehicle"].update(body_mass="0.6 t", tire_stiffness="280 N/mm", tire_damping="0.1 kN*s/m", gravity="9.81 m/s^2")
    car = build_quarter_car(d)
    assert (car.body_mass, car.tire_stiffness, car.tire_damping, car.gravity) == pytest.approx((600, 2.8e5, 100, 9.81))


def test_an_explicit_pressure_gives_the_equilibrium_compression():
    d = _data()
    d["initial"]["pressure"] = "8 bar"
    car = build_quarter_car(d)
    # levelling needs 8.355 bar; 8 bar carries less at z = 0: the spring compresses (z > 0) until it does
    assert car.equilibrium_compression > 0
    assert car.static_force(car.equilibrium_compression) == pytest.approx(car.body_weight, rel=1e-12)


@pytest.mark.parametrize(
    "change, key",
    [
        ({"body_mass": "600 N"}, "vehicle.body_mass"),
        ({"tire_stiffness": "-1 kN/m"}, "vehicle.tire_stiffness"),
        ({"wheel_masss": "55 kg"}, "wheel_masss"),
    ],
)
def test_bad_vehicle_values_name_the_key(change, key):
    d = _data()
    d["vehicle"].update(change)
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        build_quarter_car(d)


def test_missing_vehicle_keys_and_tables():
    d = _data()
    del d["vehicle"]["wheel_mass"]
    with pytest.raises(ConfigError, match=r"vehicle\.wheel_mass"):
        build_quarter_car(d)
    d = _data()
    del d["vehicle"]
    with pytest.raises(ConfigError, match=r"\[vehicle\]"):
        build_quarter_car(d)


def test_a_pressure_that_cannot_carry_the_body():
    d = _data()
    d["initial"]["pressure"] = "1.5 bar"
    with pytest.raises(ConfigError, match=r"initial\.pressure.*cannot carry the body") as err:
        build_quarter_car(d)
    # the message quotes the static force itself (not its difference from the weight): with the valve
    # equalized, F(z) = (p0 V(0)/V(z) - pa) A_T, A_T = 80 cm^2, V(z) = 3 L - 80 cm^2 z; the largest is at the
    # compression limit where the upper chamber keeps half its volume (z = 37.5 mm)
    fmax = (1.5e5 * 3e-3 / (3e-3 - 0.008 * 0.0375) - 1e5) * 0.008
    assert f".. {fmax:.4g} N over the compressions" in str(err.value)
