r"""Configuration files: TOML with units in, an :class:`~airspring.model.LFD` in SI out, and back.

The format is that of ``examples/lfd_2chamber.toml``: top-level ``name``; sections ``gas``,
``ambient``, ``initial``, ``heat_transfer``, ``solver``; arrays of tables ``[[chamber]]``,
``[[valve]]`` and ``[[element]]`` (or a ``[bellows]`` table whose keys are element kinds, as in
``truth.toml``); a ``[control]`` table, or an array of them ``[[control]]``, drives orifice valves'
areas (:data:`~airspring.physics.control.CONTROL_KINDS`); a ``[level_control]`` table feeds and bleeds a chamber
to hold the ride height (:mod:`airspring.physics.level`). Every quantity carries its unit and is parsed to SI once, here
(:func:`~airspring.io.quantities.parse_quantity`); ``nan`` and ``inf`` are rejected with the key
named. Valve and element kinds come from the registries
:data:`~airspring.physics.valves.VALVE_KINDS` and :data:`~airspring.physics.elements.ELEMENT_KINDS`:
their keys are the dataclass fields, each kind states their units (``units``) and which may be
left out (``optional``; by default the fields with a default), so a kind registered from outside
is read like the built-in ones. :func:`quantity_units` is the unit table of the whole format,
built from :data:`QUANTITY_UNITS` (the sections' own keys) and the registered kinds.

Problems raise :class:`~airspring.io.errors.ConfigError` naming the file, the key path
(0-based indices, e.g. ``chamber[1].volume``), the value and what was expected.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np

from ..model import LFD, SolverOptions
from ..physics.control import CONTROL_KINDS
from ..physics.elements import ELEMENT_KINDS
from ..physics.gas import Gas
from ..physics.geometry import AreaTable, Chamber
from ..physics.heat import HEAT_KINDS, Wall
from ..physics.level import LEVEL_UNITS, LevelControl
from ..physics.valves import ORIFICE, VALVE_KINDS
from .errors import (
    ConfigError,
    array_of_tables,
    check_keys,
    did_you_mean,
    join_key,
    one_of,
    pick_kind,
    require_string,
    section,
)
from .quantities import describe, format_toml, load_toml, parse_quantity, parse_quantity_lists, with_units

__all__ = [
    "ConfigError",
    "load_config",
    "load_toml",
    "build_model",
    "model_to_dict",
    "model_to_toml",
    "fragment_to_toml",
    "merge_fragment",
    "QUANTITY_UNITS",
    "quantity_units",
    "kind_units",
    "optional_keys",
]

#: SI reference unit of the quantity keys of the sections ("" for a plain number); the keys of the
#: valve and element kinds come from the kinds themselves (:func:`quantity_units`).
QUANTITY_UNITS = {
    "kappa": "",
    "gas_constant": "J/(kg*K)",
    "pressure": "Pa",
    "temperature": "K",
    "load": "N",
    "coefficient": "W/(m^2*K)",
    "volume": "m^3",
    "displacement_area": "m^2",
    "bearing_area": "m^2",
    "wall_area": "m^2",
    "z": "m",
    "value": "m^2",
    "outer_coefficient": "W/(m^2*K)",
    "wall_heat_capacity": "J/K",
    "outer_area": "m^2",
}
SECTIONS = (
    "name",
    "gas",
    "ambient",
    "initial",
    "heat_transfer",
    "chamber",
    "valve",
    "element",
    "bellows",
    "solver",
    "vehicle",
    "control",
    "level_control",
)
#: keys of the ``[level_control]`` table (its quantities' units: :data:`~airspring.physics.level.LEVEL_UNITS`)
LEVEL_KEYS = ("height", "dead_band", "fill_rate", "bleed_rate", "delay", "chamber")
CHAMBER_KEYS = (
    "name",
    "volume",
    "displacement_area",
    "bearing_area",
    "wall_area",
    "heat_transfer",
    "wall_heat_capacity",
    "outer_coefficient",
    "outer_area",
)
_ARRAYS = ("chamber", "valve", "element")
#: Keys of which one replaces the other when a fragment is merged.
_EXCLUSIVE = (("pressure", "load"), ("area", "schedule"))
_REQUIRED = object()


# -- units and optional keys of the kinds ----------------------------------------------------


def kind_units(cls) -> dict:
    """SI unit of each configuration key of a valve or element kind, flattened (a nested table's keys too)."""
    out = {}
    for key, unit in cls.units.items():
        if isinstance(unit, dict):
            out.update(unit)
        else:
            out[key] = unit
    return out


def optional_keys(cls) -> set:
    """Keys of a kind the configuration may leave out: ``cls.optional``, else the fields with a default."""
    given = getattr(cls, "optional", None)
    if given is not None:
        return set(given)
    return {
        f.name
        for f in dataclasses.fields(cls)
        if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
    }


def quantity_units() -> dict:
    """The unit table of the format: :data:`QUANTITY_UNITS` and the keys of every registered kind.

    Raises
    ------
    TypeError
        If two kinds give one key different units (a fragment's ``[valve]`` or ``[bellows]`` table
        is written with one table for all kinds, so a key has one unit).

    Examples
    --------
    >>> units = quantity_units()
    >>> units["volume"], units["area_resilience"], units["slip_force"]
    ('m^3', 'm^2/Pa', 'N')
    """
    table, owner = dict(QUANTITY_UNITS), dict.fromkeys(QUANTITY_UNITS, "the configuration's sections")
    for cls in (*VALVE_KINDS.values(), *ELEMENT_KINDS.values(), *HEAT_KINDS.values()):
        for key, unit in kind_units(cls).items():
            if key in table and table[key] != unit:
                raise TypeError(
                    f"kind {cls.kind!r}: key {key!r} in {unit!r}, but {owner[key]} use {table[key]!r}; "
                    "expected one unit per key name"
                )
            table.setdefault(key, unit)
            owner.setdefault(key, f"kind {cls.kind!r}")
    return table


# -- reading ---------------------------------------------------------------------------------


def load_config(path) -> LFD:
    """Load an LFD from a TOML configuration file.

    Parameters
    ----------
    path : str or Path
        The file; its stem names the model when it has no ``name``.

    Returns
    -------
    LFD
        All values SI [Pa, K, m^3, m^2, ...], pressures absolute.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> model.chamber_names, model.static_force()          # N, eq. (17)
    (['upper', 'lower'], 6400.0)
    """
    data = load_toml(path)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(path).stem, **data}
    return build_model(data, source=str(path))


