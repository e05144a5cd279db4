r"""Units at the edges: parse quantities with units to SI floats, and write them back.

Users write quantities with their units (``"9 bar"``, ``"1.5 L"``, ``"20 degC"``,
``"8 N/mm"``); the code works in SI. :func:`parse_quantity` converts once, at load time.

One shared :class:`pint.UnitRegistry` serves the whole package (:func:`unit_registry`); it
is created on first use because pint is slow to import. It computes with
:class:`decimal.Decimal` magnitudes, so decimal unit prefixes convert exactly: ``"1.5 L"``
gives exactly ``0.0015`` [m^3] and ``"20 degC"`` exactly ``293.15`` [K] (offset units are
handled by splitting the number from the unit). A number written with its SI unit, as
:func:`format_quantity` writes it, reads back to the identical float.

The TOML text helpers sit here too: :func:`load_toml` (file to dict, with file and line in
its errors) and :func:`format_toml` (dict to text), used by :mod:`airspring.io.config`.
"""

from __future__ import annotations

import functools
import json
import math
import numbers
import re
import tomllib
from decimal import Decimal
from pathlib import Path
from typing import Any

from .errors import ConfigError, toml_inline

__all__ = [
    "DIMENSION_NAMES",
    "unit_registry",
    "dimensionality",
    "is_dimensionless",
    "name_of",
    "describe",
    "parse_quantity",
    "format_quantity",
    "to_unit",
    "parse_quantity_lists",
    "with_units",
    "load_toml",
    "format_toml",
]

_REGISTRY = None

#: Reference SI units the configuration uses, with a name and an example for messages.
DIMENSION_NAMES = (
    ("Pa", "a pressure", "9 bar"),
    ("m^3", "a volume", "1.5 L"),
    ("m^2", "an area", "200 cm^2"),
    ("m", "a length", "40 mm"),
    ("K", "a temperature", "20 degC"),
    ("N", "a force", "6.4 kN"),
    ("N/m", "a stiffness", "8 N/mm"),
    ("s", "a time", "0.02 s"),
    ("W/(m^2*K)", "a heat transfer coefficient", "20 W/(m^2*K)"),
    ("J/(kg*K)", "a specific gas constant", "287.05 J/(kg*K)"),
    ("kg/(s*Pa)", "a valve conductance", "1e-8 kg/(s*Pa)"),
    ("m^2/Pa", "an area resilience", "1e-11 m^2/Pa"),
    ("kg", "a mass", "2.5 kg"),
    ("J", "an energy", "1.5 J"),
    ("W", "a power", "10 W"),
    ("Hz", "a frequency", "2 Hz"),
    ("m/s", "a speed", "0.3 m/s"),
    ("m/s^2", "an acceleration", "9.81 m/s^2"),
    ("kg/s", "a damping coefficient or a mass flow", "500 N*s/m"),
    ("kg/m^3", "a density", "1.2 kg/m^3"),
)

_NON_FINITE = re.compile(r"^\s*([+-]?(?:inf(?:inity)?|nan))\b", re.IGNORECASE)
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


def unit_registry():
    """The package's shared :class:`pint.UnitRegistry` (Decimal magnitudes), created on first call.

    pint's own cache of the parsed unit definitions (in the user cache directory) makes the
    build about ten times faster after the first time; where it cannot be written the
    registry is built without it. pint is imported with dask hidden (:func:`airspring._startup.modules_hidden`;
    its dask-array wrappers serve no quantity here, and importing ``dask.base`` costs ~0.13 s).
    """
    global _REGISTRY
    if _REGISTRY is None:
        from .._startup import modules_hidden

        with modules_hidden("dask"):
            import pint

        try:
            _REGISTRY = pint.UnitRegistry(non_int_type=Decimal, cache_folder=":auto:")
        except OSError:
            _REGISTRY = pint.UnitRegistry(non_int_type=Decimal)
    return _REGISTRY


