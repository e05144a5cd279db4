"""Checks of the arguments of the Python API, made before any computation.

A wrong type is a :class:`TypeError` and a wrong value a :class:`ValueError`; both name the
argument, the value given and what was expected::

    model = 'lfd.toml': expected an LFD, got str (read a configuration file with airspring.load_config(path))
    samples = 12.5: expected a whole number (int) >= 8, got float
"""

from __future__ import annotations

import math
import numbers
from typing import Any, Iterable

__all__ = [
    "shown",
    "require_instance",
    "real_number",
    "whole_number",
    "positive_numbers",
    "optional_workers",
    "require_model",
]


def shown(value: Any, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters (for messages)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def require_instance(value, name: str, cls, what: str, hint: str = ""):
    """``value`` if it is a ``cls``; else a TypeError naming ``name``, ``what`` was expected and ``hint``."""
    if not isinstance(value, cls):
        raise TypeError(
            f"{name} = {shown(value)}: expected {what}, got {type(value).__name__}" + (f" ({hint})" if hint else "")
        )
    return value


def real_number(value, name: str, unit: str, *, minimum: float | None = None, inclusive: bool = False) -> float:
    """``value`` as a finite float [``unit``], above ``minimum`` (or equal to it when ``inclusive``).

    A non-number (a string, a bool, None) is a TypeError; NaN, an infinity or a value out of range
    a ValueError; both name ``name``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} = {shown(value)}: expected a number [{unit}], got {type(value).__name__}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {v!r} [{unit}]: expected a finite number")
    if minimum is not None and not (v >= minimum if inclusive else v > minimum):
        raise ValueError(f"{name} = {v!r} [{unit}]: expected a value {'>=' if inclusive else '>'} {minimum:g} {unit}")
    return v


def whole_number(value, name: str, minimum: int) -> int:
    """``value`` as an int >= ``minimum``: a TypeError for a non-integer (``12.5``, ``"3"``, a bool), a
    ValueError below ``minimum``; both name ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(
            f"{name} = {shown(value)}: expected a whole number (int) >= {minimum}, got {type(value).__name__}"
        )
    if value < minimum:
        raise ValueError(f"{name} = {int(value)}: expected a whole number >= {minimum}")
    return int(value)


def positive_numbers(values: Iterable, name: str, unit: str) -> list[float]:
    """``values`` as a non-empty list of positive finite floats; the first bad entry is named ``name[k]``."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise TypeError(
            f"{name} = {shown(values)}: expected a sequence of numbers [{unit}], got {type(values).__name__}"
        )
    out = [real_number(v, f"{name}[{k}]", unit, minimum=0.0) for k, v in enumerate(values)]
    if not out:
        raise ValueError(f"{name} = []: expected at least one value [{unit}]")
    return out


def optional_workers(workers) -> int | None:
    """``workers``: None (every core) or a whole number >= 1."""
    return None if workers is None else whole_number(workers, "workers", 1)


def require_model(model, name: str = "model"):
    """``model`` if it is an :class:`~airspring.model.LFD`; else a TypeError naming ``name`` (a path: read it first)."""
    from ..model import LFD

    hint = (
        "read a configuration file with airspring.load_config(path)"
        if isinstance(model, (str, bytes)) or hasattr(model, "__fspath__")
        else "build one with airspring.LFD(...) or airspring.load_config(path)"
    )
    if type(model).__name__ == "QuarterCar":
        hint = "a quarter car's LFD is its .lfd"
    return require_instance(model, name, LFD, "an LFD (airspring.LFD)", hint)