def build_model(data: dict, source: str = "<dict>", static_load: float | None = None) -> LFD:
    """Build an LFD from an already parsed configuration (a dict shaped like the TOML file).

    Parameters
    ----------
    data : dict
        Quantities as strings with units (``"9 bar"``) or pint quantities.
    source : str
        Where ``data`` came from, named in error messages (a file name).
    static_load : float, optional
        The load [N] the LFD carries at z = 0 where ``[initial]`` gives neither a pressure nor a load:
        it is levelled on it (the body a vehicle puts on it: :mod:`airspring.vehicle.config`).

    Returns
    -------
    LFD
        The model, SI inside ([Pa], [K], [m^3], [m^2]).

    Raises
    ------
    ConfigError
        For every invalid input, naming ``source``, the key path, the value and the expectation.

    Examples
    --------
    >>> import airspring as asp
    >>> data = {"initial": {"pressure": "9 bar"},
    ...         "chamber": [{"name": "a", "volume": "1.5 L", "displacement_area": "200 cm^2",
    ...                      "bearing_area": "200 cm^2"}]}
    >>> lfd = asp.build_model(data)
    >>> lfd.initial_pressure, lfd.chambers[0].volume, round(lfd.static_force(), 6)   # [Pa], [m^3], (p0 - pa) A_T [N]
    (900000.0, 0.0015, 16000.0)
    >>> asp.build_model({"chamber": []}, source="mine.toml")       # an error names the file, key and expectation
    Traceback (most recent call last):
        ...
    airspring.io.errors.ConfigError: mine.toml: chamber: missing required section; expected at least one [[chamber]]
    """
    try:
        return _build(data, static_load)
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__


