r"""Multibody mechanics: a linear vehicle of generalized coordinates carrying struts, on tires that lift off.

A half car, a full car or a rail bogie is described as data (:class:`Multibody`), not as code: ``n``
generalized coordinates :math:`x` (heave, pitch, roll of a body, the wheels' heights, ...) with
generalized masses :math:`m_d`, linear springs and dampers :math:`K`, :math:`C` between them (an
anti-roll bar, a primary suspension), a constant load :math:`Q_0` (gravity), struts whose
compressions are linear in the coordinates, and tire contacts whose deflections follow a road track:

.. math::
    z_s &= z_{eq,s} + G_s\cdot x, \qquad \dot z_s = G_s\cdot v \\
    d_k &= w_k(t) - H_k\cdot x, \qquad w_k(t) = \sigma_k\,u_{j_k}(t - \delta_k) \\
    F_k &= \max\big(0,\ P_k + k_k d_k + c_k \dot d_k\big) \\
    m_d \dot v_d &= Q_{0,d} - (Kx)_d - (Cv)_d + \sum_k H_{kd} F_k - \sum_s G_{sd} F_s

with each strut's LFD force :math:`F_s` (positive pushing back; :math:`-G_s^T F_s` is its generalized
force by virtual work, :math:`\delta W = -F_s\,\delta z_s`), contact :math:`k` on road track
:math:`j_k` delayed by :math:`\delta_k` (a rear wheel meets the road a wheelbase later) with sign
:math:`\sigma_k` (a track driven in opposite phase), preload :math:`P_k` (the static wheel load) and
a force that never pulls (lift-off). :math:`M` is diagonal: coordinates about the centre of gravity
on principal axes. Three quadratures close the energy balance: the work of the road
:math:`W_{road} = \int\sum_k F_k\dot w_k\,dt`, the work done on the tires
:math:`W_{tire} = \int\sum_k F_k\dot d_k\,dt` and the work of the dampers
:math:`W_{damp} = \int v^T C v\,dt`, so that

.. math:: W_{road} = \Delta\big(\tfrac12 v^T M v + \tfrac12 x^T K x - Q_0\cdot x\big) + \sum_s (W_{gas,s} + W_{el,s})
          + W_{tire} + W_{damp}

exactly. A valve controller (:mod:`airspring.physics.control`) at strut :math:`s` measures the velocities
of the two points the strut joins, :math:`v_{b,s} = B_s\cdot v` (the body's) and :math:`v_{w,s} = W_s\cdot v`
(the wheel's), upward positive (:func:`velocities`); a :class:`Multibody` without :math:`B` and :math:`W`
measures none and refuses a controller. Only the compiled kernels are fixed; any vehicle of this form is a :class:`Multibody` built
in Python (docs/kinds.md).

References
----------
docs/model.md, section 11 "The vehicle"; Mitschke & Wallentowitz, *Dynamik der Kraftfahrzeuge*, ch. on the
full-vehicle vertical dynamics model.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..._jit import compiled
from .._slots import (
    MB_CONTACT_DAMPING,
    MB_CONTACT_KINEMATICS,
    MB_CONTACT_STIFFNESS,
    MB_CONTACTS,
    MB_DAMPING,
    MB_DELAY,
    MB_DOFS,
    MB_LOAD,
    MB_MASS,
    MB_PRELOAD,
    MB_SIGN,
    MB_STATIC_COMPRESSION,
    MB_STIFFNESS,
    MB_STRUT_BODY,
    MB_STRUT_KINEMATICS,
    MB_STRUT_WHEEL,
    MB_TRACK,
    MB_SIZE,
    SO_FORCE,
    SYS_MECH_INTS,
    SYS_STRUTS,
)
from ..blocks import MULTIBODY as _RECORD
from ..header import mechanics_offsets, strut_output, track_excitation, track_excitation_acceleration

__all__ = [
    "NAME",
    "CODE",
    "STATES",
    "FLOATS",
    "DEFAULTS",
    "QUADRATURES",
    "OUTPUTS",
    "STRUTS",
    "Multibody",
    "validate",
    "build",
    "contact_force",
    "output_count",
    "measures_velocities",
    "velocities",
]

NAME = "multibody"
CODE = 3
#: the states, floats, outputs and struts follow from the :class:`Multibody` given (:func:`build`)
STATES = ()
FLOATS = ("system",)
DEFAULTS = {}
QUADRATURES = ("w_road", "w_tire", "w_damping")
W_ROAD, W_TIRE, W_DAMPING = range(len(QUADRATURES))
OUTPUTS = ()
STRUTS = 0


@dataclass(frozen=True)
class Multibody:
    """A linear multibody mechanics (module docstring), SI; arrays as described there.

    Parameters
    ----------
    dofs : tuple of str
        Names of the generalized coordinates (the states are ``<dof>`` and ``<dof>_velocity``).
    mass : array (n,)
        Generalized masses [kg] or inertias [kg m^2].
    struts : array (n_struts, n)
        Strut kinematics :math:`G`: compression :math:`z_s = z_{eq,s} + G_s\\cdot x` [m].
    contacts : array (n_contacts, n)
        Contact kinematics :math:`H`: deflection :math:`d_k = w_k(t) - H_k\\cdot x` [m].
    preload, contact_stiffness, contact_damping : array (n_contacts,)
        [N], [N/m], [N s/m].
    stiffness, damping : array (n, n), optional
        :math:`K` [N/m, N m/rad, ...], :math:`C` (default zero).
    load : array (n,), optional
        Constant generalized force :math:`Q_0` (gravity) [N or N m] (default zero).
    static_compression : array (n_struts,), optional
        :math:`z_{eq,s}` [m] (default zero: levelled struts).
    track, delay, sign : array (n_contacts,), optional
        Road track index of each contact (default 0), its delay [s] (default 0) and sign (default +1).
    lengths : array (n,), optional
        Length [m] that turns a coordinate into a displacement for its state scale (1 for a
        translation, e.g. the half wheelbase for a pitch angle).
    contact_names, strut_names : tuple of str, optional
        Names in the outputs (default ``contact<k>``, ``strut<s>``).
    strut_body, strut_wheel : array (n_struts, n), optional
        :math:`B`, :math:`W`: the velocities [m/s] of the body point and of the wheel point each strut joins,
        :math:`v_{b,s} = B_s\\cdot v`, :math:`v_{w,s} = W_s\\cdot v`, upward positive (what a valve controller
        measures; both or neither; default none: no controller).
    """

    dofs: tuple
    mass: np.ndarray
    struts: np.ndarray
    contacts: np.ndarray
    preload: np.ndarray
    contact_stiffness: np.ndarray
    contact_damping: np.ndarray = None
    stiffness: np.ndarray = None
    damping: np.ndarray = None
    load: np.ndarray = None
    static_compression: np.ndarray = None
    track: np.ndarray = None
    delay: np.ndarray = None
    sign: np.ndarray = None
    lengths: np.ndarray = None
    contact_names: tuple = None
    strut_names: tuple = field(default=None)
    strut_body: np.ndarray = None
    strut_wheel: np.ndarray = None

    def __post_init__(self):
        n = len(self.dofs)
        G = np.atleast_2d(np.asarray(self.struts, float))
        H = np.atleast_2d(np.asarray(self.contacts, float))
        ns, nc = G.shape[0], H.shape[0]
        defaults = {
            "contact_damping": np.zeros(nc),
            "stiffness": np.zeros((n, n)),
            "damping": np.zeros((n, n)),
            "load": np.zeros(n),
            "static_compression": np.zeros(ns),
            "track": np.zeros(nc, int),
            "delay": np.zeros(nc),
            "sign": np.ones(nc),
            "lengths": np.ones(n),
        }
        for key, value in defaults.items():
            given = getattr(self, key)
            object.__setattr__(
                self, key, np.asarray(value if given is None else given, int if key == "track" else float)
            )
        object.__setattr__(self, "dofs", tuple(self.dofs))
        object.__setattr__(self, "struts", G)
        object.__setattr__(self, "contacts", H)
        for key in ("mass", "preload", "contact_stiffness"):
            object.__setattr__(self, key, np.asarray(getattr(self, key), float))
        for key in ("strut_body", "strut_wheel"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, np.atleast_2d(np.asarray(getattr(self, key), float)))
        if self.contact_names is None:
            object.__setattr__(self, "contact_names", tuple(f"contact{k}" for k in range(nc)))
        if self.strut_names is None:
            object.__setattr__(self, "strut_names", tuple(f"strut{s}" for s in range(ns)))
        validate({"system": self})

    @property
    def n(self) -> int:
        return len(self.dofs)

    def states(self) -> tuple:
        return tuple((d, "position") for d in self.dofs) + tuple((f"{d}_velocity", "velocity") for d in self.dofs)

    def outputs(self) -> tuple:
        out = [name for d in self.dofs for name in (d, f"{d}_velocity", f"{d}_accel")]
        for c in self.contact_names:
            out += [f"road.{c}", f"tire_force.{c}", f"tire_contact.{c}"]
        return tuple(out)


def validate(params: dict) -> None:
    """Shapes and signs of a :class:`Multibody` (ValueError naming the field)."""
    mb = params["system"]
    n, ns, nc = mb.n, mb.struts.shape[0], mb.contacts.shape[0]
    shapes = {
        "mass": (n,),
        "struts": (ns, n),
        "contacts": (nc, n),
        "preload": (nc,),
        "contact_stiffness": (nc,),
        "contact_damping": (nc,),
        "stiffness": (n, n),
        "damping": (n, n),
        "load": (n,),
        "static_compression": (ns,),
        "track": (nc,),
        "delay": (nc,),
        "sign": (nc,),
        "lengths": (n,),
    }
    for key, shape in shapes.items():
        if np.shape(getattr(mb, key)) != shape:
            raise ValueError(f"multibody {key}: shape {np.shape(getattr(mb, key))}, expected {shape}")
    for key in ("mass", "lengths"):
        if not np.all(np.asarray(getattr(mb, key)) > 0):
            raise ValueError(f"multibody {key} = {getattr(mb, key)}: expected positive values")
    for key in ("contact_stiffness", "contact_damping", "delay"):
        if not np.all(np.asarray(getattr(mb, key)) >= 0):
            raise ValueError(f"multibody {key} = {getattr(mb, key)}: expected values >= 0")
    if not np.all(np.isin(mb.sign, (-1.0, 1.0))):
        raise ValueError(f"multibody sign = {mb.sign}: expected +1 or -1 per contact")
    if ns < 1:
        raise ValueError("multibody struts: expected at least one strut")
    if (mb.strut_body is None) != (mb.strut_wheel is None):
        raise ValueError("multibody strut_body, strut_wheel: expected both (the measured velocities) or neither")
    for key in ("strut_body", "strut_wheel"):
        value = getattr(mb, key)
        if value is not None and (np.shape(value) != (ns, n) or not np.all(np.isfinite(value))):
            raise ValueError(f"multibody {key}: shape {np.shape(value)}, expected finite values of shape {(ns, n)}")


def build(spec, system: Multibody):
    """The :class:`~airspring.numerics.mechanics.MechanicsBlock` of a :class:`Multibody`: its named states,
    outputs, struts, and its float and integer blocks (:data:`~airspring.numerics.blocks.MULTIBODY`)."""
    from . import MechanicsBlock

    validate({"system": system})
    arrays = {
        MB_MASS: system.mass,
        MB_LOAD: system.load,
        MB_STIFFNESS: system.stiffness,
        MB_DAMPING: system.damping,
        MB_STRUT_KINEMATICS: system.struts,
        MB_STATIC_COMPRESSION: system.static_compression,
        MB_CONTACT_KINEMATICS: system.contacts,
        MB_PRELOAD: system.preload,
        MB_CONTACT_STIFFNESS: system.contact_stiffness,
        MB_CONTACT_DAMPING: system.contact_damping,
        MB_DELAY: system.delay,
        MB_SIGN: system.sign,
    }
    ints = np.zeros(MB_SIZE + len(system.track), np.int64)
    ints[MB_DOFS], ints[MB_CONTACTS] = system.n, system.contacts.shape[0]
    floats, pos = [], 0
    for slot, values in arrays.items():
        ints[slot] = pos
        values = np.asarray(values, float).ravel()
        floats.append(values)
        pos += len(values)
    for slot, values in ((MB_STRUT_BODY, system.strut_body), (MB_STRUT_WHEEL, system.strut_wheel)):
        ints[slot] = -1 if values is None else pos
        if values is not None:
            floats.append(np.asarray(values, float).ravel())
            pos += values.size
    ints[MB_TRACK] = MB_SIZE  # relative to the integer block
    ints[MB_SIZE:] = system.track
    assert _RECORD.size == MB_SIZE
    scales = np.concatenate([1.0 / system.lengths, 1.0 / system.lengths])
    return MechanicsBlock(
        spec,
        system.states(),
        QUADRATURES,
        system.outputs(),
        system.struts.shape[0],
        np.concatenate(floats),
        ints,
        scales,
    )


def measures_velocities(block) -> bool:
    """Whether the multibody of ``block`` (its :class:`~airspring.numerics.mechanics.MechanicsBlock`) measures the
    body's and the wheel's velocities at its struts (:class:`Multibody` ``strut_body`` and ``strut_wheel``)."""
    return int(block.ints[MB_STRUT_BODY]) >= 0


def output_count(ip) -> int:
    """Output columns of the multibody: position, velocity and acceleration per coordinate, road, force and
    contact per tire contact."""
    ii = int(ip[SYS_MECH_INTS])
    return 3 * int(ip[ii + MB_DOFS]) + 3 * int(ip[ii + MB_CONTACTS])


@compiled(inline="always")
def _sizes(ip):
    _, _, _, ii = mechanics_offsets(ip)
    return ip[ii + MB_DOFS], ip[ii + MB_CONTACTS]


@compiled(inline="always")
def _at(ip, slot):
    """f index of the array ``slot`` (an MB_ offset relative to the float block)."""
    _, _, fo, ii = mechanics_offsets(ip)
    return fo + ip[ii + slot]


@compiled
def contact_force(k, t, y, f, ip):
    r"""Contact ``k``'s force [N] :math:`F_k = \max(0, P_k + k_k d_k + c_k\dot d_k)`, its road input
    :math:`w_k` [m] and rate [m/s], and its deflection rate :math:`\dot d_k` [m/s]."""
    im, _, _, ii = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    sign = f[_at(ip, MB_SIGN) + k]
    u, udot = track_excitation(ip[ii + ip[ii + MB_TRACK] + k], t - f[_at(ip, MB_DELAY) + k], f, ip)
    w, wdot = sign * u, sign * udot
    oh = _at(ip, MB_CONTACT_KINEMATICS) + k * n
    d = w
    ddot = wdot
    for j in range(n):
        d -= f[oh + j] * y[im + j]
        ddot -= f[oh + j] * y[im + n + j]
    ft = (
        f[_at(ip, MB_PRELOAD) + k]
        + f[_at(ip, MB_CONTACT_STIFFNESS) + k] * d
        + f[_at(ip, MB_CONTACT_DAMPING) + k] * ddot
    )
    return (ft if ft > 0.0 else 0.0), w, wdot, ddot


@compiled
def compression(s, t, y, f, ip):
    """:math:`z_s = z_{eq,s} + G_s\\cdot x`, :math:`\\dot z_s = G_s\\cdot v`."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    og = _at(ip, MB_STRUT_KINEMATICS) + s * n
    z = f[_at(ip, MB_STATIC_COMPRESSION) + s]
    zdot = 0.0
    for j in range(n):
        z += f[og + j] * y[im + j]
        zdot += f[og + j] * y[im + n + j]
    return z, zdot


