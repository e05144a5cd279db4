r"""Quarter car: body mass :math:`M` on the LFD, wheel mass :math:`m` below it, a tire that lifts off.

States (displacements from static equilibrium, upward positive): body :math:`x_b`, :math:`v_b`,
wheel :math:`x_w`, :math:`v_w`. The road height :math:`u(t)` is the excitation. Compression
:math:`z = z_{eq} + x_w - x_b` (:math:`z_{eq}` the static equilibrium compression, 0 for a
levelled LFD), and

.. math::
    M\dot v_b &= F(z, \dot z) - M g \\
    m\dot v_w &= F_t - F(z, \dot z) - m g \\
    F_t &= \max\big(0,\ (M+m)g + k_t(u - x_w) + c_t(\dot u - v_w)\big)

with the LFD force :math:`F` (gas and bellows elements in parallel; :math:`F(z_{eq}) = Mg`) and the
tire force :math:`F_t` that never pulls (lift-off). Two quadratures close the energy balance:
the work of the road on the tire :math:`W_{road} = \int F_t\,\dot u\,dt` and the work done on the
tire :math:`W_{tire} = \int F_t(\dot u - v_w)\,dt`, so that

.. math:: W_{road} = \Delta E_{kin} + \Delta E_{grav} + W_{gas} + W_{el} + W_{tire}

exactly (:math:`E_{grav} = g(M x_b + m x_w)`; :math:`W_{gas}`, :math:`W_{el}` the work on the LFD).

References
----------
docs/model.md, section 11 "The vehicle"; Mitschke & Wallentowitz, *Dynamik der Kraftfahrzeuge*, ch. on the
two-mass vehicle model.
"""

from __future__ import annotations

from ..._jit import compiled
from ...physics.constants import STANDARD_GRAVITY
from ..blocks import STRUT_OUTPUT
from ..header import excitation, excitation_acceleration, mechanics_offsets, strut_output

__all__ = [
    "NAME",
    "CODE",
    "STATES",
    "FLOATS",
    "DEFAULTS",
    "QUADRATURES",
    "OUTPUTS",
    "STRUTS",
    "validate",
    "tire_force",
    "velocities",
]

NAME = "quarter_car"
CODE = 2
STATES = (("body", "position"), ("body_velocity", "velocity"), ("wheel", "position"), ("wheel_velocity", "velocity"))
BODY, BODY_V, WHEEL, WHEEL_V = range(len(STATES))
FLOATS = ("body_mass", "wheel_mass", "tire_stiffness", "tire_damping", "gravity", "static_compression")
BODY_MASS, WHEEL_MASS, TIRE_K, TIRE_C, GRAVITY, Z_EQ = range(len(FLOATS))
DEFAULTS = {"tire_damping": 0.0, "gravity": STANDARD_GRAVITY, "static_compression": 0.0}
QUADRATURES = ("w_road", "w_tire")
W_ROAD, W_TIRE = range(len(QUADRATURES))
#: extra output columns: road u [m], body and wheel displacement [m] and velocity [m/s],
#: body acceleration [m/s^2], tire force [N], tire contact (1 or 0)
OUTPUTS = ("road", "body", "body_velocity", "wheel", "wheel_velocity", "body_accel", "tire_force", "tire_contact")
STRUTS = 1
_FORCE = STRUT_OUTPUT.index("force")


def validate(params: dict) -> None:
    for key in ("body_mass", "wheel_mass", "tire_stiffness", "gravity"):
        if not params[key] > 0:
            raise ValueError(f"{key} = {params[key]}: expected a positive value (SI)")
    if not params["tire_damping"] >= 0:
        raise ValueError(f"tire_damping = {params['tire_damping']} N*s/m: expected >= 0")