def _build(data, static_load=None) -> LFD:
    if not isinstance(data, dict):
        raise ConfigError(f"expected a table of sections ({', '.join(SECTIONS)})", value=type(data).__name__)
    check_keys(data, SECTIONS, "")
    name = data.get("name", "LFD")
    if not isinstance(name, str):
        raise ConfigError("expected a string", key="name", value=name)
    gas_t = section(data, "gas")
    check_keys(gas_t, ("kappa", "gas_constant"), "gas")
    gas = _make(
        Gas, "gas", kappa=_qty(gas_t, "kappa", "gas", 1.4), gas_constant=_qty(gas_t, "gas_constant", "gas", 287.05)
    )
    amb = section(data, "ambient")
    check_keys(amb, ("pressure", "temperature"), "ambient")
    p_a = _qty(amb, "pressure", "ambient", 1e5, bound=">0")
    t_a = _qty(amb, "temperature", "ambient", 293.15, bound=">0")
    heat = section(data, "heat_transfer")
    law = _heat_law(heat, "heat_transfer", extra=("outer_coefficient",))
    chambers = _chambers(data, heat)
    names = [c.name for c in chambers]
    valves = [_valve(t, f"valve[{i}]", names, gas) for i, t in enumerate(array_of_tables(data, "valve"))]
    elements = _elements(data)
    p0, t0 = _initial(data, chambers, p_a, t_a, static_load)
    solver = _solver(section(data, "solver"))
    controls = _controls(data, valves)
    level = _level_control(data, chambers)
    return _make(
        LFD,
        "",
        chambers=chambers,
        valves=valves,
        elements=elements,
        gas=gas,
        ambient_pressure=p_a,
        ambient_temperature=t_a,
        initial_pressure=p0,
        initial_temperature=t0,
        heat_transfer=law,
        name=name,
        solver=solver,
        controls=controls,
        level_control=level,
    )


def _level_control(data, chambers) -> LevelControl | None:
    """The ``[level_control]`` table's controller (None without one); ``chamber`` names the chamber it feeds,
    by default the one with the largest bearing area at z = 0 (the bellows' main volume, which carries the body)."""
    if "level_control" not in data:
        return None
    table = section(data, "level_control")
    check_keys(table, LEVEL_KEYS, "level_control")
    kwargs = {}
    for key, unit in LEVEL_UNITS.items():
        path = f"level_control.{key}"
        if key not in table:
            if key in ("fill_rate", "bleed_rate", "delay"):
                raise ConfigError(f"missing required key; expected a {describe(unit)}", key=path)
            continue
        kwargs[key] = value = parse_quantity(table[key], unit, path)
        if key != "height" and not (value >= 0.0 if key == "dead_band" else value > 0.0):
            bound = ">= 0" if key == "dead_band" else "> 0"
            raise ConfigError(f"expected {describe(unit)}, {bound}", key=path, value=table[key])
    names = [c.name for c in chambers]
    if "chamber" in table:
        name = require_string(table, "chamber", "level_control")
        if name not in names:
            raise ConfigError(
                f"unknown chamber{did_you_mean(name, names)} ({one_of(names)})", key="level_control.chamber", value=name
            )
        index = names.index(name)
    else:
        index = int(np.argmax([c.bearing_area(0.0) for c in chambers]))
    return _make(LevelControl, "level_control", chamber=index, **kwargs)


def _controls(data, valves) -> list:
    """The controllers of ``[control]`` (one table) or ``[[control]]`` (one per controlled valve)."""
    value = data.get("control", [])
    tables = [value] if isinstance(value, dict) else array_of_tables(data, "control")
    single = isinstance(value, dict)
    out, taken = [], {}
    for i, table in enumerate(tables):
        path = "control" if single else f"control[{i}]"
        cls = CONTROL_KINDS[pick_kind(table, path, CONTROL_KINDS, "control")]
        fields = [f.name for f in dataclasses.fields(cls)]
        check_keys(table, ("kind", *fields), path)
        valve = _control_valve(table, path, valves)
        if valve in taken:
            raise ConfigError(
                f"valve {valve} is driven by {taken[valve]} already; expected one controller per valve",
                key=f"{path}.valve",
                value=table["valve"],
            )
        taken[valve] = path
        kwargs = _kwargs(
            cls, table, path, optional_keys(cls) - {"on_area", "off_area", "time_constant"}, skip=("valve",)
        )
        for key in ("on_area", "off_area", "time_constant"):
            if not 0.0 < kwargs[key] < math.inf:
                raise ConfigError(
                    f"expected a positive finite {describe(cls.units[key]).split(' ', 1)[1]}",
                    key=f"{path}.{key}",
                    value=table[key],
                )
        out.append(_make(cls, path, valve=valve, **kwargs))
    return out


