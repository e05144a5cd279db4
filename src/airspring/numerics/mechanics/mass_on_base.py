r"""Mass on a moving base: the LFD carries a mass :math:`M` whose base follows the excitation.

States: position :math:`x` [m] and velocity :math:`v` [m/s] of the mass (upward); base
displacement :math:`u(t)` (the excitation); compression :math:`z = u - x` and

.. math:: \dot x = v, \qquad M\dot v = F(z, \dot z) - W

with the LFD force :math:`F` (gas and bellows) and the weight :math:`W` [N].

References
----------
docs/model.md, section 11 "The vehicle".
"""
from __future__ import annotations

from ..._jit import compiled
from ..header import I_IMECH, I_OMF, excitation, excitation_acceleration

__all__ = ["NAME", "CODE", "STATES", "FLOATS", "DEFAULTS", "QUADRATURES", "OUTPUTS", "validate"]

NAME = "mass_on_base"
CODE = 1
#: (name, kind): the kind gives the state's scale (``position``: the length scale, ``velocity``: its 10 Hz rate)
STATES = (("x", "position"), ("v", "velocity"))
FLOATS = ("mass", "weight")
MASS, WEIGHT = range(len(FLOATS))
DEFAULTS = {"weight": 0.0}
QUADRATURES = ()
OUTPUTS = ()


def validate(params: dict) -> None:
    if not params["mass"] > 0:
        raise ValueError(f"mass = {params['mass']} kg: a force-coupled system needs a positive mass")


@compiled(inline="always")
def compression(t, y, f, ip):
    """:math:`z = u - x`, :math:`\\dot z = \\dot u - v`."""
    u, udot = excitation(t, f, ip)
    im = ip[I_IMECH]
    return u - y[im], udot - y[im + 1]


@compiled(inline="always")
def rhs(t, y, z, zdot, force, f, ip, dydt):
    """:math:`\\dot x = v`, :math:`\\dot v = (F - W)/M`."""
    im, fo = ip[I_IMECH], ip[I_OMF]
    dydt[im] = y[im + 1]
    dydt[im + 1] = (force - f[fo + WEIGHT]) / f[fo + MASS]


@compiled(inline="always")
def force_partial(c, dF, f, ip, jac):
    r"""Adds :math:`\partial\dot v/\partial y_c = (\partial F/\partial y_c)/M`."""
    jac[ip[I_IMECH] + 1, c] += dF / f[ip[I_OMF] + MASS]


@compiled(inline="always")
def signs(t, y, f, ip, sgn):
    r"""Perturb :math:`x` by :math:`-\mathrm{sign}(\dot z)` and time by :math:`\mathrm{sign}(\dot u\dot z)` (so z moves on)."""
    _, udot = excitation(t, f, ip)
    _, zdot = compression(t, y, f, ip)
    sgn[ip[I_IMECH]] = -1.0 if zdot >= 0.0 else 1.0
    return 1.0 if udot * zdot >= 0.0 else -1.0


@compiled(inline="always")
def output(t, y, z, zdot, force, f, ip, row, k):
    """No extra outputs (the mass position is ``u - z``)."""
    return


@compiled(inline="always")
def compression_gradient(k, t, y, f, ip):
    """:math:`z = u - x`, :math:`\\dot z = \\dot u - v`: (-1, 0) for the position, (0, -1) for the velocity."""
    if k == 0:
        return -1.0, 0.0
    return 0.0, -1.0


@compiled(inline="always")
def compression_rate(t, y, f, ip):
    """:math:`(\\partial z/\\partial t, \\partial\\dot z/\\partial t) = (\\dot u, \\ddot u)`."""
    _, udot = excitation(t, f, ip)
    return udot, excitation_acceleration(t, f, ip)


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    """Adds :math:`\\partial\\dot x/\\partial v = 1`."""
    im = ip[I_IMECH]
    jac[im, im + 1] += 1.0


@compiled(inline="always")
def own_time_partial(t, y, dFdt, f, ip, fx):
    """Adds the LFD force's rate: :math:`\\partial\\dot v/\\partial t = (\\partial F/\\partial t)/M`."""
    fx[ip[I_IMECH] + 1] += dFdt / f[ip[I_OMF] + MASS]