@compiled
def _generalized_forces(t, y, f, ip, out, k0):
    """:math:`Q_0 - Kx - Cv + H^T F` into ``out[k0:k0+n]`` (stride 1); returns the quadrature rates."""
    im, _, _, _ = mechanics_offsets(ip)
    n, nc = _sizes(ip)
    oq, ok, oc = _at(ip, MB_LOAD), _at(ip, MB_STIFFNESS), _at(ip, MB_DAMPING)
    wdamp = 0.0
    for d in range(n):
        q = f[oq + d]
        for j in range(n):
            q -= f[ok + d * n + j] * y[im + j] + f[oc + d * n + j] * y[im + n + j]
            wdamp += y[im + n + d] * f[oc + d * n + j] * y[im + n + j]
        out[k0 + d] = q
    wroad = 0.0
    wtire = 0.0
    oh = _at(ip, MB_CONTACT_KINEMATICS)
    for k in range(nc):
        ft, _, wdot, ddot = contact_force(k, t, y, f, ip)
        for d in range(n):
            out[k0 + d] += f[oh + k * n + d] * ft
        wroad += ft * wdot
        wtire += ft * ddot
    return wroad, wtire, wdamp


@compiled
def rhs(t, y, f, ip, dydt):
    """Kinematics, the generalized forces without the struts' (springs, dampers, load, tires), and the quadratures."""
    im, iq, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    for d in range(n):
        dydt[im + d] = y[im + n + d]
    wroad, wtire, wdamp = _generalized_forces(t, y, f, ip, dydt, im + n)
    dydt[iq + W_ROAD] = wroad
    dydt[iq + W_TIRE] = wtire
    dydt[iq + W_DAMPING] = wdamp


