"""The one numba decorator of the package: cached to disk, NumPy error model (no Python
zero-division checks in the hot loops: a division by zero gives inf/nan, which the integrator's
error control rejects).

Small laws and kernel helpers are marked ``@compiled(inline="always")``: inlined at numba's IR
level into the entry points (``integrate``, ``system_rhs``, ...), so a call passes no arrays
(each array argument of a real call costs reference counting). It halves the cost of the
right-hand side and roughly doubles the cold compile (docs/engine.md)."""
from numba import njit


def compiled(fn=None, **options):
    """``numba.njit(cache=True, error_model="numpy", **options)``; use as ``@compiled`` or ``@compiled(nogil=True)``."""
    opts = {"cache": True, "error_model": "numpy", **options}
    if fn is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(fn)
