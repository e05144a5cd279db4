r"""Design variables: configuration values named by a path, with bounds in units.

A path names one quantity of a configuration (the dict of a TOML file), as error messages
name it: ``valve[0].area``, ``chamber[lower].volume`` (an array of tables indexed by position
or by ``name``), ``element[1].slip_force``, ``control.on_area`` (a valve controller's),
``vehicle.tire_damping``, ``heat_transfer.coefficient``;
in a full car ``front.valve[0].area`` or ``rear.chamber[lower].volume`` (that axle's LFD configuration,
read in: :func:`~airspring.vehicle.config.inline_lfds`) and ``vehicle.front.tire_damping``.
:func:`parse_vary` reads ``PATH=LOW:HIGH`` with units (``valve[0].area=1mm^2:20mm^2``) into a
:class:`DesignVariable`; :func:`set_value` writes an SI value into a copy of the configuration
(in the key's SI unit, read back exactly by the configuration reader).

Unknown sections, keys, indices or chamber names, and bounds of the wrong dimension, raise a
:class:`~airspring.io.errors.ConfigError` that names the path and suggests the closest name.
"""

from __future__ import annotations

import copy
import dataclasses
import re
from dataclasses import dataclass

from ..io.errors import ConfigError, did_you_mean
from ..io.quantities import describe, format_quantity, parse_quantity, to_unit
from . import parameters

__all__ = [
    "DesignVariable",
    "VEHICLE_UNITS",
    "parse_path",
    "unit_of",
    "get_value",
    "set_value",
    "parse_vary",
    "column_name",
]

#: SI units of the ``[vehicle]`` keys (:data:`airspring.vehicle.parameters.UNITS`)
VEHICLE_UNITS = parameters.UNITS
#: keys a section may hold even when the file leaves them out (defaults)
_SECTION_KEYS = {
    "gas": ("kappa", "gas_constant"),
    "ambient": ("pressure", "temperature"),
    "initial": ("pressure", "temperature", "load"),
    "heat_transfer": ("coefficient",),
    "vehicle": tuple(p.key for p in parameters.QUARTER_CAR),
}
_EXTRA_UNITS = {"damping": "N*s/m"}
_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[([^\[\]]+)\])?$")


def parse_path(path: str) -> list[tuple[str, str | None]]:
    """``"chamber[lower].volume"`` -> ``[("chamber", "lower"), ("volume", None)]``."""
    parts = str(path).strip().split(".")
    out = []
    for part in parts:
        m = _SEGMENT.match(part.strip())
        if not m:
            raise ConfigError(
                "expected a configuration path like valve[0].area, chamber[lower].volume or vehicle.tire_damping",
                key=str(path),
            )
        out.append((m.group(1), m.group(2)))
    return out


def _axle_root(data, path: str) -> tuple:
    """(the table ``path`` is read in, its segments there): a full car's ``front.X`` / ``rear.X`` is ``X`` in
    that axle's LFD configuration (``vehicle.front.lfd`` as a table: :func:`~airspring.vehicle.config.inline_lfds`)."""
    segments = parse_path(path)
    head = segments[0]
    full = isinstance(data, dict) and isinstance(data.get("vehicle"), dict) and data["vehicle"].get("kind") == "full"
    if full and head[0] not in ("front", "rear", "vehicle"):
        raise ConfigError(
            "a full car's path starts with front. or rear. (a value of that axle's LFD, e.g. "
            f"front.{path}) or vehicle. (e.g. vehicle.front.tire_damping)",
            key=str(path),
        )
    if not (full and head in (("front", None), ("rear", None)) and len(segments) > 1):
        return data, segments
    axle = data["vehicle"].get(head[0])
    if not isinstance(axle, dict) or "lfd" not in axle:
        raise ConfigError(f"the full car has no vehicle.{head[0]}.lfd", key=str(path))
    lfd = axle["lfd"]
    if not isinstance(lfd, dict):
        raise ConfigError(
            f"vehicle.{head[0]}.lfd is the file {lfd!r}: a design varies the LFD's configuration "
            "read in (airspring.vehicle.config.inline_lfds)",
            key=str(path),
        )
    return lfd, segments[1:]