@compiled
def add_force(s, force, f, ip, dydt):
    """Strut ``s``'s force enters as :math:`-G_s F_s`."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    og = _at(ip, MB_STRUT_KINEMATICS) + s * n
    for d in range(n):
        dydt[im + n + d] -= f[og + d] * force


@compiled
def finish(t, y, f, ip, dydt):
    """:math:`\\dot v_d = Q_d/m_d`."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    om = _at(ip, MB_MASS)
    for d in range(n):
        dydt[im + n + d] = dydt[im + n + d] / f[om + d]


@compiled
def force_partial(s, c, dF, f, ip, jac):
    r"""Adds :math:`\partial\dot v_d/\partial y_c = -G_{sd}\,(\partial F_s/\partial y_c)/m_d`."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    og, om = _at(ip, MB_STRUT_KINEMATICS) + s * n, _at(ip, MB_MASS)
    for d in range(n):
        jac[im + n + d, c] -= f[og + d] * dF / f[om + d]


@compiled
def force_rate(s, dFdt, f, ip, fx):
    """Adds strut ``s``'s explicit force rate into the velocities' rows."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    og, om = _at(ip, MB_STRUT_KINEMATICS) + s * n, _at(ip, MB_MASS)
    for d in range(n):
        fx[im + n + d] -= f[og + d] * dFdt / f[om + d]


