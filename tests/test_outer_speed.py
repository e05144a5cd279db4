"""An outer coefficient that follows the driving speed: a table of speed and coefficient, interpolated at a drive's
(constant) speed, in the thermal balance of walls that store heat."""

import json
from pathlib import Path

import numpy as np
import pytest

import airspring as asp
from airspring.io.config import model_to_dict
from airspring.io.errors import ConfigError
from airspring.vehicle.road import sine

ROOT = Path(__file__).resolve().parents[1]
WALLS = ROOT / "examples" / "quarter_car_walls.toml"
TABLE = '{speed = ["0 km/h", "100 km/h"], coefficient = ["10 W/(m^2*K)", "40 W/(m^2*K)"]}'


def _config(tmp_path, table=TABLE, capacity="5 J/K"):
    text = WALLS.read_text().replace('outer_coefficient = "40 W/(m^2*K)"', f"outer_coefficient = {table}")
    p = tmp_path / "car.toml"
    p.write_text(text.replace('wall_heat_capacity = "900 J/K"', f'wall_heat_capacity = "{capacity}"'))
    return p


def test_the_table_is_read_interpolated_and_written_back(tmp_path):
    car = asp.load_quarter_car(_config(tmp_path))
    wall = car.lfd.chambers[0].wall
    assert wall.outer_speeds == pytest.approx((0.0, 100 / 3.6)) and wall.outer_coefficients == (10.0, 40.0)
    assert wall.outer_coefficient == 10.0  # the value at rest, where there is no speed
    assert wall.coefficient_at(50 / 3.6) == pytest.approx(25.0, rel=1e-12)
    assert wall.coefficient_at(200 / 3.6) == 40.0  # the end value beyond the table
    hot = car.lfd.at_speed(50 / 3.6)
    assert hot.chambers[1].wall.outer_coefficient == pytest.approx(25.0) and not hot.chambers[1].wall.outer_speeds
    plain = asp.load_quarter_car(WALLS).lfd
    assert plain.at_speed(10.0) is plain  # without a table the LFD rides as it is (its results unchanged)
    back = model_to_dict(car.lfd)["chamber"][0]["outer_coefficient"]
    assert back["coefficient"] == ["10.0 W/(m^2*K)", "40.0 W/(m^2*K)"]


@pytest.mark.parametrize(
    "table, key",
    [
        ('{speed = ["50 km/h", "10 km/h"], coefficient = ["10 W/(m^2*K)", "40 W/(m^2*K)"]}', "outer_coefficient.speed"),
        ('{speed = ["0 km/h"], coefficient = ["10 W/(m^2*K)", "40 W/(m^2*K)"]}', "outer_coefficient"),
        ('{speed = ["0 km/h", "9 km/h"], coefficient = ["0 W/(m^2*K)", "40 W/(m^2*K)"]}', "coefficient[0]"),
        ('{speed = ["0 km/h", "9 km/h"], coeficient = ["1 W/(m^2*K)", "40 W/(m^2*K)"]}', "did you mean"),
        ('{speed = ["0 mm", "9 km/h"], coefficient = ["1 W/(m^2*K)", "40 W/(m^2*K)"]}', "speed[0]"),
    ],
)
def test_bad_tables_are_refused(tmp_path, table, key):
    with pytest.raises(ConfigError, match=key.replace("[", r"\[").replace("]", r"\]")):
        asp.load_quarter_car(_config(tmp_path, table))


@pytest.mark.parametrize("kmh, expected", [(50.0, 25.0), (100.0, 40.0)])
def test_the_drive_reaches_the_balance_of_the_interpolated_coefficient(tmp_path, kmh, expected):
    """A 4 mm sine road at 3 Hz (the same excitation at both speeds) for 5 minutes: the thermal state settles
    (slowest time constant some 40 s) and at it each wall passes on the heat it takes,
    h A_W (T - T_W) = h_o(v) A_o (T_W - T_a), with h_o(v) interpolated by hand in the table (0 km/h: 10,
    100 km/h: 40 W/(m^2 K), so 25 at 50 km/h). The coefficient the last window's mean temperatures imply
    (the heat law is linear in them) is that within 0.5 % (measured 0.17 %: the road's turns leave window
    means 0.05 K apart); the wall's 5 J/K stores a negligible share."""
    car = asp.load_quarter_car(_config(tmp_path))
    v = kmh / 3.6
    d = asp.drive(car, sine(wavelength=v / 3.0, amplitude=0.004, length=v * 20.0), v, 300.0, every=30.0)
    assert d.valid
    T, Tw, Ta = d.mean_temperature[-1], d.wall_temperature[-1], car.lfd.ambient_temperature
    assert np.all(Tw - Ta > 3.0) and np.all(T - Tw > 10.0)  # a heated state, heat flowing through the wall
    h = car.lfd.heat_transfer_coefficient
    for r, c in enumerate(car.lfd.chambers):
        implied = h * c.wall_area * (T[r] - Tw[r]) / (c.wall_area * (Tw[r] - Ta))
        assert implied == pytest.approx(expected, rel=5e-3), c.name
    out = json.loads(json.dumps(d.summary()))
    assert out["final_thermal_state"]["t_wall_upper_k"] == pytest.approx(Tw[0])
