"""The vehicle's parameters, declared once: the ``[vehicle]`` keys, their SI units, defaults and bounds.

The configuration reader (:mod:`airspring.vehicle.config`), the design variables' units
(:mod:`airspring.vehicle.design`) and the quarter car's checks (:class:`~airspring.vehicle.car.QuarterCar`)
all derive from :data:`QUARTER_CAR`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..physics.constants import STANDARD_GRAVITY

__all__ = ["Parameter", "QUARTER_CAR", "FULL_CAR", "AXLE", "UNITS", "DEFAULTS", "check"]


@dataclass(frozen=True)
class Parameter:
    """One vehicle parameter: its key, SI unit, default (None: required), bound and meaning."""

    key: str
    unit: str
    default: float | None
    bound: str  # ">0" or ">=0"
    doc: str

    def check(self, value: float) -> float:
        """``value`` if finite and within the bound, else ValueError naming the key, the value and the bound."""
        v = float(value)
        ok = math.isfinite(v) and (v > 0 if self.bound == ">0" else v >= 0)
        if not ok:
            what = "a positive" if self.bound == ">0" else "a non-negative"
            raise ValueError(f"{self.key} = {value} {self.unit}: expected {what} finite value")
        return v


#: the ``[vehicle]`` table of a quarter car, in the order of :class:`~airspring.vehicle.car.QuarterCar`'s fields
QUARTER_CAR = (
    Parameter("body_mass", "kg", None, ">0", "sprung mass on this corner"),
    Parameter("wheel_mass", "kg", None, ">0", "unsprung mass (wheel, brake, half the axle)"),
    Parameter("tire_stiffness", "N/m", None, ">0", "vertical tire stiffness"),
    Parameter("tire_damping", "N*s/m", 0.0, ">=0", "vertical tire damping"),
    Parameter("gravity", "m/s^2", STANDARD_GRAVITY, ">0", "acceleration of gravity"),
)
#: the ``[vehicle]`` table of a full car (``kind = "full"``): the body
FULL_CAR = (
    Parameter("body_mass", "kg", None, ">0", "sprung mass of the whole body"),
    Parameter("pitch_inertia", "kg*m^2", None, ">0", "body's moment of inertia about the lateral axis through its CG"),
    Parameter(
        "roll_inertia", "kg*m^2", None, ">0", "body's moment of inertia about the longitudinal axis through its CG"
    ),
    Parameter("wheelbase", "m", None, ">0", "distance of the axles"),
    Parameter("cg_to_front_axle", "m", None, ">0", "distance of the centre of gravity behind the front axle"),
    Parameter("gravity", "m/s^2", STANDARD_GRAVITY, ">0", "acceleration of gravity"),
)
#: the ``[vehicle.front]`` and ``[vehicle.rear]`` tables of a full car (besides ``lfd``, the LFD file)
AXLE = (
    Parameter("wheel_mass", "kg", None, ">0", "unsprung mass of one wheel"),
    Parameter("tire_stiffness", "N/m", None, ">0", "vertical tire stiffness"),
    Parameter("tire_damping", "N*s/m", 0.0, ">=0", "vertical tire damping"),
    Parameter("track", "m", None, ">0", "distance of the left and right wheels"),
    Parameter(
        "anti_roll_stiffness",
        "N/m",
        0.0,
        ">=0",
        "anti-roll bar: adds k (s_left - s_right) to the left strut force, subtracts it on the right",
    ),
)
#: key -> SI unit (every vehicle key; a key has one unit wherever it appears)
UNITS = {p.key: p.unit for p in (*QUARTER_CAR, *FULL_CAR, *AXLE)}
#: key -> default of the quarter car (the keys that may be left out)
DEFAULTS = {p.key: p.default for p in QUARTER_CAR if p.default is not None}
_BY_KEY = {p.key: p for p in (*QUARTER_CAR, *FULL_CAR, *AXLE)}


def check(key: str, value: float) -> float:
    """:meth:`Parameter.check` of the parameter ``key``."""
    return _BY_KEY[key].check(value)