@functools.lru_cache(maxsize=None)
def _dimensionality_of(unit: str):
    if unit in ("", "1", "dimensionless", "-"):
        return unit_registry().Quantity(1, "dimensionless").dimensionality
    return unit_registry().get_dimensionality(unit)


def dimensionality(expected) -> Any:
    """The pint dimensionality of ``expected``: a unit string (``"N/m"``, ``""`` for a plain number),
    a dimension string (``"[length]**3"``), a pint unit or quantity, or a dimensionality itself."""
    if isinstance(expected, str):
        return _dimensionality_of(expected.strip())
    if expected is None:
        return _dimensionality_of("")
    if hasattr(expected, "dimensionality"):
        return expected.dimensionality
    return expected


def is_dimensionless(expected) -> bool:
    """Whether ``expected`` (as for :func:`dimensionality`) means a plain number."""
    return not dict(dimensionality(expected))


@functools.lru_cache(maxsize=None)
def _names() -> dict:
    reg = unit_registry()
    return {reg.get_dimensionality(u): (name, example) for u, name, example in DIMENSION_NAMES}


def name_of(expected) -> str:
    """Words for a dimension: ``"a pressure"``, ``"a plain number"``, else the pint dimensionality."""
    dim = dimensionality(expected)
    if not dict(dim):
        return "a plain number"
    known = _names().get(dim)
    return known[0] if known else f"a quantity of dimension {dim}"


def describe(expected) -> str:
    """What a value should look like: ``'a volume (like "1.5 L")'``; ``"a plain number"`` if dimensionless."""
    dim = dimensionality(expected)
    known = _names().get(dim)
    if not dict(dim) or not known:
        return name_of(dim)
    return f"{known[0]} (like {json.dumps(known[1])})"


def parse_quantity(text, expected_dimension, key: str = "value") -> float:
    """Parse a quantity with its unit to its SI value.

    Parameters
    ----------
    text : str, float or pint.Quantity
        ``"1.5 L"``, ``"20 degC"``, ``"8 N/mm"``, a pint quantity; a plain number only where
        ``expected_dimension`` is dimensionless (a string such as ``"85 %"`` is accepted there too).
    expected_dimension : str or dimensionality
        A reference unit (``"Pa"``, ``"m^3"``, ``"W/(m^2*K)"``, ``""`` for a plain number) or a
        pint dimensionality.
    key : str
        Key path named in error messages, e.g. ``"chamber[1].volume"``.

    Returns
    -------
    float
        The value in coherent SI base units [Pa, m^3, K, N/m, ...]; absolute for temperatures
        (``"20 degC"`` -> 293.15 [K]).

    Raises
    ------
    ConfigError
        Missing unit, unknown unit, wrong dimension, not a number, not finite (``nan``, ``inf``).
    """
    dim = dimensionality(expected_dimension)
    want = describe(dim)
    return _finite(_parse_any(text, dim, want, key), want, key, text)


def _finite(value: float, want: str, key: str, text) -> float:
    """``value`` if finite; a NaN or an infinity in a quantity is never meant (a length, a pressure...)."""
    if math.isnan(value):
        raise ConfigError(f"expected {want}, got not-a-number", key=key, value=text)
    if math.isinf(value):
        raise ConfigError(
            f"expected {want} with a finite value, got {'-' if value < 0 else ''}infinity", key=key, value=text
        )
    return value


