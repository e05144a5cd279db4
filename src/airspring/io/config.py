r"""Configuration files: TOML with units in, an :class:`~airspring.model.LFD` in SI out, and back.

The format is that of ``examples/lfd_2chamber.toml``: top-level ``name``; sections ``gas``,
``ambient``, ``initial``, ``heat_transfer``, ``solver``; arrays of tables ``[[chamber]]``,
``[[valve]]`` and ``[[element]]`` (or a ``[bellows]`` table whose keys are element kinds, as in
``truth.toml``). Every quantity carries its unit and is parsed to SI once, here
(:func:`~airspring.io.quantities.parse_quantity`). Valve and element kinds come from the
registries :data:`~airspring.physics.valves.VALVE_KINDS` and
:data:`~airspring.physics.elements.ELEMENT_KINDS`; their fields are the dataclass fields.

Problems raise :class:`~airspring.io.errors.ConfigError` naming the file, the key path
(0-based indices, e.g. ``chamber[1].volume``), the value and what was expected.
"""
from __future__ import annotations

import copy
import dataclasses
from pathlib import Path
import re
import tomllib
from typing import Any

import numpy as np

from ..model import LFD, SolverOptions
from ..physics.elements import ELEMENT_KINDS
from ..physics.gas import Gas
from ..physics.geometry import AreaTable, Chamber
from ..physics.valves import VALVE_KINDS
from .errors import ConfigError, array_of_tables, check_keys, did_you_mean, join_key, one_of, section
from .quantities import describe, format_quantity, format_toml, parse_quantity

__all__ = ["ConfigError", "load_config", "load_toml", "build_model", "model_to_dict", "model_to_toml",
           "fragment_to_toml", "merge_fragment", "QUANTITY_UNITS"]

#: SI reference unit of every quantity key of the format ("" for a plain number).
QUANTITY_UNITS = {
    "kappa": "", "gas_constant": "J/(kg*K)", "pressure": "Pa", "temperature": "K", "load": "N",
    "coefficient": "W/(m^2*K)", "volume": "m^3", "displacement_area": "m^2", "bearing_area": "m^2",
    "wall_area": "m^2", "z": "m", "value": "m^2", "area": "m^2", "time": "s",
    "discharge_coefficient": "", "laminar_pressure_ratio": "", "conductance": "kg/(s*Pa)",
    "opening_pressure": "Pa", "area_resilience": "m^2/Pa", "max_area": "m^2", "leak_area": "m^2",
    "stiffness": "N/m", "slip_force": "N", "relaxation_time": "s", "elastic_stiffness": "N/m",
}
SECTIONS = ("name", "gas", "ambient", "initial", "heat_transfer", "chamber", "valve", "element",
            "bellows", "solver")
CHAMBER_KEYS = ("name", "volume", "displacement_area", "bearing_area", "wall_area")
#: Valve fields that have a default; every other field of a valve kind must be given.
OPTIONAL_VALVE_KEYS = ("discharge_coefficient", "laminar_pressure_ratio", "leak_area", "schedule")
_ARRAYS = ("chamber", "valve", "element")
#: Keys of which one replaces the other when a fragment is merged.
_EXCLUSIVE = (("pressure", "load"), ("area", "schedule"))
_REQUIRED = object()


# -- reading ---------------------------------------------------------------------------------

def load_toml(path) -> dict:
    """Read a TOML file to a dict, with :class:`ConfigError` for a missing file or bad syntax."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("configuration file not found", source=str(p)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read the configuration file ({exc})", source=str(p)) from exc
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = re.search(r"line (\d+)", str(exc))
        line = ""
        if where:
            n = int(where.group(1))
            rows = text.splitlines()
            if 0 < n <= len(rows):
                line = f"; line {n} reads: {rows[n - 1].strip()!r}"
        raise ConfigError(f"TOML syntax error: {exc}{line}", source=str(p)) from exc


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
    """
    data = load_toml(path)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(path).stem, **data}
    return build_model(data, source=str(path))


def build_model(data: dict, source: str = "<dict>") -> LFD:
    """Build an LFD from an already parsed configuration (a dict shaped like the TOML file).

    Parameters
    ----------
    data : dict
        Quantities as strings with units (``"9 bar"``) or pint quantities.
    source : str
        Where ``data`` came from, named in error messages (a file name).

    Raises
    ------
    ConfigError
        For every invalid input, naming ``source``, the key path, the value and the expectation.
    """
    try:
        return _build(data)
    except ConfigError as exc:
        raise exc.with_source(source) from exc.__cause__