def _control_valve(table, path, valves) -> int:
    """The index of the orifice valve a controller drives (``valve``: its 0-based index)."""
    key = f"{path}.valve"
    if "valve" not in table:
        raise ConfigError("missing required key; expected the index of the orifice valve it drives", key=key)
    k = table["valve"]
    if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(valves):
        raise ConfigError(
            f"expected the index of a valve, an integer from 0 to {len(valves) - 1}"
            if valves
            else "the LFD has no [[valve]] to control",
            key=key,
            value=k,
        )
    v = valves[k]
    if v.code != ORIFICE or v.area_schedule() is not None:
        sched = " with a schedule" if v.code == ORIFICE else ""
        raise ConfigError(
            f"valve {k} is a {v.kind!r} valve{sched}; expected an orifice valve with a fixed area "
            "(its area is what the controller drives)",
            key=key,
            value=k,
        )
    return k


def _initial(data, chambers, p_a, t_a, static_load=None):
    init = section(data, "initial")
    check_keys(init, ("pressure", "temperature", "load"), "initial")
    t0 = _qty(init, "temperature", "initial", t_a, bound=">0")
    if "pressure" in init and "load" in init:
        raise ConfigError(
            "give either pressure or load (load levelling), not both",
            key="initial",
            value={"pressure": init["pressure"], "load": init["load"]},
        )
    if "load" in init:
        load = _qty(init, "load", "initial")
        area = sum(c.bearing_area(0.0) for c in chambers)
        try:
            return LFD.pressure_for_load(load, area, p_a), t0
        except ValueError as exc:
            raise ConfigError(str(exc), key="initial.load", value=init["load"]) from exc
    if "pressure" not in init and static_load is not None:  # levelled on the body a vehicle puts on it
        area = sum(c.bearing_area(0.0) for c in chambers)
        try:
            return LFD.pressure_for_load(static_load, area, p_a), t0
        except ValueError as exc:
            raise ConfigError(str(exc), key="initial.pressure") from exc
    if "pressure" not in init:
        levelled = (
            (
                " (a configuration with a [vehicle] table is levelled on its body by airspring.load_config "
                "and the vehicle loaders)"
            )
            if "vehicle" in data
            else ""
        )
        raise ConfigError(
            'missing required key; expected an absolute pressure like "9 bar" (or initial.load, '
            f'a force like "6.4 kN", for load levelling){levelled}',
            key="initial.pressure",
        )
    return _qty(init, "pressure", "initial", bound=">0"), t0


def _heat_law(table, path, extra=()):
    """The heat-transfer law of ``table`` (``kind``: a key of :data:`~airspring.physics.heat.HEAT_KINDS`,
    ``constant`` by default), its keys the kind's fields in the kind's units; ``extra`` keys are read elsewhere."""
    kind = table.get("kind", "constant")
    if not isinstance(kind, str) or kind not in HEAT_KINDS:
        raise ConfigError(
            f"unknown heat-transfer kind{did_you_mean(kind, HEAT_KINDS)} ({one_of(HEAT_KINDS)})",
            key=join_key(path, "kind"),
            value=kind,
        )
    cls = HEAT_KINDS[kind]
    fields = dataclasses.fields(cls)
    check_keys(table, ("kind", *(f.name for f in fields), *extra), path)
    words = tuple(f.name for f in fields if f.type in ("str", str))
    kwargs = _kwargs(cls, table, path, optional_keys(cls), skip=words)
    kwargs.update({w: require_string(table, w, path) for w in words if w in table})
    try:
        return cls(**kwargs)
    except ValueError as exc:  # the kind's message begins with the key it refuses
        key = str(exc).split(" = ", 1)[0]
        raise ConfigError(str(exc), key=join_key(path, key) if key in kwargs else path) from exc


def _wall(t, path, heat) -> Wall | None:
    """A wall that stores heat where the chamber gives ``wall_heat_capacity`` (its outer coefficient its own or
    ``[heat_transfer] outer_coefficient``); None otherwise."""
    for key in ("outer_coefficient", "outer_area"):
        if key in t and "wall_heat_capacity" not in t:
            raise ConfigError(
                "a wall without wall_heat_capacity is held at the ambient temperature; expected "
                "wall_heat_capacity with it",
                key=f"{path}.{key}",
                value=t[key],
            )
    if "wall_heat_capacity" not in t:
        return None
    where = t if "outer_coefficient" in t else heat
    if "outer_coefficient" not in where:
        raise ConfigError(
            "a wall that stores heat needs outer_coefficient (here or in [heat_transfer]): the "
            "heat it takes leaves to the ambient through it",
            key=f"{path}.wall_heat_capacity",
            value=t["wall_heat_capacity"],
        )
    origin = path if where is t else "heat_transfer"
    return _make(
        Wall,
        path,
        heat_capacity=_qty(t, "wall_heat_capacity", path, bound=">0"),
        **_outer_coefficient(where, origin),
        outer_area=_qty(t, "outer_area", path, None, bound=">0") if "outer_area" in t else None,
    )


