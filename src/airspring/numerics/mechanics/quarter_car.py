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
from ..header import I_IMECH, I_IMQ, I_OMF, excitation, excitation_acceleration

__all__ = ["NAME", "CODE", "STATES", "FLOATS", "DEFAULTS", "QUADRATURES", "OUTPUTS", "validate",
           "tire_force"]

NAME = "quarter_car"
CODE = 2
STATES = (("body", "position"), ("body_velocity", "velocity"), ("wheel", "position"), ("wheel_velocity", "velocity"))
FLOATS = ("body_mass", "wheel_mass", "tire_stiffness", "tire_damping", "gravity", "static_compression")
BODY_MASS, WHEEL_MASS, TIRE_K, TIRE_C, GRAVITY, Z_EQ = range(len(FLOATS))
DEFAULTS = {"tire_damping": 0.0, "gravity": 9.80665, "static_compression": 0.0}
QUADRATURES = ("w_road", "w_tire")
#: extra output columns: road u [m], body and wheel displacement [m] and velocity [m/s],
#: body acceleration [m/s^2], tire force [N], tire contact (1 or 0)
OUTPUTS = ("road", "body", "body_velocity", "wheel", "wheel_velocity", "body_accel", "tire_force", "tire_contact")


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
    im, fo = ip[I_IMECH], ip[I_OMF]
    ft = ((f[fo + BODY_MASS] + f[fo + WHEEL_MASS]) * f[fo + GRAVITY] + f[fo + TIRE_K] * (u - y[im + 2])
          + f[fo + TIRE_C] * (udot - y[im + 3]))
    return (ft if ft > 0.0 else 0.0), u, udot


@compiled(inline="always")
def compression(t, y, f, ip):
    """:math:`z = z_{eq} + x_w - x_b`, :math:`\\dot z = v_w - v_b`."""
    im = ip[I_IMECH]
    return f[ip[I_OMF] + Z_EQ] + y[im + 2] - y[im], y[im + 3] - y[im + 1]


@compiled(inline="always")
def rhs(t, y, z, zdot, force, f, ip, dydt):
    """Body and wheel accelerations, and the rates of :math:`W_{road}`, :math:`W_{tire}`."""
    im, fo = ip[I_IMECH], ip[I_OMF]
    g = f[fo + GRAVITY]
    ft, _, udot = tire_force(t, y, f, ip)
    dydt[im] = y[im + 1]
    dydt[im + 1] = force / f[fo + BODY_MASS] - g
    dydt[im + 2] = y[im + 3]
    dydt[im + 3] = (ft - force) / f[fo + WHEEL_MASS] - g
    iq = ip[I_IMQ]
    dydt[iq] = ft * udot
    dydt[iq + 1] = ft * (udot - y[im + 3])


@compiled(inline="always")
def force_partial(c, dF, f, ip, jac):
    r"""Adds :math:`\partial\dot v_b/\partial y_c = F_c/M` and :math:`\partial\dot v_w/\partial y_c = -F_c/m`."""
    im, fo = ip[I_IMECH], ip[I_OMF]
    jac[im + 1, c] += dF / f[fo + BODY_MASS]
    jac[im + 3, c] -= dF / f[fo + WHEEL_MASS]


@compiled(inline="always")
def signs(t, y, f, ip, sgn):
    r"""Perturb the wheel by :math:`\mathrm{sign}(\dot z)` and the body against it, so that z moves on."""
    _, zdot = compression(t, y, f, ip)
    s = 1.0 if zdot >= 0.0 else -1.0
    im = ip[I_IMECH]
    sgn[im] = -s
    sgn[im + 2] = s
    return 1.0


@compiled(inline="always")
def output(t, y, z, zdot, force, f, ip, row, k):
    """Road, body, wheel, body acceleration, tire force and contact into ``row[k:]``."""
    im, fo = ip[I_IMECH], ip[I_OMF]
    ft, u, _ = tire_force(t, y, f, ip)
    row[k] = u
    row[k + 1] = y[im]
    row[k + 2] = y[im + 1]
    row[k + 3] = y[im + 2]
    row[k + 4] = y[im + 3]
    row[k + 5] = force / f[fo + BODY_MASS] - f[fo + GRAVITY]
    row[k + 6] = ft
    row[k + 7] = 1.0 if ft > 0.0 else 0.0


@compiled(inline="always")
def compression_gradient(k, t, y, f, ip):
    r""":math:`(\partial z/\partial y_k, \partial\dot z/\partial y_k)` of state ``k`` (:math:`x_b, v_b, x_w, v_w`).

    :math:`z = z_{eq} + x_w - x_b`, :math:`\dot z = v_w - v_b`: the LFD sees the states only through these.
    """
    if k == 0:
        return -1.0, 0.0
    if k == 1:
        return 0.0, -1.0
    if k == 2:
        return 1.0, 0.0
    return 0.0, 1.0


@compiled(inline="always")
def compression_rate(t, y, f, ip):
    r""":math:`(\partial z/\partial t, \partial\dot z/\partial t) = (0, 0)`: the road enters through the tire."""
    return 0.0, 0.0


@compiled(inline="always")
def own_jacobian(t, y, f, ip, jac):
    r"""Adds the partials not through the LFD force: the kinematics and the tire.

    :math:`\dot x_b = v_b`, :math:`\dot x_w = v_w`, and in contact :math:`\partial F_t/\partial x_w = -k_t`,
    :math:`\partial F_t/\partial v_w = -c_t`, entering :math:`\dot v_w = (F_t - F)/m - g`,
    :math:`\dot W_{road} = F_t\dot u` and :math:`\dot W_{tire} = F_t(\dot u - v_w)`.
    """
    im, fo, iq = ip[I_IMECH], ip[I_OMF], ip[I_IMQ]
    jac[im, im + 1] += 1.0
    jac[im + 2, im + 3] += 1.0
    ft, _, udot = tire_force(t, y, f, ip)
    slip = udot - y[im + 3]
    jac[iq + 1, im + 3] -= ft        # W_tire' = F_t (udot - v_w)
    if ft > 0.0:
        kt, ct, m = f[fo + TIRE_K], f[fo + TIRE_C], f[fo + WHEEL_MASS]
        jac[im + 3, im + 2] -= kt / m
        jac[iq, im + 2] -= kt * udot
        jac[iq + 1, im + 2] -= kt * slip
        jac[im + 3, im + 3] -= ct / m
        jac[iq, im + 3] -= ct * udot
        jac[iq + 1, im + 3] -= ct * slip


@compiled(inline="always")
def own_time_partial(t, y, dFdt, f, ip, fx):
    r"""Adds to :math:`\partial f/\partial t` the LFD force's rate ``dFdt`` (0 here) and the tire's.

    :math:`\dot F_t = k_t\dot u + c_t\ddot u` in contact (0 lifted off), entering
    :math:`\dot v_w`, :math:`\dot W_{road} = F_t\dot u` and :math:`\dot W_{tire} = F_t(\dot u - v_w)`.
    """
    im, fo, iq = ip[I_IMECH], ip[I_OMF], ip[I_IMQ]
    ft, _, udot = tire_force(t, y, f, ip)
    uacc = excitation_acceleration(t, f, ip)
    dft = (f[fo + TIRE_K] * udot + f[fo + TIRE_C] * uacc) if ft > 0.0 else 0.0
    fx[im + 1] += dFdt / f[fo + BODY_MASS]
    fx[im + 3] += (dft - dFdt) / f[fo + WHEEL_MASS]
    fx[iq] += dft * udot + ft * uacc
    fx[iq + 1] += dft * (udot - y[im + 3]) + ft * uacc
