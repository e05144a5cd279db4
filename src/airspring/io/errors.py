"""The error type of configuration input, the helpers that word its messages, and table checks.

Every problem with a configuration (file, TOML text or Python dict) raises
:class:`ConfigError`, a :class:`ValueError` whose message names where the problem is
(the file and the key path, e.g. ``chamber[1].volume``), the value given and what was
expected::

    lfd.toml: chamber[1].volume = "1.5 bar": expected a volume (like "1.5 L"), got a pressure
"""

from __future__ import annotations

import difflib
import json
import math
import numbers
from typing import Any, Iterable

__all__ = [
    "ConfigError",
    "format_value",
    "toml_inline",
    "did_you_mean",
    "one_of",
    "join_key",
    "check_keys",
    "section",
    "array_of_tables",
    "require_string",
    "pick_kind",
]

_MISSING = object()


class ConfigError(ValueError):
    """Invalid configuration input.

    Parameters
    ----------
    reason : str
        What is wrong and what was expected.
    key : str, optional
        Key path of the offending entry, e.g. ``"chamber[1].volume"`` (0-based indices).
    value : object, optional
        The value given (left out of the message when not passed).
    source : str, optional
        Where the input came from: a file name, or ``"<dict>"``.

    Attributes
    ----------
    reason, key, value, source
        As passed; ``value`` is :data:`None` when none was given.

    Examples
    --------
    >>> import airspring as asp
    >>> e = asp.ConfigError("expected a positive volume", key="chamber[0].volume", value="-1 L", source="my.toml")
    >>> str(e)
    'my.toml: chamber[0].volume = "-1 L": expected a positive volume'
    >>> e.key, e.value
    ('chamber[0].volume', '-1 L')
    """

    def __init__(self, reason: str, *, key: str | None = None, value: Any = _MISSING, source: str | None = None):
        self.reason = reason
        self.key = key
        self.has_value = value is not _MISSING
        self.value = value if self.has_value else None
        self.source = source
        super().__init__(self._compose())

    def _compose(self) -> str:
        parts = []
        if self.source:
            parts.append(str(self.source))
        if self.key:
            parts.append(f"{self.key} = {format_value(self.value)}" if self.has_value else self.key)
        parts.append(self.reason)
        return ": ".join(parts)

    def with_source(self, source: str | None) -> "ConfigError":
        """The same error attributed to ``source`` (kept if it already names one)."""
        if self.source or not source:
            return self
        value = self.value if self.has_value else _MISSING
        err = ConfigError(self.reason, key=self.key, value=value, source=source)
        err.__cause__ = self.__cause__
        return err

    def with_prefix(self, prefix: str) -> "ConfigError":
        """The same error with its key path placed under ``prefix`` (e.g. ``"bellows"``)."""
        key = f"{prefix}.{self.key}" if self.key else prefix
        value = self.value if self.has_value else _MISSING
        return ConfigError(self.reason, key=key, value=value, source=self.source)


def format_value(value: Any, limit: int = 120) -> str:
    """A value as it would be written in TOML (strings in double quotes), cut to ``limit`` characters."""
    text = toml_inline(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def toml_inline(value: Any, strict: bool = False, key=lambda k: str(k)) -> str:
    """A value written as an inline TOML value (strings in double quotes, tables ``{ k = v }``).

    ``strict``: raise TypeError for a value TOML cannot hold (for writing files); otherwise fall
    back to ``str(value)`` (for messages). ``key`` formats table keys. None entries of a table
    are left out.
    """
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(value, dict):
        items = [f"{key(k)} = {toml_inline(v, strict, key)}" for k, v in value.items() if v is not None]
        return "{ " + ", ".join(items) + " }" if items else "{}"
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_inline(v, strict, key) for v in value) + "]"
    if strict:
        raise TypeError(f"cannot write {type(value).__name__} {value!r} as TOML")
    return str(value)


def did_you_mean(word: str, options: Iterable[str]) -> str:
    """``"; did you mean 'xyz'?"`` for the closest of ``options`` to ``word`` (difflib), else ``""``."""
    close = difflib.get_close_matches(str(word), [str(o) for o in options], n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def one_of(options: Iterable[str]) -> str:
    """``"expected one of: a, b, c"``."""
    return "expected one of: " + ", ".join(str(o) for o in options)


# -- checks on parsed TOML tables ------------------------------------------------------------


def join_key(path: str, key: str) -> str:
    """``"chamber[0]" + "volume" -> "chamber[0].volume"``; a top-level key stays as it is."""
    return f"{path}.{key}" if path else key


def check_keys(table: dict, allowed: Iterable[str], path: str) -> None:
    """Raise :class:`ConfigError` for the first key of ``table`` not in ``allowed`` (with a suggestion)."""
    allowed = list(allowed)
    for key in table:
        if key not in allowed:
            what = "key" if path else "section"
            raise ConfigError(
                f"unknown {what}{did_you_mean(key, allowed)} ({one_of(allowed)})",
                key=join_key(path, key),
                value=table[key],
            )


def section(data: dict, key: str) -> dict:
    """``data[key]`` as a table (``{}`` when absent)."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"expected a table [{key}]", key=key, value=value)
    return value


def array_of_tables(data: dict, key: str) -> list:
    """``data[key]`` as an array of tables (``[]`` when absent)."""
    value = data.get(key, [])
    if isinstance(value, dict):
        raise ConfigError(
            f"expected an array of tables [[{key}]], got a single table [{key}] "
            f"(a [{key}] table is a fragment for merge_fragment)",
            key=key,
            value=value,
        )
    if not isinstance(value, (list, tuple)) or not all(isinstance(t, dict) for t in value):
        raise ConfigError(f"expected an array of tables [[{key}]]", key=key, value=value)
    return list(value)


def require_string(table: dict, key: str, path: str) -> str:
    """``table[key]``, which must be a non-empty string."""
    if key not in table:
        raise ConfigError("missing required key; expected a string", key=join_key(path, key))
    if not isinstance(table[key], str) or not table[key]:
        raise ConfigError("expected a non-empty string", key=join_key(path, key), value=table[key])
    return table[key]


def pick_kind(table: dict, path: str, registry: dict, what: str) -> str:
    """``table["kind"]``, which must be a key of ``registry`` (``what`` names the registry in messages)."""
    if "kind" not in table:
        raise ConfigError(f"missing required key; {one_of(registry)}", key=f"{path}.kind")
    kind = table["kind"]
    if not isinstance(kind, str) or kind not in registry:
        raise ConfigError(
            f"unknown {what} kind{did_you_mean(kind, registry)} ({one_of(registry)})", key=f"{path}.kind", value=kind
        )
    return kind