def _build(data) -> LFD:
    if not isinstance(data, dict):
        raise ConfigError(f"expected a table of sections ({', '.join(SECTIONS)})", value=type(data).__name__)
    check_keys(data, SECTIONS, "")
    name = data.get("name", "LFD")
    if not isinstance(name, str):
        raise ConfigError("expected a string", key="name", value=name)
    gas_t = section(data, "gas")
    check_keys(gas_t, ("kappa", "gas_constant"), "gas")
    gas = _make(Gas, "gas", kappa=_qty(gas_t, "kappa", "gas", 1.4),
                gas_constant=_qty(gas_t, "gas_constant", "gas", 287.05))
    amb = section(data, "ambient")
    check_keys(amb, ("pressure", "temperature"), "ambient")
    p_a = _positive(amb, "pressure", "ambient", 1e5)
    t_a = _positive(amb, "temperature", "ambient", 293.15)
    heat = section(data, "heat_transfer")
    check_keys(heat, ("coefficient",), "heat_transfer")
    h = _qty(heat, "coefficient", "heat_transfer", 0.0)
    if h < 0:
        raise ConfigError("expected a heat transfer coefficient >= 0", key="heat_transfer.coefficient",
                          value=heat["coefficient"])
    chambers = _chambers(data)
    names = [c.name for c in chambers]
    valves = [_valve(t, f"valve[{i}]", names) for i, t in enumerate(array_of_tables(data, "valve"))]
    elements = _elements(data)
    p0, t0 = _initial(data, chambers, p_a, t_a)
    solver = _solver(section(data, "solver"))
    return _make(LFD, "", chambers=chambers, valves=valves, elements=elements, gas=gas,
                 ambient_pressure=p_a, ambient_temperature=t_a, initial_pressure=p0,
                 initial_temperature=t0, heat_transfer_coefficient=h, name=name, solver=solver)


def _initial(data, chambers, p_a, t_a):
    if "initial" not in data:
        raise ConfigError(f"missing required section; expected [initial] with a pressure "
                          f"({describe('Pa')}) or a load ({describe('N')})", key="initial")
    init = section(data, "initial")
    check_keys(init, ("pressure", "temperature", "load"), "initial")
    t0 = _positive(init, "temperature", "initial", t_a)
    if "pressure" in init and "load" in init:
        raise ConfigError("give either pressure or load (load levelling), not both", key="initial",
                          value={"pressure": init["pressure"], "load": init["load"]})
    if "load" in init:
        load = _qty(init, "load", "initial")
        area = sum(c.bearing_area(0.0) for c in chambers)
        try:
            return LFD.pressure_for_load(load, area, p_a), t0
        except ValueError as exc:
            raise ConfigError(str(exc), key="initial.load", value=init["load"]) from exc
    if "pressure" not in init:
        raise ConfigError(f"missing required key; expected {describe('Pa')} (absolute), "
                          f"or initial.load ({describe('N')}) for load levelling", key="initial.pressure")
    return _positive(init, "pressure", "initial"), t0


def _chambers(data) -> list[Chamber]:
    if "chamber" not in data:
        raise ConfigError("missing required section; expected at least one [[chamber]]", key="chamber")
    out = []
    for i, t in enumerate(array_of_tables(data, "chamber")):
        path = f"chamber[{i}]"
        check_keys(t, CHAMBER_KEYS, path)
        name = _string(t, "name", path)
        for j, other in enumerate(out):
            if other.name == name:
                raise ConfigError(f"expected a unique chamber name; chamber[{j}] has it already",
                                  key=f"{path}.name", value=name)
        volume = _positive(t, "volume", path)
        disp = _area(t, "displacement_area", path)
        bearing = _area(t, "bearing_area", path, default=disp)
        wall = _qty(t, "wall_area", path, 0.0)
        if wall < 0:
            raise ConfigError(f"expected {describe('m^2')} >= 0", key=f"{path}.wall_area", value=t["wall_area"])
        out.append(_make(Chamber, path, name=name, volume=volume, displacement_area=disp,
                         bearing_area=bearing, wall_area=wall))
    if not out:
        raise ConfigError("expected at least one [[chamber]]", key="chamber", value=[])
    return out