@compiled(inline="always")
def tire_force(t, y, f, ip):
    r"""Tire force [N] :math:`F_t = \max(0, (M+m)g + k_t(u - x_w) + c_t(\dot u - v_w))` and the road rate [m/s]."""
    u, udot = excitation(t, f, ip)
    im, _, fo, _ = mechanics_offsets(ip)
    ft = (
        (f[fo + BODY_MASS] + f[fo + WHEEL_MASS]) * f[fo + GRAVITY]
        + f[fo + TIRE_K] * (u - y[im + WHEEL])
        + f[fo + TIRE_C] * (udot - y[im + WHEEL_V])
    )
    return (ft if ft > 0.0 else 0.0), u, udot


@compiled(inline="always")
def compression(s, t, y, f, ip):
    """:math:`z = z_{eq} + x_w - x_b`, :math:`\\dot z = v_w - v_b`."""
    im, _, fo, _ = mechanics_offsets(ip)
    return f[fo + Z_EQ] + y[im + WHEEL] - y[im + BODY], y[im + WHEEL_V] - y[im + BODY_V]


@compiled(inline="always")
def rhs(t, y, f, ip, dydt):
    """Kinematics, the forces on body and wheel without the LFD's (the tire's), and the rates of
    :math:`W_{road}`, :math:`W_{tire}`."""
    im, iq, _, _ = mechanics_offsets(ip)
    ft, _, udot = tire_force(t, y, f, ip)
    dydt[im + BODY] = y[im + BODY_V]
    dydt[im + BODY_V] = 0.0
    dydt[im + WHEEL] = y[im + WHEEL_V]
    dydt[im + WHEEL_V] = ft
    dydt[iq + W_ROAD] = ft * udot
    dydt[iq + W_TIRE] = ft * (udot - y[im + WHEEL_V])


@compiled(inline="always")
def add_force(s, force, f, ip, dydt):
    """The LFD force pushes the body up and the wheel down."""
    im, _, _, _ = mechanics_offsets(ip)
    dydt[im + BODY_V] += force
    dydt[im + WHEEL_V] -= force


@compiled(inline="always")
def finish(t, y, f, ip, dydt):
    """:math:`\\dot v_b = F/M - g`, :math:`\\dot v_w = (F_t - F)/m - g`."""
    im, _, fo, _ = mechanics_offsets(ip)
    g = f[fo + GRAVITY]
    dydt[im + BODY_V] = dydt[im + BODY_V] / f[fo + BODY_MASS] - g
    dydt[im + WHEEL_V] = dydt[im + WHEEL_V] / f[fo + WHEEL_MASS] - g


@compiled(inline="always")
def force_partial(s, c, dF, f, ip, jac):
    r"""Adds :math:`\partial\dot v_b/\partial y_c = F_c/M` and :math:`\partial\dot v_w/\partial y_c = -F_c/m`."""
    im, _, fo, _ = mechanics_offsets(ip)
    jac[im + BODY_V, c] += dF / f[fo + BODY_MASS]
    jac[im + WHEEL_V, c] -= dF / f[fo + WHEEL_MASS]


@compiled(inline="always")
def force_rate(s, dFdt, f, ip, fx):
    """Adds the LFD force's explicit time rate into the body's and the wheel's rows."""
    im, _, fo, _ = mechanics_offsets(ip)
    fx[im + BODY_V] += dFdt / f[fo + BODY_MASS]
    fx[im + WHEEL_V] -= dFdt / f[fo + WHEEL_MASS]


@compiled(inline="always")
def signs(t, y, f, ip, sgn):
    r"""Perturb the wheel by :math:`\mathrm{sign}(\dot z)` and the body against it, so that z moves on."""
    _, zdot = compression(0, t, y, f, ip)
    s = 1.0 if zdot >= 0.0 else -1.0
    im, _, _, _ = mechanics_offsets(ip)
    sgn[im + BODY] = -s
    sgn[im + WHEEL] = s
    return 1.0


@compiled(inline="always")
def output(t, y, f, ip, row, k):
    """Road, body, wheel, body acceleration, tire force and contact into ``row[k:]``."""
    im, _, fo, _ = mechanics_offsets(ip)
    ft, u, _ = tire_force(t, y, f, ip)
    row[k] = u
    row[k + 1] = y[im + BODY]
    row[k + 2] = y[im + BODY_V]
    row[k + 3] = y[im + WHEEL]
    row[k + 4] = y[im + WHEEL_V]
    row[k + 5] = row[strut_output(ip, 0, _FORCE)] / f[fo + BODY_MASS] - f[fo + GRAVITY]
    row[k + 6] = ft
    row[k + 7] = 1.0 if ft > 0.0 else 0.0


