r"""The ``[vehicle]`` table of a configuration: a quarter car around the LFD, or a full car of LFD files.

A quarter car (the LFD of the file carries its body):

.. code-block:: toml

    [vehicle]
    body_mass = "600 kg"        # sprung mass on this corner
    wheel_mass = "55 kg"
    tire_stiffness = "280 kN/m"
    tire_damping = "0 N*s/m"    # optional, default 0
    gravity = "9.80665 m/s^2"   # optional, default standard gravity

With ``[vehicle]`` and neither ``pressure`` nor ``load`` in ``[initial]`` the LFD is *levelled*:
its static force at z = 0 carries ``body_mass * gravity`` (:func:`load_config`,
:func:`build_quarter_car`). With an explicit pressure (or load) the static equilibrium
compression is found (:attr:`~airspring.vehicle.car.QuarterCar.equilibrium_compression`); a
pressure that cannot carry the body is a :class:`~airspring.io.errors.ConfigError`.

A full car (``kind = "full"``, :func:`build_full_car`): the body in ``[vehicle]``, each axle in
``[vehicle.front]`` and ``[vehicle.rear]`` with its LFD file (a path relative to the configuration, or
the LFD's configuration itself as the table ``[vehicle.front.lfd]``: :func:`inline_lfds`), levelled on
its corner's static body load unless that file gives a pressure. The keys, their units,
defaults and bounds are declared once in :mod:`airspring.vehicle.parameters`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

from ..io.config import build_model
from ..io.errors import ConfigError, check_keys, join_key, section
from ..io.quantities import describe, load_toml, parse_quantity
from . import parameters

if TYPE_CHECKING:
    from ..model import LFD
    from .car import QuarterCar
    from .full_car import FullCar

__all__ = [
    "VEHICLE_KEYS",
    "vehicle_parameters",
    "body_weight",
    "load_config",
    "build_lfd",
    "load_quarter_car",
    "build_quarter_car",
    "load_full_car",
    "build_full_car",
    "load_vehicle",
    "vehicle_kind",
    "vehicle_kind_of",
    "inline_lfds",
    "build_vehicle",
]

#: the keys of a quarter car's ``[vehicle]`` table
VEHICLE_KEYS = tuple(p.key for p in parameters.QUARTER_CAR)
VEHICLE_KINDS = ("quarter", "full")


def _read(table: dict, p: parameters.Parameter, where: str) -> float:
    """SI value of ``table[p.key]`` in the parameter's unit, its default where left out, checked against its bound."""
    full = join_key(where, p.key)
    if p.key not in table:
        if p.default is None:
            raise ConfigError(f"missing required key; expected {describe(p.unit)}", key=full)
        return p.default
    value = parse_quantity(table[p.key], p.unit, full)
    try:
        return p.check(value)
    except ValueError:
        sign = "positive" if p.bound == ">0" else "non-negative"
        raise ConfigError(
            f"expected a {sign} {describe(p.unit).split(' ', 1)[1]}", key=full, value=table[p.key]
        ) from None


def vehicle_kind(data: dict) -> str:
    """``"quarter"`` or ``"full"``: the ``kind`` of the ``[vehicle]`` table (default quarter)."""
    kind = section(data, "vehicle").get("kind", "quarter")
    if kind not in VEHICLE_KINDS:
        raise ConfigError(
            f"unknown vehicle kind; expected one of {', '.join(VEHICLE_KINDS)}", key="vehicle.kind", value=kind
        )
    return kind


def vehicle_parameters(data: dict) -> dict:
    """The quarter car's ``[vehicle]`` table in SI: body_mass, wheel_mass [kg], tire_stiffness [N/m],
    tire_damping [N s/m], gravity [m/s^2]."""
    table = section(data, "vehicle")
    check_keys(table, (*VEHICLE_KEYS, *(("kind",) if "kind" in table else ())), "vehicle")
    return {p.key: _read(table, p, "vehicle") for p in parameters.QUARTER_CAR}


def body_weight(data: dict) -> float:
    """:math:`M g` [N] of a quarter car's ``[vehicle]`` table (the load a levelled LFD carries at z = 0)."""
    v = vehicle_parameters(data)
    return v["body_mass"] * v["gravity"]


def _levels(data: dict) -> bool:
    init = section(data, "initial")
    return "vehicle" in data and "pressure" not in init and "load" not in init and vehicle_kind(data) == "quarter"


def build_lfd(data: dict, source: str = "<dict>"):
    """The LFD of a parsed configuration, levelled on its quarter car's body where ``[vehicle]`` asks for it.

    A full car's configuration holds no LFD of its own (its axles name their LFD files): a ConfigError says so.
    """
    if isinstance(data, dict) and "vehicle" in data and "chamber" not in data:
        try:
            full = vehicle_kind(data) == "full"
        except ConfigError as exc:
            raise exc.with_source(source) from None
        if full:
            raise ConfigError(
                "a full car: its LFDs are the files of vehicle.front.lfd and vehicle.rear.lfd; give one "
                "of those to this command, or the car to airspring vehicle ride / response",
                key="vehicle.kind",
                value="full",
            ).with_source(source)
    if not _levels(data):
        return build_model(data, source=source)
    try:
        load = body_weight(data)
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__
    try:
        return build_model(data, source=source, static_load=load)
    except ConfigError as exc:
        if exc.key == "initial.pressure":  # the body cannot be carried: name what sets its weight
            raise ConfigError(exc.reason, key="vehicle.body_mass", value=data["vehicle"].get("body_mass")).with_source(
                source
            ) from exc
        raise