def _area(table, key, path, default=_REQUIRED) -> AreaTable:
    full = f"{path}.{key}"
    if key not in table:
        if default is _REQUIRED:
            raise ConfigError(f"missing required key; expected {describe('m^2')} or a table "
                              f"{{ z = [...], value = [...] }}", key=full)
        return default
    value = table[key]
    if not isinstance(value, dict):
        return _make(AreaTable.constant, full, area=parse_quantity(value, "m^2", full))
    check_keys(value, ("z", "value"), full)
    z, v = _lists(value, ("z", "value"), full)
    return _make(AreaTable, full, z=np.array(z), value=np.array(v))


def _lists(table, keys, path, allow_scalar=False) -> list[list[float]]:
    """Parse equally long lists of quantities ``table[k]`` for ``k`` in ``keys`` (all required)."""
    out = []
    for k in keys:
        full = f"{path}.{k}"
        if k not in table:
            raise ConfigError(f"missing required key; expected a list of {_plural(k)}", key=full)
        items = table[k]
        if allow_scalar and not isinstance(items, (list, tuple)):
            items = [items]
        if not isinstance(items, (list, tuple)) or not items:
            raise ConfigError(f"expected a non-empty list of {_plural(k)}", key=full, value=items)
        out.append([parse_quantity(x, QUANTITY_UNITS[k], f"{full}[{j}]") for j, x in enumerate(items)])
    lengths = [len(x) for x in out]
    if len(set(lengths)) > 1:
        given = ", ".join(f"{k} has {n}" for k, n in zip(keys, lengths))
        raise ConfigError(f"list lengths differ ({given}); expected lists of equal length", key=path,
                          value={k: table[k] for k in keys})
    return out


def _plural(key) -> str:
    return describe(QUANTITY_UNITS[key]).replace("a ", "", 1).replace("an ", "", 1) + " values"


def _valve(table, path, names):
    if not isinstance(table, dict):
        raise ConfigError("expected a table", key=path, value=table)
    cls = VALVE_KINDS[_kind(table, path, VALVE_KINDS, "valve")]
    fields = [f.name for f in dataclasses.fields(cls) if f.name != "between"]
    check_keys(table, ("between", "kind", *fields), path)
    between = _between(table, path, names)
    kwargs: dict[str, Any] = {}
    if "schedule" in table and "schedule" in fields:
        t, a = _schedule(table["schedule"], f"{path}.schedule")
        kwargs["schedule"] = (t, a)
        kwargs["area"] = float(a[0])  # the area before the schedule starts (overridden if given)
    for f in fields:
        if f == "schedule":
            continue
        if f in table:
            kwargs[f] = parse_quantity(table[f], QUANTITY_UNITS[f], f"{path}.{f}")
        elif f not in OPTIONAL_VALVE_KEYS and f not in kwargs:
            raise ConfigError(f"missing required key; expected {describe(QUANTITY_UNITS[f])}",
                              key=f"{path}.{f}")
    return _make(cls, path, between=tuple(between), **kwargs)


def _schedule(value, path):
    if not isinstance(value, dict):
        raise ConfigError('expected a table { time = ["0 s", ...], area = ["2 mm^2", ...] }', key=path,
                          value=value)
    check_keys(value, ("time", "area"), path)
    t, a = (np.array(x) for x in _lists(value, ("time", "area"), path))
    if np.any(np.diff(t) <= 0):
        raise ConfigError("expected strictly increasing times", key=f"{path}.time", value=value["time"])
    if np.any(a < 0):
        raise ConfigError("expected areas >= 0", key=f"{path}.area", value=value["area"])
    return t, a


def _between(table, path, names):
    key = f"{path}.between"
    if "between" not in table:
        raise ConfigError(f"missing required key; expected the names of two chambers, e.g. "
                          f"{[*names[:2]]}".replace("'", '"'), key=key)
    value = table["between"]
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise ConfigError("expected a list of two chamber names", key=key, value=value)
    for b in value:
        if isinstance(b, bool) or not isinstance(b, (str, int)):
            raise ConfigError("expected a list of two chamber names", key=key, value=value)
        if isinstance(b, str) and b not in names:
            raise ConfigError(f"unknown chamber {b!r}{did_you_mean(b, names)} (chambers: "
                              f"{', '.join(map(repr, names))})", key=key, value=value)
        if isinstance(b, int) and not 0 <= b < len(names):
            raise ConfigError(f"chamber index {b} out of range; there are {len(names)} chambers",
                              key=key, value=value)
    idx = [names.index(b) if isinstance(b, str) else b for b in value]
    if idx[0] == idx[1]:
        raise ConfigError("expected two different chambers", key=key, value=value)
    return value


