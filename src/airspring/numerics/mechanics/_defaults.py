"""Defaults of the optional entry points of a mechanics (:mod:`airspring.numerics.mechanics`).

A mechanics module that does not define one of these gets it in the generated dispatcher. One
without ``compression_gradient`` and ``compression_rate`` has its Jacobian columns and
:math:`\\partial f/\\partial t` differenced (they are never called then).
"""

from ..._jit import compiled
from ..header import mechanics_offsets

__all__ = [
    "compression_gradient",
    "compression_rate",
    "own_jacobian",
    "own_time_partial",
    "turning_floor",
    "velocities",
]


@compiled(inline="always")
def compression_gradient(s, k, t, y, f, ip):
    """Not given: the mechanics' columns are differenced."""
    return 0.0, 0.0


@compiled(inline="always")
def compression_rate(s, t, y, f, ip):
    """Not given: :math:`\\partial f/\\partial t` is differenced."""
    return 0.0, 0.0


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    """No partials other than through the LFD forces."""
    return None


@compiled(inline="always")
def own_time_partial(t, y, f, ip, fx):
    """Nothing but the LFD forces depends on time."""
    return None


@compiled(inline="always")
def turning_floor(s, atol, f, ip):
    """Magnitude [m/s] below which a sign change of strut ``s``'s compression rate is noise: the absolute
    tolerance of the mechanics' second state (its first velocity)."""
    im, _, _, _ = mechanics_offsets(ip)
    return atol[im + 1]


@compiled(inline="always")
def velocities(s, t, y, f, ip):
    """Not given: no body and wheel velocities (:func:`~airspring.numerics.kernels.pack_system` refuses a
    valve controller on such a mechanics)."""
    return 0.0, 0.0
