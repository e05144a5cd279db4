r"""Prescribed mechanics: the excitation is the compression itself, :math:`z = u(t)` (the test rig).

No mechanical states, parameters, quadratures or outputs; one strut. See
:mod:`airspring.numerics.mechanics` for the contract every mechanics module implements.
"""

from __future__ import annotations

from ..._jit import compiled
from ..header import excitation, excitation_acceleration

__all__ = ["NAME", "CODE", "STATES", "FLOATS", "DEFAULTS", "QUADRATURES", "OUTPUTS", "STRUTS", "validate"]

NAME = "prescribed"
CODE = 0
STATES = ()
FLOATS = ()
DEFAULTS = {}
QUADRATURES = ()
OUTPUTS = ()
STRUTS = 1


def validate(params: dict) -> None:
    """Nothing to check."""


@compiled(inline="always")
def compression(s, t, y, f, ip):
    """:math:`z = u(t)`, :math:`\\dot z = \\dot u(t)`."""
    return excitation(t, f, ip)


@compiled(inline="always")
def rhs(t, y, f, ip, dydt):
    """No mechanical states."""
    return


@compiled(inline="always")
def add_force(s, force, f, ip, dydt):
    """The LFD force moves nothing."""
    return


@compiled(inline="always")
def finish(t, y, f, ip, dydt):
    """Nothing to finish."""
    return


@compiled(inline="always")
def force_partial(s, c, dF, f, ip, jac):
    """The LFD force enters no mechanical state."""
    return


@compiled(inline="always")
def force_rate(s, dFdt, f, ip, fx):
    """The LFD force enters no mechanical state."""
    return


@compiled(inline="always")
def signs(t, y, f, ip, sgn):
    """Time advances the compression the way the excitation moves: the Jacobian needs no direction."""
    return 1.0


@compiled(inline="always")
def output(t, y, f, ip, row, k):
    """No extra outputs."""
    return


@compiled(inline="always")
def compression_gradient(s, k, t, y, f, ip):
    """No mechanical states."""
    return 0.0, 0.0


@compiled(inline="always")
def compression_rate(s, t, y, f, ip):
    """:math:`(\\partial z/\\partial t, \\partial\\dot z/\\partial t) = (\\dot u, \\ddot u)`."""
    _, udot = excitation(t, f, ip)
    return udot, excitation_acceleration(t, f, ip)