#: the keys and units of an outer coefficient that follows the driving speed
OUTER_TABLE_UNITS = {"speed": "m/s", "coefficient": "W/(m^2*K)"}


def _outer_coefficient(table, origin) -> dict:
    """``outer_coefficient``: a quantity, or a table ``{speed = [...], coefficient = [...]}`` over the driving speed
    (:class:`~airspring.physics.heat.Wall`'s ``outer_speeds``, ``outer_coefficients``)."""
    raw, path = table["outer_coefficient"], f"{origin}.outer_coefficient"
    if not isinstance(raw, dict):
        return {"outer_coefficient": _qty(table, "outer_coefficient", origin, bound=">0")}
    check_keys(raw, tuple(OUTER_TABLE_UNITS), path)
    speeds, coefficients = parse_quantity_lists(raw, tuple(OUTER_TABLE_UNITS), OUTER_TABLE_UNITS, path)
    if speeds[0] < 0.0 or any(b <= a for a, b in zip(speeds, speeds[1:])):
        raise ConfigError("expected speeds >= 0, strictly increasing", key=f"{path}.speed", value=raw["speed"])
    for j, h in enumerate(coefficients):
        if not 0.0 < h < math.inf:
            raise ConfigError(
                "expected a finite coefficient > 0", key=f"{path}.coefficient[{j}]", value=raw["coefficient"][j]
            )
    return {
        "outer_coefficient": coefficients[0],
        "outer_speeds": tuple(speeds),
        "outer_coefficients": tuple(coefficients),
    }


def _chambers(data, heat=None) -> list[Chamber]:
    heat = heat or {}
    out = []
    for i, t in enumerate(array_of_tables(data, "chamber")):
        path = f"chamber[{i}]"
        check_keys(t, CHAMBER_KEYS, path)
        name = require_string(t, "name", path)
        for j, other in enumerate(out):
            if other.name == name:
                raise ConfigError(
                    f"expected a unique chamber name; chamber[{j}] has it already", key=f"{path}.name", value=name
                )
        disp = _area(t, "displacement_area", path)
        own = t.get("heat_transfer")
        if own is not None and not isinstance(own, dict):
            raise ConfigError(
                "expected a table { kind = ..., ... } of a heat-transfer law", key=f"{path}.heat_transfer", value=own
            )
        out.append(
            _make(
                Chamber,
                path,
                name=name,
                volume=_qty(t, "volume", path, bound=">0"),
                displacement_area=disp,
                bearing_area=_area(t, "bearing_area", path, default=disp),
                wall_area=_qty(t, "wall_area", path, 0.0, bound=">=0"),
                heat_transfer=None if own is None else _heat_law(own, f"{path}.heat_transfer"),
                wall=_wall(t, path, heat),
            )
        )
    if not out:
        raise ConfigError("missing required section; expected at least one [[chamber]]", key="chamber")
    if "outer_coefficient" in heat and not any(c.wall is not None for c in out):
        raise ConfigError(
            "no chamber has a wall that stores heat (wall_heat_capacity); expected "
            "wall_heat_capacity on a [[chamber]] with it",
            key="heat_transfer.outer_coefficient",
            value=heat["outer_coefficient"],
        )
    return out


def _area(table, key, path, default=_REQUIRED) -> AreaTable:
    full = f"{path}.{key}"
    if key not in table:
        if default is _REQUIRED:
            raise ConfigError(
                f"missing required key; expected {describe('m^2')} or a table {{ z = [...], value = [...] }}", key=full
            )
        return default
    value = table[key]
    if not isinstance(value, dict):
        return _make(AreaTable.constant, full, area=parse_quantity(value, "m^2", full))
    check_keys(value, ("z", "value"), full)
    z, v = parse_quantity_lists(value, ("z", "value"), QUANTITY_UNITS, full)
    if np.any(np.diff(z) <= 0):
        raise ConfigError("expected strictly increasing knots", key=f"{full}.z", value=value["z"])
    return _make(AreaTable, full, z=np.array(z), value=np.array(v))