def _kind(table, path, registry, what) -> str:
    if "kind" not in table:
        raise ConfigError(f"missing required key; {one_of(registry)}", key=f"{path}.kind")
    kind = table["kind"]
    if kind not in registry:
        raise ConfigError(f"unknown {what} kind{did_you_mean(kind, registry)} ({one_of(registry)})",
                          key=f"{path}.kind", value=kind)
    return kind


def _elements(data) -> list:
    if "element" in data and "bellows" in data:
        raise ConfigError("give the bellows either as [[element]] tables or as a [bellows] table, not both",
                          key="bellows")
    out = []
    for i, t in enumerate(array_of_tables(data, "element")):
        path = f"element[{i}]"
        if not isinstance(t, dict):
            raise ConfigError("expected a table", key=path, value=t)
        out.append(_element(_kind(t, path, ELEMENT_KINDS, "element"), t, path, ("kind",)))
    bellows = section(data, "bellows")
    for kind, spec in bellows.items():
        path = f"bellows.{kind}"
        if kind not in ELEMENT_KINDS:
            raise ConfigError(f"unknown element kind{did_you_mean(kind, ELEMENT_KINDS)} "
                              f"({one_of(ELEMENT_KINDS)})", key=path, value=spec)
        specs = spec if isinstance(spec, list) else [spec]
        for j, t in enumerate(specs):
            p = f"{path}[{j}]" if isinstance(spec, list) else path
            if not isinstance(t, dict):
                raise ConfigError(f"expected a table of {kind} parameters", key=p, value=t)
            out.append(_element(kind, t, p, ()))
    return out


def _element(kind, table, path, extra):
    cls = ELEMENT_KINDS[kind]
    fields = dataclasses.fields(cls)
    check_keys(table, (*extra, *(f.name for f in fields)), path)
    list_keys = [f.name for f in fields if str(f.type).startswith(("tuple", "list"))]
    kwargs = {}
    given = [k for k in list_keys if k in table]
    if given:
        kwargs.update(zip(given, (tuple(x) for x in _lists(table, given, path, allow_scalar=True))))
    for f in fields:
        full = f"{path}.{f.name}"
        if f.name in table:
            if f.name not in list_keys:
                kwargs[f.name] = parse_quantity(table[f.name], QUANTITY_UNITS[f.name], full)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            want = describe(QUANTITY_UNITS[f.name])
            raise ConfigError(f"missing required key; expected {'a list of values, each ' if f.name in list_keys else ''}"
                              f"{want}", key=full)
    return _make(cls, path, **kwargs)


def _solver(table) -> SolverOptions:
    fields = dataclasses.fields(SolverOptions)
    check_keys(table, [f.name for f in fields], "solver")
    kwargs = {}
    for f in fields:
        if f.name not in table:
            continue
        v, full = table[f.name], f"solver.{f.name}"
        integer = isinstance(f.default, int)
        ok = not isinstance(v, bool) and isinstance(v, int if integer else (int, float))
        if not ok or not (v >= 0 if integer else v > 0):
            raise ConfigError(f"expected a {'non-negative integer' if integer else 'positive number'}",
                              key=full, value=v)
        kwargs[f.name] = int(v) if integer else float(v)
    return _make(SolverOptions, "solver", **kwargs)


# -- small helpers ---------------------------------------------------------------------------

def _string(table, key, path) -> str:
    if key not in table:
        raise ConfigError("missing required key; expected a string", key=join_key(path, key))
    if not isinstance(table[key], str) or not table[key]:
        raise ConfigError("expected a non-empty string", key=join_key(path, key), value=table[key])
    return table[key]


def _qty(table, key, path, default=_REQUIRED) -> float:
    if key not in table:
        if default is _REQUIRED:
            raise ConfigError(f"missing required key; expected {describe(QUANTITY_UNITS[key])}",
                              key=join_key(path, key))
        return default
    return parse_quantity(table[key], QUANTITY_UNITS[key], join_key(path, key))


