"""What the registries of kinds (valves, bellows elements) check of a kind before they take it."""

from __future__ import annotations

import dataclasses

__all__ = ["check_kind", "add_kind"]


def add_kind(registry: dict, cls, what: str, replace: bool) -> None:
    """Put ``cls`` into ``registry`` under ``cls.kind``; another class under that name only with ``replace``."""
    held = registry.get(cls.kind)
    if held is not None and held is not cls and not replace:
        raise ValueError(
            f"{what} kind {cls.kind!r} is taken by {held.__module__}.{held.__qualname__}; choose "
            "another name, or pass replace=True to replace it"
        )
    registry[cls.kind] = cls


def check_kind(cls, base, what: str, skip=()) -> None:
    """Raise TypeError unless ``cls`` is a dataclass subclass of ``base`` with a ``kind`` name and a unit
    in ``units`` for every field (but those in ``skip``); ``optional`` may name only fields."""
    if not (isinstance(cls, type) and issubclass(cls, base) and dataclasses.is_dataclass(cls)):
        raise TypeError(f"{cls!r}: a {what} kind is a dataclass subclass of {base.__name__}")
    kind = getattr(cls, "kind", None)
    if not isinstance(kind, str) or not kind:
        raise TypeError(f"{cls.__name__}: a {what} kind needs a class attribute kind (its configuration name)")
    fields = [f.name for f in dataclasses.fields(cls) if f.name not in skip]
    missing = [f for f in fields if f not in cls.units]
    if missing:
        raise TypeError(
            f"{what} kind {kind!r}: no unit for {', '.join(missing)} (units = {cls.units!r}); expected "
            "the SI unit of every field ('' for a plain number)"
        )
    unknown = set(getattr(cls, "optional", None) or ()) - set(fields)
    if unknown:
        raise TypeError(f"{what} kind {kind!r}: optional names unknown fields {sorted(unknown)}")