def load_config(path: str | os.PathLike[str]) -> LFD:
    """Load the LFD of a TOML configuration file (levelled on its quarter car's body where the file has a
    ``[vehicle]`` table and no initial pressure): :func:`airspring.io.config.load_config` for any airspring file.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML configuration file.

    Returns
    -------
    LFD

    Examples
    --------
    >>> lfd = load_config("examples/quarter_car.toml")           # levelled on its 600 kg body
    >>> round(lfd.static_force(0.0) / 9.80665, 6)
    600.0
    """
    data = _named(load_toml(path), path)
    return build_lfd(data, source=str(path))


def _named(data, path):
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(path).stem, **data}
    return data


def build_quarter_car(data: dict, source: str = "<dict>"):
    """A :class:`~airspring.vehicle.car.QuarterCar` from a parsed configuration with a ``[vehicle]`` table."""
    from .car import QuarterCar

    if "vehicle" not in data:
        raise ConfigError(
            "missing required section; expected a [vehicle] table (body_mass, wheel_mass, tire_stiffness)",
            key="vehicle",
        ).with_source(source)
    if vehicle_kind(data) != "quarter":
        raise ConfigError(
            "a full car: expected a quarter car's [vehicle] table here (the command or function "
            "for a full car takes it)",
            key="vehicle.kind",
            value="full",
        ).with_source(source)
    lfd = build_lfd(data, source=source)
    try:
        params = vehicle_parameters(data)
        car = QuarterCar(lfd, **params)
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__
    try:
        _ = car.equilibrium_compression
    except ValueError as exc:
        init = data.get("initial", {})
        key = "initial.load" if "load" in init else "initial.pressure"
        raise ConfigError(str(exc), key=key, value=init.get("load", init.get("pressure"))).with_source(source) from exc
    return car


def load_quarter_car(path: str | os.PathLike[str]) -> QuarterCar:
    """A :class:`~airspring.vehicle.car.QuarterCar` from a TOML file (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file, with a ``[vehicle]`` table.

    Returns
    -------
    QuarterCar
        The quarter car, SI inside ([kg], [N/m], [m]), levelled at static equilibrium.

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_quarter_car("examples/quarter_car.toml")
    >>> car.body_mass, car.wheel_mass, round(car.static_wheel_load)       # kg, kg, (M + m) g [N]
    (600.0, 55.0, 6423)
    >>> round(car.lfd.static_force(car.equilibrium_compression) / (car.body_mass * car.gravity), 6)   # levelled
    1.0
    """
    return build_quarter_car(_named(load_toml(path), path), source=str(path))


def _axle_data(table: dict, where: str, base: Path) -> tuple:
    """(configuration, source) of an axle's ``lfd``: the file it names (relative to ``base``) read, or its
    table (an LFD configuration written in the car's file)."""
    key = join_key(where, "lfd")
    if "lfd" not in table:
        raise ConfigError("missing required key; expected the path of an LFD configuration file", key=key)
    name = table["lfd"]
    if isinstance(name, dict):
        return ({"name": f"{where.split('.')[-1]} LFD", **name}, key)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError("expected the path of an LFD configuration file (or its table)", key=key, value=name)
    path = (base / name) if not Path(name).is_absolute() else Path(name)
    try:
        data = _named(load_toml(path), path)
    except ConfigError as exc:
        raise ConfigError(f"cannot read the LFD file {path}: {exc.reason}", key=key, value=name) from exc
    return data, str(path)


def _axle_lfd(table: dict, where: str, base: Path, load: float, source: str):
    """The LFD of an axle's ``lfd`` (file or table), levelled on ``load`` [N] unless it gives a pressure."""
    data, origin = _axle_data(table, where, base)
    init = section(data, "initial") if isinstance(data, dict) else {}
    levelled = "pressure" not in init and "load" not in init
    return build_model(data, source=origin, static_load=load if levelled else None)


def inline_lfds(data: dict, base=None, source: str = "<dict>") -> dict:
    """A copy of a full car's configuration with each axle's ``lfd`` file read in as its table.

    The copy stands alone (a design search varies ``front.valve[0].area`` in it and writes it whole);
    ``base`` is the folder the files' paths are relative to (default the working directory). A
    quarter car's configuration is returned as it is.
    """
    import copy

    if not isinstance(data, dict) or "vehicle" not in data:
        return data
    try:
        if vehicle_kind(data) != "full":
            return data
        out = copy.deepcopy(data)
        base = Path(base) if base is not None else Path.cwd()
        for where in ("front", "rear"):
            table = section(section(out, "vehicle"), where)
            if table and "lfd" in table and not isinstance(table["lfd"], dict):
                lfd, _ = _axle_data(table, f"vehicle.{where}", base)
                table["lfd"] = lfd
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__
    return out


