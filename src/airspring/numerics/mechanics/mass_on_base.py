r"""Mass on a moving base: the LFD carries a mass :math:`M` whose base follows the excitation.

States: position :math:`x` [m] and velocity :math:`v` [m/s] of the mass (upward); base
displacement :math:`u(t)` (the excitation); compression :math:`z = u - x` and

.. math:: \dot x = v, \qquad M\dot v = F(z, \dot z) - W

with the LFD force :math:`F` (gas and bellows) and the weight :math:`W` [N]. One strut.

References
----------
docs/model.md, section 11 "The vehicle".
"""

from __future__ import annotations

from ..._jit import compiled
from ..header import excitation, excitation_acceleration, mechanics_offsets

__all__ = ["NAME", "CODE", "STATES", "FLOATS", "DEFAULTS", "QUADRATURES", "OUTPUTS", "STRUTS", "validate"]

NAME = "mass_on_base"
CODE = 1
#: (name, kind): the kind gives the state's scale (``position``: the length scale, ``velocity``: its 10 Hz rate)
STATES = (("x", "position"), ("v", "velocity"))
X, V = range(len(STATES))
FLOATS = ("mass", "weight")
MASS, WEIGHT = range(len(FLOATS))
DEFAULTS = {"weight": 0.0}
QUADRATURES = ()
OUTPUTS = ()
STRUTS = 1


def validate(params: dict) -> None:
    if not params["mass"] > 0:
        raise ValueError(f"mass = {params['mass']} kg: a force-coupled system needs a positive mass")


@compiled(inline="always")
def compression(s, t, y, f, ip):
    """:math:`z = u - x`, :math:`\\dot z = \\dot u - v`."""
    u, udot = excitation(t, f, ip)
    im, _, _, _ = mechanics_offsets(ip)
    return u - y[im + X], udot - y[im + V]


@compiled(inline="always")
def rhs(t, y, f, ip, dydt):
    """:math:`\\dot x = v`; the force on the mass without the LFD's, :math:`-W`, into the velocity's row."""
    im, _, fo, _ = mechanics_offsets(ip)
    dydt[im + X] = y[im + V]
    dydt[im + V] = -f[fo + WEIGHT]


@compiled(inline="always")
def add_force(s, force, f, ip, dydt):
    """The LFD force pushes the mass up."""
    im, _, _, _ = mechanics_offsets(ip)
    dydt[im + V] += force


@compiled(inline="always")
def finish(t, y, f, ip, dydt):
    """:math:`\\dot v = (F - W)/M`."""
    im, _, fo, _ = mechanics_offsets(ip)
    dydt[im + V] = dydt[im + V] / f[fo + MASS]


@compiled(inline="always")
def force_partial(s, c, dF, f, ip, jac):
    r"""Adds :math:`\partial\dot v/\partial y_c = (\partial F/\partial y_c)/M`."""
    im, _, fo, _ = mechanics_offsets(ip)
    jac[im + V, c] += dF / f[fo + MASS]


@compiled(inline="always")
def force_rate(s, dFdt, f, ip, fx):
    """Adds the LFD force's rate: :math:`\\partial\\dot v/\\partial t = (\\partial F/\\partial t)/M`."""
    im, _, fo, _ = mechanics_offsets(ip)
    fx[im + V] += dFdt / f[fo + MASS]


@compiled(inline="always")
def signs(t, y, f, ip, sgn):
    r"""Perturb :math:`x` by :math:`-\mathrm{sign}(\dot z)` and time by :math:`\mathrm{sign}(\dot u\dot z)` (so z moves on)."""
    _, udot = excitation(t, f, ip)
    _, zdot = compression(0, t, y, f, ip)
    im, _, _, _ = mechanics_offsets(ip)
    sgn[im + X] = -1.0 if zdot >= 0.0 else 1.0
    return 1.0 if udot * zdot >= 0.0 else -1.0


@compiled(inline="always")
def output(t, y, f, ip, row, k):
    """No extra outputs (the mass position is ``u - z``)."""
    return


@compiled(inline="always")
def compression_gradient(s, k, t, y, f, ip):
    """:math:`z = u - x`, :math:`\\dot z = \\dot u - v`: (-1, 0) for the position, (0, -1) for the velocity."""
    if k == X:
        return -1.0, 0.0
    return 0.0, -1.0


@compiled(inline="always")
def compression_rate(s, t, y, f, ip):
    """:math:`(\\partial z/\\partial t, \\partial\\dot z/\\partial t) = (\\dot u, \\ddot u)`."""
    _, udot = excitation(t, f, ip)
    return udot, excitation_acceleration(t, f, ip)


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    """Adds :math:`\\partial\\dot x/\\partial v = 1`."""
    im, _, _, _ = mechanics_offsets(ip)
    jac[im + X, im + V] += 1.0