def unit_of(path: str) -> str:
    """The SI unit of the quantity at ``path`` (``""`` for a plain number)."""
    from ..io.config import quantity_units

    segments = parse_path(path)
    key = segments[-1][0]
    if segments[0][0] in ("front", "rear") and len(segments) > 1:
        segments = segments[1:]  # a full car's axle: a path in its LFD's configuration
    if segments[0][0] == "vehicle" and key in VEHICLE_UNITS:
        return VEHICLE_UNITS[key]
    # the format's unit table: the sections' keys and those of every registered kind (controllers' too)
    from ..physics.control import CONTROL_KINDS

    units = {**_EXTRA_UNITS, **quantity_units()}
    if segments[0][0] == "control":
        units.update((k, u) for cls in CONTROL_KINDS.values() for k, u in cls.units.items() if k != "valve")
    if key not in units:
        raise ConfigError(f"not a quantity of the configuration{did_you_mean(key, units)}", key=str(path))
    return units[key]


def _index(node, name, index, where, path):
    """The table ``node[name][index]`` of an array of tables (position or ``name`` value)."""
    tables = node.get(name) if isinstance(node, dict) else None
    if not isinstance(tables, list) or not tables:
        raise ConfigError(f"the configuration has no [[{name}]] tables", key=path)
    if re.fullmatch(r"[+-]?\d+", index.strip()):
        k = int(index)
        if not 0 <= k < len(tables):
            raise ConfigError(
                f"index {k} out of range: the configuration has {len(tables)} [[{name}]] "
                f"table(s), indices 0..{len(tables) - 1}",
                key=path,
            )
        return tables[k]
    names = [t.get("name") for t in tables if isinstance(t, dict)]
    if index not in names:
        raise ConfigError(
            f"no [[{name}]] named {index!r}{did_you_mean(index, [n for n in names if n])} "
            f"(names: {', '.join(map(str, names))})",
            key=path,
        )
    return tables[names.index(index)]


def _allowed_keys(table: dict, section: str, full: str = "") -> list[str]:
    """Keys the table holds or may hold: its own, its section's defaults, its kind's fields (``full``: a full
    car's ``"body"`` or ``"axle"`` table, whose keys are :data:`~airspring.vehicle.parameters.FULL_CAR` and
    :data:`~airspring.vehicle.parameters.AXLE`)."""
    from ..physics.control import CONTROL_KINDS
    from ..physics.elements import ELEMENT_KINDS
    from ..physics.valves import VALVE_KINDS

    keys = list(table)
    if full:
        return list(dict.fromkeys(keys + [p.key for p in (parameters.FULL_CAR if full == "body" else parameters.AXLE)]))
    keys += list(_SECTION_KEYS.get(section, ()))
    registries: dict[str, dict] = {"valve": VALVE_KINDS, "element": ELEMENT_KINDS, "control": CONTROL_KINDS}
    registry = registries.get(section)
    if registry and table.get("kind") in registry:
        keys += [f.name for f in dataclasses.fields(registry[table["kind"]]) if f.name != "between"]
    return list(dict.fromkeys(keys))


def _full_table(data, node, segments) -> str:
    """``"body"`` or ``"axle"`` where ``node`` is a full car's ``[vehicle]`` or ``[vehicle.front|rear]`` table."""
    vehicle = data.get("vehicle") if isinstance(data, dict) else None
    if not (isinstance(vehicle, dict) and vehicle.get("kind") == "full" and segments[0] == ("vehicle", None)):
        return ""
    return "body" if node is vehicle else "axle" if len(segments) == 3 and segments[1][0] in ("front", "rear") else ""


def _locate(data: dict, path: str, create: bool = False) -> tuple[dict, str]:
    """The table holding the last key of ``path``, and that key; ConfigError if there is none."""
    root, segments = _axle_root(data, path)
    node, section = root, ""
    for name, index in segments[:-1]:
        section = section or name
        if index is not None:
            node = _index(node, name, index, section, path)
            continue
        if name not in node and create and name in _SECTION_KEYS:
            node[name] = {}
        if not isinstance(node.get(name), dict):
            options = [key for key, v in node.items() if isinstance(v, (dict, list))]
            options += [key for key in _SECTION_KEYS if node is root and key not in options]
            raise ConfigError(f"no [{name}] table in the configuration{did_you_mean(name, options)}", key=path)
        node = node[name]
    key, index = segments[-1]
    if index is not None:
        raise ConfigError("the last part of a path names a key, not a table", key=path)
    allowed = _allowed_keys(node, section or key, _full_table(root, node, segments))
    if key not in allowed:
        raise ConfigError(f"unknown key{did_you_mean(key, allowed)} (this table has: {', '.join(allowed)})", key=path)
    return node, key