@compiled
def signs(t, y, f, ip, sgn):
    """Forward perturbations (the analytic Jacobian is used; the differenced one is a test reference)."""
    return 1.0


@compiled
def output(t, y, f, ip, row, k):
    """Per coordinate its position, velocity and acceleration; per contact road input, force and contact."""
    im, _, _, _ = mechanics_offsets(ip)
    n, nc = _sizes(ip)
    oq, ok, oc = _at(ip, MB_LOAD), _at(ip, MB_STIFFNESS), _at(ip, MB_DAMPING)
    og, om, oh = _at(ip, MB_STRUT_KINEMATICS), _at(ip, MB_MASS), _at(ip, MB_CONTACT_KINEMATICS)
    for d in range(n):
        q = f[oq + d]
        for j in range(n):
            q -= f[ok + d * n + j] * y[im + j] + f[oc + d * n + j] * y[im + n + j]
        for c in range(nc):
            ft, _, _, _ = contact_force(c, t, y, f, ip)
            q += f[oh + c * n + d] * ft
        for s in range(ip[SYS_STRUTS]):
            q -= f[og + s * n + d] * row[strut_output(ip, s, SO_FORCE)]
        row[k + 3 * d] = y[im + d]
        row[k + 3 * d + 1] = y[im + n + d]
        row[k + 3 * d + 2] = q / f[om + d]
    for c in range(nc):
        ft, w, _, _ = contact_force(c, t, y, f, ip)
        j = k + 3 * n + 3 * c
        row[j] = w
        row[j + 1] = ft
        row[j + 2] = 1.0 if ft > 0.0 else 0.0