@compiled(inline="always")
def compression_gradient(s, k, t, y, f, ip):
    r""":math:`(\partial z/\partial y_k, \partial\dot z/\partial y_k)` of state ``k`` (:math:`x_b, v_b, x_w, v_w`).

    :math:`z = z_{eq} + x_w - x_b`, :math:`\dot z = v_w - v_b`: the LFD sees the states only through these.
    """
    if k == BODY:
        return -1.0, 0.0
    if k == BODY_V:
        return 0.0, -1.0
    if k == WHEEL:
        return 1.0, 0.0
    return 0.0, 1.0


@compiled(inline="always")
def compression_rate(s, t, y, f, ip):
    r""":math:`(\partial z/\partial t, \partial\dot z/\partial t) = (0, 0)`: the road enters through the tire."""
    return 0.0, 0.0


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    r"""Adds the partials not through the LFD force: the kinematics and the tire.

    :math:`\dot x_b = v_b`, :math:`\dot x_w = v_w`, and in contact :math:`\partial F_t/\partial x_w = -k_t`,
    :math:`\partial F_t/\partial v_w = -c_t`, entering :math:`\dot v_w = (F_t - F)/m - g`,
    :math:`\dot W_{road} = F_t\dot u` and :math:`\dot W_{tire} = F_t(\dot u - v_w)`.
    """
    im, iq, fo, _ = mechanics_offsets(ip)
    jac[im + BODY, im + BODY_V] += 1.0
    jac[im + WHEEL, im + WHEEL_V] += 1.0
    ft, _, udot = tire_force(t, y, f, ip)
    slip = udot - y[im + WHEEL_V]
    jac[iq + W_TIRE, im + WHEEL_V] -= ft  # W_tire' = F_t (udot - v_w)
    if ft > 0.0:
        kt, ct, m = f[fo + TIRE_K], f[fo + TIRE_C], f[fo + WHEEL_MASS]
        jac[im + WHEEL_V, im + WHEEL] -= kt / m
        jac[iq + W_ROAD, im + WHEEL] -= kt * udot
        jac[iq + W_TIRE, im + WHEEL] -= kt * slip
        jac[im + WHEEL_V, im + WHEEL_V] -= ct / m
        jac[iq + W_ROAD, im + WHEEL_V] -= ct * udot
        jac[iq + W_TIRE, im + WHEEL_V] -= ct * slip


@compiled(inline="always")
def own_time_partial(t, y, f, ip, fx):
    r"""Adds to :math:`\partial f/\partial t` the tire's: the road enters through it.

    :math:`\dot F_t = k_t\dot u + c_t\ddot u` in contact (0 lifted off), entering
    :math:`\dot v_w`, :math:`\dot W_{road} = F_t\dot u` and :math:`\dot W_{tire} = F_t(\dot u - v_w)`.
    """
    im, iq, fo, _ = mechanics_offsets(ip)
    ft, _, udot = tire_force(t, y, f, ip)
    uacc = excitation_acceleration(t, f, ip)
    dft = (f[fo + TIRE_K] * udot + f[fo + TIRE_C] * uacc) if ft > 0.0 else 0.0
    fx[im + WHEEL_V] += dft / f[fo + WHEEL_MASS]
    fx[iq + W_ROAD] += dft * udot + ft * uacc
    fx[iq + W_TIRE] += dft * (udot - y[im + WHEEL_V]) + ft * uacc


@compiled(inline="always")
def velocities(s, t, y, f, ip):
    """The body's and the wheel's velocities :math:`(v_b, v_w)` [m/s], upward positive (a valve controller's input)."""
    im, _, _, _ = mechanics_offsets(ip)
    return y[im + BODY_V], y[im + WHEEL_V]
