"""The one numba decorator of the package, and where its compiled code is cached.

:func:`compiled` is ``numba.njit`` cached to disk with the NumPy error model (no Python
zero-division checks in the hot loops: a division by zero gives inf/nan, which the
integrator's error control rejects). Small laws and kernel helpers are marked
``@compiled(inline="always")``: inlined at numba's IR level into the entry points
(``integrate``, ``system_rhs``, ...), so a call passes no arrays (each array argument of a real
call costs reference counting). It halves the cost of the right-hand side and roughly doubles
the cold compile (docs/engine.md).

Cache location. numba keys a cached function on its own source file only: after an edit of
``physics/valves.py`` it would load a stale ``integrate`` that inlined the old valve law. So the
cache lives in a directory named after a hash of every module with compiled code (and the numba
version): ``$XDG_CACHE_HOME/airspring/numba-<hash>`` (``~/.cache`` by default). A user's own
``NUMBA_CACHE_DIR`` is respected; where no cache directory can be written numba's default is kept.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba
from numba import njit

__all__ = ["compiled", "kernels_cached"]

#: package folders (and files) whose modules hold compiled code
_COMPILED_SOURCES = ("physics", "numerics", "identification", "_jit.py")


def _source_hash() -> str:
    root = Path(__file__).resolve().parent
    files = []
    for entry in _COMPILED_SOURCES:
        p = root / entry
        files += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    h = hashlib.sha1(numba.__version__.encode())
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _use_source_keyed_cache() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "airspring"
        target = base / f"numba-{_source_hash()}"
        target.mkdir(parents=True, exist_ok=True)
        (target / ".writable").touch()
    except (OSError, RuntimeError, KeyError):   # no home directory, or nothing writable there
        return
    numba.config.CACHE_DIR = str(target)   # type: ignore[attr-defined]  # set by numba.config at import


_use_source_keyed_cache()


def kernels_cached() -> bool | None:
    """Whether the integrator's compiled code is in the cache (False: the first computation compiles it, a
    minute or two); None where it cannot be told (numba's default cache next to the sources)."""
    where = numba.config.CACHE_DIR   # type: ignore[attr-defined]
    if not where or not Path(where).is_dir():
        return None
    return any(Path(where).rglob("rosenbrock.integrate-*.nbi"))


def compiled(fn=None, kernel: bool = False, **options):
    """``numba.njit(cache=True, error_model="numpy", **options)``; use as ``@compiled`` or
    ``@compiled(inline="always")``.

    ``kernel=True`` compiles a function that allocates no array without NRT reference counting
    (numba's ``_nrt=False``): the arrays it is given are borrowed from its caller. An inlined
    dispatch on the mechanics (an ``if`` chain whose branches use the array arguments) otherwise costs
    reference-count operations that numba cannot prune, ~33 ns a dispatch (docs/engine.md).
    """
    opts = {"cache": True, "error_model": "numpy", **options}
    if kernel:
        opts["_nrt"] = False
    if fn is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(fn)