def _kwargs(cls, table, path, optional, skip=()) -> dict:
    """Parse the dataclass fields of ``cls`` from ``table`` in the kind's units (tuple-typed fields as
    lists of equal length)."""
    units = kind_units(cls)
    fields = [f for f in dataclasses.fields(cls) if f.name not in skip]
    lists = [f.name for f in fields if str(f.type).startswith("tuple")]
    given = [k for k in lists if k in table]
    values = parse_quantity_lists(table, given, units, path, allow_scalar=True) if given else []
    kwargs = {k: tuple(v) for k, v in zip(given, values)}
    for f in fields:
        full = f"{path}.{f.name}"
        if f.name in table and f.name not in lists:
            kwargs[f.name] = parse_quantity(table[f.name], units[f.name], full)
        elif f.name not in table and f.name not in optional:
            each = "a list of values, each " if f.name in lists else ""
            raise ConfigError(f"missing required key; expected {each}{describe(units[f.name])}", key=full)
    return kwargs


def _valve(table, path, names, gas):
    cls = VALVE_KINDS[pick_kind(table, path, VALVE_KINDS, "valve")]
    fields = [f.name for f in dataclasses.fields(cls) if f.name != "between"]
    check_keys(table, ("between", "kind", *fields), path)
    between = _between(table, path, names)
    optional, extra = optional_keys(cls), {}
    if "schedule" in table:  # only kinds with a schedule field get here (check_keys)
        extra["schedule"] = _schedule(table["schedule"], f"{path}.schedule", cls.units["schedule"])
        extra["area"] = float(extra["schedule"][1][0])  # the area before the schedule starts
        optional.add("area")
    kwargs = {**extra, **_kwargs(cls, table, path, optional, skip=("between", "schedule"))}
    valve = _make(cls, path, between=between, **kwargs)
    _make(valve.check_gas, path, gas=gas)  # what the valve needs of the gas (laminar ratio above critical)
    return valve


def _schedule(value, path, units):
    if not isinstance(value, dict):
        raise ConfigError('expected a table { time = ["0 s", ...], area = ["2 mm^2", ...] }', key=path, value=value)
    check_keys(value, ("time", "area"), path)
    t, a = (np.array(x) for x in parse_quantity_lists(value, ("time", "area"), units, path))
    if np.any(np.diff(t) <= 0):
        raise ConfigError("expected strictly increasing times", key=f"{path}.time", value=value["time"])
    if np.any(a < 0):
        raise ConfigError("expected areas >= 0", key=f"{path}.area", value=value["area"])
    return t, a


def _between(table, path, names) -> tuple:
    key, value = f"{path}.between", table.get("between")
    if value is None:
        raise ConfigError(f"missing required key; expected the names of two chambers ({', '.join(names)})", key=key)
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(b, str) for b in value)):
        raise ConfigError("expected a list of two chamber names", key=key, value=value)
    for b in value:
        if b not in names:
            raise ConfigError(
                f"unknown chamber {b!r}{did_you_mean(b, names)} (chambers: {', '.join(map(repr, names))})",
                key=key,
                value=value,
            )
    if value[0] == value[1]:
        raise ConfigError("expected two different chambers", key=key, value=value)
    return tuple(value)


def _elements(data) -> list:
    if "element" in data and "bellows" in data:
        raise ConfigError(
            "give the bellows either as [[element]] tables or as a [bellows] table, not both", key="bellows"
        )
    specs = [
        (pick_kind(t, f"element[{i}]", ELEMENT_KINDS, "element"), t, f"element[{i}]", ("kind",))
        for i, t in enumerate(array_of_tables(data, "element"))
    ]
    for kind, spec in section(data, "bellows").items():
        path = f"bellows.{kind}"
        if kind not in ELEMENT_KINDS:
            raise ConfigError(
                f"unknown element kind{did_you_mean(kind, ELEMENT_KINDS)} ({one_of(ELEMENT_KINDS)})",
                key=path,
                value=spec,
            )
        many = isinstance(spec, list)  # [[bellows.jenkins]]: several of a kind
        for j, t in enumerate(spec if many else [spec]):
            if not isinstance(t, dict):
                raise ConfigError(f"expected a table of {kind} parameters", key=path, value=spec)
            specs.append((kind, t, f"{path}[{j}]" if many else path, ()))
    out = []
    for kind, table, path, extra in specs:
        cls = ELEMENT_KINDS[kind]
        fields = dataclasses.fields(cls)
        check_keys(table, (*extra, *(f.name for f in fields)), path)
        out.append(_make(cls, path, **_kwargs(cls, table, path, optional_keys(cls))))
    return out