def _parse_any(text, dim, want: str, key: str) -> float:
    """The SI value of ``text`` (any accepted form), not yet checked for being finite."""
    if isinstance(text, bool) or text is None:
        raise ConfigError(f"expected {want}", key=key, value=text)
    if isinstance(text, numbers.Real):
        if not dict(dim):
            return float(text)
        raise ConfigError(f"missing unit; expected {want}", key=key, value=text)
    if isinstance(text, (list, tuple, dict)):
        kind = "a table" if isinstance(text, dict) else "a list"
        raise ConfigError(f"expected a single value, {want}; got {kind}", key=key, value=text)
    if hasattr(text, "to_base_units") and hasattr(text, "dimensionality"):
        quantity = _own(text)
    elif isinstance(text, str):
        quantity = _parse_text(text, dim, key)
        if quantity is None:  # a bare number
            return float(text)
    else:
        raise ConfigError(f"expected {want}, got a {type(text).__name__}", key=key, value=repr(text))
    if quantity.dimensionality != dim:
        raise ConfigError(f"expected {want}, got {name_of(quantity.dimensionality)}", key=key, value=text)
    try:
        return float(quantity.to_base_units().magnitude)
    except Exception as exc:  # pint offset/conversion problems
        raise ConfigError(f"cannot convert to SI ({exc}); expected {want}", key=key, value=text) from exc


def _parse_text(text: str, dim, key: str):
    """A pint quantity from ``text``; None for a bare number where a plain number is expected."""
    want = describe(dim)
    reg = unit_registry()
    special = _NON_FINITE.match(text)
    if special:  # "inf bar", "-inf", "nan degC": never a meant quantity (pint cannot offset them either)
        _finite(float(special.group(1)), want, key, text)
    match = _NUMBER.match(text)
    try:
        if match:
            number, unit = match.group(1), match.group(2)
            if not unit:
                if not dict(dim):
                    return None
                raise ConfigError(f"missing unit; expected {want}", key=key, value=text)
            return reg.Quantity(Decimal(number), unit)
        quantity = reg.parse_expression(text)
    except ConfigError:
        raise
    except Exception as exc:  # pint raises many kinds (UndefinedUnitError, DefinitionSyntaxError, ...)
        name = type(exc).__name__
        if name == "UndefinedUnitError":
            raise ConfigError(f"unknown unit {_unit_names(exc)}; expected {want}", key=key, value=text) from exc
        raise ConfigError(f"cannot read this as a quantity; expected {want}", key=key, value=text) from exc
    if not hasattr(quantity, "dimensionality"):  # parse_expression gave a plain number
        if not dict(dim):
            return reg.Quantity(Decimal(str(quantity)), "dimensionless")
        raise ConfigError(f"missing unit; expected {want}", key=key, value=text)
    return quantity


def _own(quantity):
    """A pint quantity of another registry in the shared one (exact decimal conversion), if it can be."""
    reg = unit_registry()
    if getattr(quantity, "_REGISTRY", None) is reg:
        return quantity
    try:
        return reg.Quantity(Decimal(repr(float(quantity.magnitude))), str(quantity.units))
    except Exception:  # odd magnitudes or units: keep the quantity of its own registry
        return quantity


def _unit_names(exc) -> str:
    names = getattr(exc, "unit_names", None) or getattr(exc, "args", ("?",))[:1]
    if isinstance(names, str):
        names = [names]
    return ", ".join(json.dumps(str(n)) for n in names)


def format_quantity(value: float, unit: str) -> str:
    """An SI value with its SI unit, e.g. ``format_quantity(0.0015, "m^3") == "0.0015 m^3"``.

    Written with ``repr`` precision: :func:`parse_quantity` reads it back to the identical float.
    A dimensionless ``unit`` (``""``) gives the number alone.
    """
    text = repr(float(value))
    return text if not unit else f"{text} {unit}"


def to_unit(value: float, unit: str) -> float:
    """An SI value [base units] expressed in ``unit`` (for display), e.g. ``to_unit(9e5, "bar") == 9.0``."""
    reg = unit_registry()
    base = reg.Quantity(Decimal(repr(float(value))), reg.Quantity(Decimal(1), unit).to_base_units().units)
    return float(base.to(unit).magnitude)