def get_value(data: dict, path: str) -> float | None:
    """The SI value at ``path`` (None when the key is absent and takes its default)."""
    node, key = _locate(copy.deepcopy(data), path, create=True)
    if key not in node:
        return None
    return parse_quantity(node[key], unit_of(path), path)


def set_value(data: dict, path: str, value: float) -> dict:
    """A deep copy of ``data`` with the quantity at ``path`` set to ``value`` [SI].

    Examples
    --------
    >>> cfg = {"valve": [{"between": ["a", "b"], "kind": "orifice", "area": "4 mm^2"}]}
    >>> set_value(cfg, "valve[0].area", 8e-6)["valve"][0]["area"]
    '8e-06 m^2'
    """
    out = copy.deepcopy(data)
    node, key = _locate(out, path, create=True)
    if isinstance(node.get(key), (list, dict)):
        raise ConfigError("is a table or a list; only a single quantity can be varied", key=path, value=node[key])
    node[key] = format_quantity(float(value), unit_of(path))
    return out


@dataclass(frozen=True)
class DesignVariable:
    """A configuration value varied between bounds.

    Attributes
    ----------
    path : str
        Where it is in the configuration (``valve[0].area``).
    low, high : float
        Bounds [SI].
    unit : str
        The unit the bounds were written in (columns and plots show values in it).

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.io.quantities import load_toml
    >>> v = asp.parse_vary("valve[0].area=2mm^2:12mm^2", load_toml("examples/quarter_car.toml"))
    >>> isinstance(v, asp.DesignVariable), v.path, (v.low, v.high), v.unit      # bounds in SI [m^2]
    (True, 'valve[0].area', (2e-06, 1.2e-05), 'mm^2')
    """

    path: str
    low: float
    high: float
    unit: str

    def display(self, value: float) -> float:
        """``value`` [SI] in :attr:`unit`."""
        return to_unit(value, self.unit) if self.unit else float(value)

    @property
    def column(self) -> str:
        return column_name(self.path, self.unit)


def column_name(path: str, unit: str) -> str:
    """``("valve[0].area", "mm^2") -> "valve[0].area_mm2"``: a column name that carries the unit."""
    if not unit:
        return path
    text = unit.replace("**", "").replace("^", "").replace("*", "_").replace("/", "_per_").replace(" ", "")
    text = text.replace("(", "").replace(")", "").lower()
    return f"{path}_{text}"


def _unit_text(text: str) -> str:
    from ..io.quantities import _NUMBER

    m = _NUMBER.match(text)
    return m.group(2) if m else ""


def parse_vary(text: str, data: dict) -> DesignVariable:
    """Read ``PATH=LOW:HIGH`` (bounds with units, e.g. ``valve[0].area=1mm^2:20mm^2``).

    The path must name a quantity of ``data`` (see the module docstring); the bounds must carry
    the unit of its kind (a plain number only for a dimensionless value) with LOW < HIGH.

    Parameters
    ----------
    text : str
        ``PATH=LOW:HIGH``.
    data : dict
        The parsed configuration the path must name a value of.

    Returns
    -------
    DesignVariable
        The path and its bounds [SI], with the unit they were written in.

    Examples
    --------
    >>> cfg = {"valve": [{"between": ["a", "b"], "kind": "orifice", "area": "4 mm^2"}]}
    >>> v = parse_vary("valve[0].area=1mm^2:20mm^2", cfg)
    >>> v.low, v.high, v.unit, v.column
    (1e-06, 2e-05, 'mm^2', 'valve[0].area_mm2')
    """
    where = f"--vary {text}"
    if "=" not in str(text):
        raise ConfigError("expected PATH=LOW:HIGH, e.g. valve[0].area=1mm^2:20mm^2", key=where)
    path, bounds = (s.strip() for s in str(text).split("=", 1))
    _locate(copy.deepcopy(data), path, create=True)
    unit = unit_of(path)
    parts = bounds.split(":")
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise ConfigError(f"expected LOW:HIGH bounds with units, {describe(unit)}", key=path, value=bounds)
    low, high = (parse_quantity(p.strip(), unit, path) for p in parts)
    if not low < high:
        raise ConfigError("expected LOW < HIGH", key=path, value=bounds)
    shown = _unit_text(parts[1].strip()) or _unit_text(parts[0].strip()) or unit
    try:
        to_unit(1.0, shown) if shown else None
    except Exception:  # a unit pint reads but cannot convert to (offset units): show SI
        shown = unit
    return DesignVariable(path, float(low), float(high), shown)