@compiled
def compression_gradient(s, k, t, y, f, ip):
    """:math:`(\\partial z_s/\\partial y_k, \\partial\\dot z_s/\\partial y_k)`: :math:`(G_{sk}, 0)` for a position,
    :math:`(0, G_{s,k-n})` for a velocity."""
    n, _ = _sizes(ip)
    og = _at(ip, MB_STRUT_KINEMATICS) + s * n
    if k < n:
        return f[og + k], 0.0
    return 0.0, f[og + k - n]


@compiled
def compression_rate(s, t, y, f, ip):
    """:math:`(0, 0)`: the road enters through the tires."""
    return 0.0, 0.0


@compiled
def own_jacobian(t, y, f, ip, jac):
    r"""Adds the partials not through the struts' forces: kinematics, :math:`K`, :math:`C`, the tires in contact,
    and the quadratures (:math:`\dot W_{road} = \sum F_k\dot w_k`, :math:`\dot W_{tire} = \sum F_k\dot d_k`,
    :math:`\dot W_{damp} = v^TCv`)."""
    im, iq, _, _ = mechanics_offsets(ip)
    n, nc = _sizes(ip)
    ok, oc, om, oh = _at(ip, MB_STIFFNESS), _at(ip, MB_DAMPING), _at(ip, MB_MASS), _at(ip, MB_CONTACT_KINEMATICS)
    okt, oct_ = _at(ip, MB_CONTACT_STIFFNESS), _at(ip, MB_CONTACT_DAMPING)
    for d in range(n):
        jac[im + d, im + n + d] += 1.0
        for j in range(n):
            jac[im + n + d, im + j] -= f[ok + d * n + j] / f[om + d]
            jac[im + n + d, im + n + j] -= f[oc + d * n + j] / f[om + d]
            jac[iq + W_DAMPING, im + n + j] += (f[oc + d * n + j] + f[oc + j * n + d]) * y[im + n + d]
    for k in range(nc):
        ft, _, wdot, ddot = contact_force(k, t, y, f, ip)
        for j in range(n):
            jac[iq + W_TIRE, im + n + j] -= ft * f[oh + k * n + j]  # W_tire' = F_k (w_k' - H_k v)
        if ft <= 0.0:
            continue
        kt, ct = f[okt + k], f[oct_ + k]
        for j in range(n):
            fx_, fv = -kt * f[oh + k * n + j], -ct * f[oh + k * n + j]  # dF_k/dx_j, dF_k/dv_j
            for d in range(n):
                hk = f[oh + k * n + d] / f[om + d]
                jac[im + n + d, im + j] += hk * fx_
                jac[im + n + d, im + n + j] += hk * fv
            jac[iq + W_ROAD, im + j] += fx_ * wdot
            jac[iq + W_ROAD, im + n + j] += fv * wdot
            jac[iq + W_TIRE, im + j] += fx_ * ddot
            jac[iq + W_TIRE, im + n + j] += fv * ddot