def _positive(table, key, path, default=_REQUIRED) -> float:
    value = _qty(table, key, path, default)
    if not value > 0:
        extra = " (absolute)" if key in ("pressure", "temperature") else ""
        raise ConfigError(f"expected a positive {describe(QUANTITY_UNITS[key])[2:].lstrip()}{extra}",
                          key=join_key(path, key), value=table.get(key, value))
    return value


def _make(factory, path, **kwargs):
    """Call a physics constructor, turning its ValueError into a ConfigError under ``path``."""
    try:
        return factory(**kwargs)
    except ValueError as exc:
        raise ConfigError(str(exc), key=path or None) from exc


# -- writing ---------------------------------------------------------------------------------

def _si(key, value) -> Any:
    unit = QUANTITY_UNITS.get(key)
    if unit is None or isinstance(value, (str, bool)) or value is None:
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_si(key, v) for v in value]
    return format_quantity(value, unit) if unit else float(value)


def _area_out(table: AreaTable):
    if len(table.z) == 1 and table.z[0] == 0.0:
        return _si("area", table.value[0])
    return {"z": _si("z", table.z), "value": _si("value", table.value)}


def model_to_dict(model: LFD) -> dict:
    """The configuration dict of ``model``, every quantity as a string in its SI unit (exact round trip)."""
    names = model.chamber_names
    out = {"name": model.name,
           "gas": {"kappa": float(model.gas.kappa), "gas_constant": _si("gas_constant", model.gas.gas_constant)},
           "ambient": {"pressure": _si("pressure", model.ambient_pressure),
                       "temperature": _si("temperature", model.ambient_temperature)},
           "initial": {"pressure": _si("pressure", model.initial_pressure),
                       "temperature": _si("temperature", model.initial_temperature)},
           "heat_transfer": {"coefficient": _si("coefficient", model.heat_transfer_coefficient)},
           "solver": dataclasses.asdict(model.solver),
           "chamber": [{"name": c.name, "volume": _si("volume", c.volume),
                        "displacement_area": _area_out(c.displacement_area),
                        "bearing_area": _area_out(c.bearing_area),
                        "wall_area": _si("wall_area", c.wall_area)} for c in model.chambers]}
    valves = []
    for v in model.valves:
        entry = {"between": [names[b] if isinstance(b, (int, np.integer)) else b for b in v.between],
                 "kind": v.kind}
        for f in dataclasses.fields(v):
            value = getattr(v, f.name)
            if f.name == "between" or value is None:
                continue
            if f.name == "schedule":
                entry["schedule"] = {"time": _si("time", value[0]), "area": _si("area", value[1])}
            else:
                entry[f.name] = _si(f.name, value)
        valves.append(entry)
    if valves:
        out["valve"] = valves
    elements = [{"kind": e.kind, **{f.name: _si(f.name, getattr(e, f.name)) for f in dataclasses.fields(e)
                                    if getattr(e, f.name) is not None}} for e in model.elements]
    if elements:
        out["element"] = elements
    return out


def model_to_toml(model: LFD) -> str:
    """TOML text of ``model``; ``build_model(tomllib.loads(model_to_toml(m)))`` reproduces every SI value."""
    header = f"# airspring model {model.name!r}; SI units, absolute pressures.\n"
    return header + format_toml(model_to_dict(model))


def _with_units(value, key=None):
    if isinstance(value, dict):
        return {k: _with_units(v, k) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)) and any(isinstance(v, dict) for v in value):
        return [_with_units(v, key) for v in value]
    return _si(key, value) if key in QUANTITY_UNITS and QUANTITY_UNITS[key] else value


def fragment_to_toml(fragment: dict) -> str:
    """TOML text of a parameter fragment, e.g. fitted values to merge into a configuration.

    Plain numbers under a dimensional key (``"coefficient": 12.0``) are taken as SI and written
    with their SI unit; strings with units are written as given. ``[valve]`` applies to every
    valve and ``[bellows]`` replaces the elements when merged (:func:`merge_fragment`).
    """
    return format_toml(_with_units(fragment))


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
            raise ConfigError(f"the fragment's [{key}] table applies to every [[{key}]], but the "
                              f"configuration has none", key=key, value=value)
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