def _solver(table) -> SolverOptions:
    fields = dataclasses.fields(SolverOptions)
    check_keys(table, [f.name for f in fields], "solver")
    kwargs = {}
    for f in fields:
        if f.name not in table:
            continue
        v, full = table[f.name], f"solver.{f.name}"
        if isinstance(f.default, str):
            if not isinstance(v, str):
                raise ConfigError("expected a string", key=full, value=v)
            kwargs[f.name] = v
            continue
        integer = isinstance(f.default, int)
        ok = not isinstance(v, bool) and isinstance(v, int if integer else (int, float))
        if not ok or not (v >= 0 if integer else 0 < v < math.inf):
            raise ConfigError(
                f"expected a {'non-negative integer' if integer else 'positive finite number'}", key=full, value=v
            )
        kwargs[f.name] = int(v) if integer else float(v)
    return _make(SolverOptions, "solver", **kwargs)


# -- small helpers ---------------------------------------------------------------------------


def _qty(table, key, path, default=_REQUIRED, bound=None) -> float:
    """SI value of ``table[key]`` in the unit of ``key``; ``bound`` ``">0"`` or ``">=0"`` checks its sign."""
    full, want = join_key(path, key), describe(QUANTITY_UNITS[key])
    if key not in table:
        if default is _REQUIRED:
            raise ConfigError(f"missing required key; expected {want}", key=full)
        return default
    value = parse_quantity(table[key], QUANTITY_UNITS[key], full)
    if bound and not (value > 0 if bound == ">0" else value >= 0):
        absolute = "(absolute) " if key in ("pressure", "temperature") else ""
        sign = "positive" if bound == ">0" else "non-negative"
        raise ConfigError(f"expected a {sign} {absolute}{want.split(' ', 1)[1]}", key=full, value=table[key])
    return value


def _make(factory, path, **kwargs):
    """Call a physics constructor, turning its ValueError into a ConfigError under ``path``."""
    try:
        return factory(**kwargs)
    except ValueError as exc:
        named = bool(path) and str(exc).startswith(f"{path}.")  # the message names its key already
        raise ConfigError(str(exc), key=None if named else path or None) from exc


# -- writing ---------------------------------------------------------------------------------


def _area_out(table: AreaTable):
    if len(table.z) == 1 and table.z[0] == 0.0:
        return float(table.value[0])
    return {"z": table.z, "value": table.value}


def model_to_dict(model: LFD) -> dict:
    """The configuration dict of ``model``, every quantity as a string in its SI unit (exact round trip)."""
    names = model.chamber_names
    valves = []
    for v in model.valves:
        entry = {"between": [names[b] if isinstance(b, (int, np.integer)) else b for b in v.between], "kind": v.kind}
        entry.update((f.name, getattr(v, f.name)) for f in dataclasses.fields(v) if f.name != "between")
        if entry.get("schedule") is not None:
            entry["schedule"] = {"time": entry["schedule"][0], "area": entry["schedule"][1]}
        valves.append(entry)
    out = {
        "name": model.name,
        "gas": {"kappa": model.gas.kappa, "gas_constant": model.gas.gas_constant},
        "ambient": {"pressure": model.ambient_pressure, "temperature": model.ambient_temperature},
        "initial": {"pressure": model.initial_pressure, "temperature": model.initial_temperature},
        "heat_transfer": _law_out(model.heat_transfer)
        if model.heat_transfer is not None
        else {"coefficient": model.heat_transfer_coefficient},
        "solver": dataclasses.asdict(model.solver),
        "chamber": [_chamber_out(c) for c in model.chambers],
        "valve": valves,
        "element": [
            {"kind": e.kind, **{f.name: getattr(e, f.name) for f in dataclasses.fields(e)}} for e in model.elements
        ],
    }
    out = {k: v for k, v in out.items() if v != []}
    out = with_units(out, quantity_units())
    if model.controls:
        out["control"] = [
            {
                "kind": c.kind,
                "valve": c.valve,
                **{f.name: _control_value_out(c, f.name) for f in dataclasses.fields(c) if f.name != "valve"},
            }
            for c in model.controls
        ]
    lc = model.level_control
    if lc is not None:
        out["level_control"] = {key: f"{getattr(lc, key)!r} {unit}" for key, unit in LEVEL_UNITS.items()}
        out["level_control"]["chamber"] = model.chambers[lc.chamber].name
    return out


