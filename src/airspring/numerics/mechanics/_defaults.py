"""Defaults of the optional entry points of a mechanics (:mod:`airspring.numerics.mechanics`).

A mechanics module that does not define one of these gets it in the generated dispatcher. One
without ``compression_gradient`` and ``compression_rate`` has its Jacobian columns and
:math:`\\partial f/\\partial t` differenced (they are never called then).
"""
from ..._jit import compiled

__all__ = ["compression_gradient", "compression_rate", "own_jacobian", "own_time_partial"]


@compiled(inline="always")
def compression_gradient(k, t, y, f, ip):
    """Not given: the mechanics' columns are differenced."""
    return 0.0, 0.0


@compiled(inline="always")
def compression_rate(t, y, f, ip):
    """Not given: :math:`\\partial f/\\partial t` is differenced."""
    return 0.0, 0.0


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    """No partials other than through the LFD force."""
    return None


@compiled(inline="always")
def own_time_partial(t, y, dFdt, f, ip, fx):
    """The LFD force enters no mechanical row (and nothing else depends on time)."""
    return None