@compiled
def own_time_partial(t, y, f, ip, fx):
    r"""Adds the tires' explicit time rates: :math:`\dot F_k = k_k\dot w_k + c_k\ddot w_k` in contact, entering the
    velocities' rows, :math:`\dot W_{road}` and :math:`\dot W_{tire}`."""
    im, iq, _, ii = mechanics_offsets(ip)
    n, nc = _sizes(ip)
    om, oh = _at(ip, MB_MASS), _at(ip, MB_CONTACT_KINEMATICS)
    for k in range(nc):
        ft, _, wdot, ddot = contact_force(k, t, y, f, ip)
        wacc = f[_at(ip, MB_SIGN) + k] * track_excitation_acceleration(
            ip[ii + ip[ii + MB_TRACK] + k], t - f[_at(ip, MB_DELAY) + k], f, ip
        )
        dft = (
            (f[_at(ip, MB_CONTACT_STIFFNESS) + k] * wdot + f[_at(ip, MB_CONTACT_DAMPING) + k] * wacc)
            if ft > 0.0
            else 0.0
        )
        for d in range(n):
            fx[im + n + d] += f[oh + k * n + d] * dft / f[om + d]
        fx[iq + W_ROAD] += dft * wdot + ft * wacc
        fx[iq + W_TIRE] += dft * ddot + ft * wacc


@compiled
def turning_floor(s, atol, f, ip):
    """:math:`\\sum_d |G_{sd}|` times the absolute tolerance of velocity ``d`` [m/s]: the noise of :math:`\\dot z_s`."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    og = _at(ip, MB_STRUT_KINEMATICS) + s * n
    acc = 0.0
    for d in range(n):
        acc += abs(f[og + d]) * atol[im + n + d]
    return acc


@compiled
def velocities(s, t, y, f, ip):
    """The velocities [m/s] of the body point and of the wheel point strut ``s`` joins, :math:`(B_s\\cdot v,
    W_s\\cdot v)`, upward positive (a valve controller's input; :func:`measures_velocities` says whether given)."""
    im, _, _, _ = mechanics_offsets(ip)
    n, _ = _sizes(ip)
    ob, ow = _at(ip, MB_STRUT_BODY) + s * n, _at(ip, MB_STRUT_WHEEL) + s * n
    vb = 0.0
    vw = 0.0
    for j in range(n):
        vb += f[ob + j] * y[im + n + j]
        vw += f[ow + j] * y[im + n + j]
    return vb, vw