def parse_quantity_lists(table: dict, keys, units: dict, path: str, allow_scalar: bool = False) -> list:
    """Parse the lists ``table[k]`` (``k`` in ``keys``, all required) of quantities, of equal length.

    Parameters
    ----------
    table : dict
    keys : sequence of str
    units : dict
        Reference unit of each key (as for :func:`parse_quantity`).
    path : str
        Key path of ``table`` for messages; entries are named ``path.key[j]``.
    allow_scalar : bool
        Take a single value as a list of one.

    Returns
    -------
    list of list of float
        SI values, one list per key.
    """
    out = []
    for k in keys:
        full = f"{path}.{k}" if path else k
        plural = f"values, each {describe(units[k])}"
        if k not in table:
            raise ConfigError(f"missing required key; expected a list of {plural}", key=full)
        items = table[k]
        if allow_scalar and not isinstance(items, (list, tuple)):
            items = [items]
        if not isinstance(items, (list, tuple)) or not items:
            raise ConfigError(f"expected a non-empty list of {plural}", key=full, value=items)
        out.append([parse_quantity(x, units[k], f"{full}[{j}]") for j, x in enumerate(items)])
    lengths = [len(x) for x in out]
    if len(set(lengths)) > 1:
        given = ", ".join(f"{k} has {n}" for k, n in zip(keys, lengths))
        raise ConfigError(
            f"list lengths differ ({given} entries); expected lists of equal length",
            key=path,
            value={k: table[k] for k in keys},
        )
    return out


def with_units(value, units: dict, key: str | None = None):
    """``value`` with every plain number under a dimensional key of ``units`` written as SI text.

    ``with_units({"coefficient": 12.0}, {"coefficient": "W/(m^2*K)"}) == {"coefficient": "12.0 W/(m^2*K)"}``;
    strings, booleans, dimensionless and unknown keys are kept; tables and lists are followed.
    """
    if isinstance(value, dict):
        return {k: with_units(v, units, k) for k, v in value.items()}
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [with_units(v, units, key) for v in value]
    unit = units.get(key)
    if unit is None or isinstance(value, (str, bool)) or not isinstance(value, numbers.Real):
        return value
    return format_quantity(float(value), unit) if unit else float(value)


# -- TOML text ----------------------------------------------------------------------------


def load_toml(path) -> dict:
    """Read a TOML file to a dict, with :class:`ConfigError` for a missing file or bad syntax."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")  # a UTF-8 byte order mark is accepted, as by the CSV readers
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


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def format_toml(data: dict) -> str:
    """TOML text for a nested dict of strings, numbers, booleans, lists and tables.

    Tables become ``[section]`` headers, lists of tables ``[[section]]``; a table inside an
    array element is written inline (``{ z = [...], value = [...] }``).
    """
    lines: list[str] = []
    _write_table(lines, data, ())
    return "\n".join(lines).strip() + "\n"


def _is_table_list(value) -> bool:
    return isinstance(value, (list, tuple)) and bool(value) and all(isinstance(v, dict) for v in value)


def _write_table(lines, table: dict, path: tuple, header: str | None = None):
    only_subtables = table and all(isinstance(v, dict) or _is_table_list(v) for v in table.values())
    if header and not only_subtables:
        if lines:
            lines.append("")
        lines.append(header)
    subtables = []
    for key, value in table.items():
        if value is None:
            continue
        if isinstance(value, dict) or _is_table_list(value):
            subtables.append((key, value))
        else:
            lines.append(f"{_key(key)} = {_inline(value)}")
    for key, value in subtables:
        sub = path + (key,)
        dotted = ".".join(_key(k) for k in sub)
        if isinstance(value, dict):
            _write_table(lines, value, sub, f"[{dotted}]")
        else:
            for element in value:
                _write_array_element(lines, element, f"[[{dotted}]]")


def _write_array_element(lines, element: dict, header: str):
    if lines:
        lines.append("")
    lines.append(header)
    for key, value in element.items():
        if value is not None:
            lines.append(f"{_key(key)} = {_inline(value)}")


def _key(key) -> str:
    key = str(key)
    return key if _BARE_KEY.match(key) else json.dumps(key)


def _inline(value) -> str:
    return toml_inline(value, strict=True, key=_key)