def build_full_car(data: dict, source: str = "<dict>", base=None):
    """A :class:`~airspring.vehicle.full_car.FullCar` from a parsed configuration with ``kind = "full"``.

    ``base``: the folder the axles' ``lfd`` paths are relative to (the configuration's; default the
    working directory).
    """
    from .full_car import Axle, FullCar

    base = Path(base) if base is not None else Path.cwd()
    try:
        if vehicle_kind(data) != "full":
            raise ConfigError(
                'expected a full car ([vehicle] kind = "full")',
                key="vehicle.kind",
                value=section(data, "vehicle").get("kind", "quarter"),
            )
        veh = section(data, "vehicle")
        check_keys(veh, ("kind", "front", "rear", *(p.key for p in parameters.FULL_CAR)), "vehicle")
        body = {p.key: _read(veh, p, "vehicle") for p in parameters.FULL_CAR}
        L, a = body["wheelbase"], body["cg_to_front_axle"]
        if not a < L:
            raise ConfigError(
                f"the centre of gravity must lie between the axles: expected 0 < cg_to_front_axle < "
                f"wheelbase = {L:g} m",
                key="vehicle.cg_to_front_axle",
                value=veh["cg_to_front_axle"],
            )
        weight = body["body_mass"] * body["gravity"]
        loads = {"front": weight * (L - a) / L / 2, "rear": weight * a / L / 2}
        axles = {}
        for where in ("front", "rear"):
            path = f"vehicle.{where}"
            table = section(veh, where)
            if not table:
                raise ConfigError(
                    "missing required section; expected the axle's table (lfd, wheel_mass, tire_stiffness, track)",
                    key=path,
                )
            check_keys(table, ("lfd", *(p.key for p in parameters.AXLE)), path)
            values = {p.key: _read(table, p, path) for p in parameters.AXLE}
            lfd = _axle_lfd(table, path, base, loads[where], source)
            axles[where] = Axle(lfd=lfd, **values)
        car = FullCar(front=axles["front"], rear=axles["rear"], name=str(data.get("name", "full car")), **body)
        car.check_equilibrium()
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__
    except ValueError as exc:
        raise ConfigError(str(exc), key="vehicle").with_source(source) from exc
    return car


def build_vehicle(data: dict, source: str = "<dict>", base=None):
    """The vehicle of a parsed configuration by its ``[vehicle] kind``: :func:`build_full_car` or
    :func:`build_quarter_car`."""
    try:
        full = isinstance(data, dict) and "vehicle" in data and vehicle_kind(data) == "full"
    except ConfigError as exc:
        raise exc.with_source(source) from None
    return build_full_car(data, source, base) if full else build_quarter_car(data, source)


def load_full_car(path: str | os.PathLike[str]) -> FullCar:
    """A :class:`~airspring.vehicle.full_car.FullCar` from a TOML file (``[vehicle] kind = "full"``).

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file, with ``[vehicle] kind = "full"``.

    Returns
    -------
    FullCar
        The full car, SI inside ([kg], [N/m], [m]).

    Examples
    --------
    >>> import airspring as asp
    >>> car = asp.load_full_car("examples/full_car.toml")
    >>> round(2 * sum(car.corner_loads) / car.gravity, 1), car.multibody().dofs[:3]   # the body mass [kg]
    (1700.0, ('heave', 'pitch', 'roll'))
    """
    path = Path(path)
    return build_full_car(_named(load_toml(path), path), source=str(path), base=path.parent)


def vehicle_kind_of(path) -> str:
    """``"quarter"`` or ``"full"``: the vehicle kind of a configuration file (ConfigError naming it)."""
    data = load_toml(path)
    try:
        return vehicle_kind(data) if isinstance(data, dict) else "quarter"
    except ConfigError as exc:
        raise exc.with_source(str(path)) from None


def load_vehicle(path: str | os.PathLike[str]) -> QuarterCar | FullCar:
    """The vehicle of a configuration file: a :class:`~airspring.vehicle.car.QuarterCar` or a
    :class:`~airspring.vehicle.full_car.FullCar`, by its ``[vehicle] kind``.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file, with a ``[vehicle]`` table of either kind.

    Returns
    -------
    QuarterCar or FullCar
        The vehicle, SI inside.

    Examples
    --------
    >>> import airspring as asp
    >>> [type(asp.load_vehicle(f"examples/{name}.toml")).__name__ for name in ("quarter_car", "full_car")]
    ['QuarterCar', 'FullCar']
    """
    data = _named(load_toml(path), path)
    try:
        kind = vehicle_kind(data) if isinstance(data, dict) else "quarter"
    except ConfigError as exc:
        raise exc.with_source(str(path)) from None
    return load_full_car(path) if kind == "full" else build_quarter_car(data, source=str(path))
