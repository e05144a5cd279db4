"""Defaults of the optional entry points of a mechanics (:mod:`airspring.numerics.mechanics`).

A mechanics module that does not define one of these gets it in the generated dispatcher.
"""
from ..._jit import compiled

__all__ = ["complete_jacobian", "time_partial"]


@compiled(inline="always")
def complete_jacobian(t, y, f, ip, jac):
    """Nothing to complete: every column of the mechanics' states is differenced (its ``FD_STATES``)."""
    return None


@compiled(inline="always")
def time_partial(t, y, f, ip, fx):
    """No analytic :math:`\\partial f/\\partial t` (e.g. the compression follows the excitation, so the gas
    depends on t): the integrator differences it."""
    return False