def _control_value_out(c, name: str):
    """A controller's field as a quantity string in its SI unit (a tuple, e.g. a band, as a list of them)."""
    value = getattr(c, name)
    if isinstance(value, tuple):
        return [f"{v!r} {c.units[name]}".strip() for v in value]
    return f"{value!r} {c.units[name]}".strip()


def _law_out(law) -> dict:
    return {"kind": law.kind, **{f.name: getattr(law, f.name) for f in dataclasses.fields(law)}}


def _chamber_out(c) -> dict:
    out = {
        "name": c.name,
        "volume": c.volume,
        "displacement_area": _area_out(c.displacement_area),
        "bearing_area": _area_out(c.bearing_area),
        "wall_area": c.wall_area,
    }
    if c.heat_transfer is not None:
        out["heat_transfer"] = _law_out(c.heat_transfer)
    if c.wall is not None:
        out.update(wall_heat_capacity=c.wall.heat_capacity, outer_coefficient=c.wall.outer_coefficient)
        if c.wall.outer_speeds:
            out["outer_coefficient"] = {
                "speed": [f"{v!r} m/s" for v in c.wall.outer_speeds],
                "coefficient": [f"{h!r} W/(m^2*K)" for h in c.wall.outer_coefficients],
            }
        if c.wall.outer_area is not None:
            out["outer_area"] = c.wall.outer_area
    return out


def model_to_toml(model: LFD) -> str:
    """TOML text of ``model``; ``build_model(tomllib.loads(model_to_toml(m)))`` reproduces every SI value.

    Parameters
    ----------
    model : LFD
        The model to write (its values SI: [Pa], [K], [m^3], [m^2], ...).

    Returns
    -------
    str
        A configuration file's text: every quantity written with its SI unit (``"900000.0 Pa"``),
        pressures absolute.

    Examples
    --------
    >>> import tomllib
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> text = asp.model_to_toml(model)
    >>> again = asp.build_model(tomllib.loads(text))
    >>> again.initial_pressure, again.valves[0].area, again == model     # [Pa], [m^2]: the round trip
    (900000.0, 4e-06, True)
    """
    return f"# airspring model {model.name!r}: SI units, absolute pressures.\n" + format_toml(model_to_dict(model))


def fragment_to_toml(fragment: dict) -> str:
    """TOML text of a parameter fragment, e.g. fitted values to merge into a configuration.

    Plain numbers under a dimensional key (``"coefficient": 12.0``) are taken as SI and written
    with their SI unit; strings with units are written as given. ``[valve]`` applies to every
    valve and ``[bellows]`` replaces the elements when merged (:func:`merge_fragment`).
    """
    return format_toml(with_units(fragment, quantity_units()))


def merge_fragment(data: dict, fragment: dict) -> dict:
    """Deep-merge a parameter fragment into a configuration dict (neither input is changed).

    Rules: tables merge key by key; a table given where the configuration has an array of tables
    (``[valve]`` onto ``[[valve]]``) applies to every entry; ``bellows`` or ``element`` replace
    all elements; ``load`` replaces ``pressure`` (and vice versa), ``area`` replaces ``schedule``
    (and vice versa); anything else replaces the value.
    """
    out = copy.deepcopy(dict(data))
    for key, value in fragment.items():
        if key in ("bellows", "element"):
            out.pop("bellows", None)
            out.pop("element", None)
            out[key] = copy.deepcopy(value)
        elif key in _ARRAYS and isinstance(value, dict) and not out.get(key):
            raise ConfigError(
                f"the fragment's [{key}] table applies to every [[{key}]], but the configuration has none",
                key=key,
                value=value,
            )
        else:
            out[key] = _merge(out.get(key), value)
    return out


def _merge(base, new):
    if not isinstance(new, dict):
        return copy.deepcopy(new)
    if isinstance(base, list):
        return [_merge(b, new) for b in base]
    if not isinstance(base, dict):
        return copy.deepcopy(new)
    merged = dict(base)
    for a, b in _EXCLUSIVE:
        for given, dropped in ((a, b), (b, a)):
            if given in new:
                merged.pop(dropped, None)
    for k, v in new.items():
        merged[k] = _merge(merged.get(k), v)
    return merged
