r"""The optional ``[vehicle]`` table of a configuration: the quarter car around the LFD (issue 7).

.. code-block:: toml

    [vehicle]
    body_mass = "600 kg"        # sprung mass on this corner
    wheel_mass = "55 kg"
    tire_stiffness = "280 kN/m"
    tire_damping = "0 N*s/m"    # optional, default 0
    gravity = "9.80665 m/s^2"   # optional, default standard gravity

With ``[vehicle]`` and neither ``pressure`` nor ``load`` in ``[initial]`` the LFD is *levelled*:
its static force at z = 0 carries ``body_mass * gravity``
(:func:`~airspring.io.config.build_model` calls :func:`body_weight`). With an explicit
pressure (or load) the static equilibrium compression is found
(:attr:`~airspring.car.QuarterCar.equilibrium_compression`); a pressure that cannot carry
the body is a :class:`~airspring.io.errors.ConfigError`.
"""
from __future__ import annotations

from pathlib import Path

from .errors import ConfigError, check_keys, section
from .quantities import load_toml

__all__ = ["VEHICLE_KEYS", "vehicle_parameters", "body_weight", "load_quarter_car", "build_quarter_car"]

VEHICLE_KEYS = ("body_mass", "wheel_mass", "tire_stiffness", "tire_damping", "gravity")
_DEFAULTS = {"tire_damping": 0.0, "gravity": 9.80665}


def vehicle_parameters(data: dict) -> dict:
    """The ``[vehicle]`` table in SI: body_mass, wheel_mass [kg], tire_stiffness [N/m], tire_damping [N s/m], gravity [m/s^2]."""
    from .config import _qty
    table = section(data, "vehicle")
    check_keys(table, VEHICLE_KEYS, "vehicle")
    out = {}
    for key in VEHICLE_KEYS:
        bound = ">=0" if key == "tire_damping" else ">0"
        default = _DEFAULTS.get(key)
        out[key] = _qty(table, key, "vehicle", bound=bound) if default is None else \
            _qty(table, key, "vehicle", default, bound=bound)
    return out


def body_weight(data: dict) -> float:
    """:math:`M g` [N] of the ``[vehicle]`` table (the load a levelled LFD carries at z = 0)."""
    v = vehicle_parameters(data)
    return v["body_mass"] * v["gravity"]


def build_quarter_car(data: dict, source: str = "<dict>"):
    """A :class:`~airspring.car.QuarterCar` from a parsed configuration with a ``[vehicle]`` table."""
    from ..car import QuarterCar
    from .config import build_model
    if "vehicle" not in data:
        raise ConfigError("missing required section; expected a [vehicle] table (body_mass, wheel_mass, "
                          "tire_stiffness)", key="vehicle").with_source(source)
    lfd = build_model(data, source=source)
    try:
        params = vehicle_parameters(data)
        car = QuarterCar(lfd, **params)
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__
    except ValueError as exc:
        raise ConfigError(str(exc), key="vehicle").with_source(source) from exc
    try:
        car.equilibrium_compression
    except ValueError as exc:
        init = data.get("initial", {})
        key = "initial.load" if "load" in init else "initial.pressure"
        raise ConfigError(str(exc), key=key, value=init.get("load", init.get("pressure"))).with_source(source) \
            from exc
    return car


def load_quarter_car(path):
    """A :class:`~airspring.car.QuarterCar` from a TOML file (see the module docstring)."""
    data = load_toml(path)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(path).stem, **data}
    return build_quarter_car(data, source=str(path))
