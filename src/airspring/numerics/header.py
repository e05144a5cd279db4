r"""The excitation kernels and the system header's named slots, below the kernels and the mechanics.

:func:`~airspring.numerics.kernels.pack` lays a system out in one float array ``f`` and one integer
array ``ip`` (:mod:`airspring.numerics.blocks` declares every slot by name; ``_slots.py`` holds them
as constants). The excitation's fixed floats open ``f`` (:data:`~airspring.numerics.blocks.EXCITATION`);
a sampled excitation's knots and spline coefficients are found at ``ip[SYS_EXCITATION_TIMES]`` and
``ip[SYS_EXCITATION_COEFFICIENTS]``, one spline per track over the same knots (the left and right
tracks of a road).

This module sits below the kernels and the mechanics so that both can import it.
"""

from __future__ import annotations

import math

from .._jit import compiled
from ._slots import (
    EX_AMPLITUDE,
    EX_FREQUENCY,
    EX_OFFSET,
    EX_PHASE,
    SYS_EXCITATION_COEFFICIENTS,
    SYS_EXCITATION_KIND,
    SYS_EXCITATION_KNOTS,
    SYS_EXCITATION_TIMES,
    SYS_MECH_FLOATS,
    SYS_MECH_INTS,
    SYS_MECH_QUADRATURES,
    SYS_MECH_STATES,
    SYS_STRUT_HEADERS,
    ST_OUTPUTS,
    ST_SIZE,
)

__all__ = [
    "HARMONIC",
    "SAMPLED",
    "excitation",
    "excitation_acceleration",
    "track_excitation",
    "track_excitation_acceleration",
    "strut_header",
    "mechanics_offsets",
    "strut_output",
]

HARMONIC, SAMPLED = 0, 1


@compiled(inline="always")
def strut_header(ip, s):
    """Index in ``ip`` of strut ``s``'s header (:data:`~airspring.numerics.blocks.STRUT`)."""
    return ip[SYS_STRUT_HEADERS] + s * ST_SIZE


@compiled(inline="always")
def strut_output(ip, s, slot):
    """Output column of slot ``slot`` (:data:`~airspring.numerics.blocks.STRUT_OUTPUT`) of strut ``s``."""
    return ip[strut_header(ip, s) + ST_OUTPUTS] + slot


@compiled(inline="always")
def mechanics_offsets(ip):
    """The mechanics' spans: (first state in y, first quadrature in y, float block in f, integer block in ip)."""
    return ip[SYS_MECH_STATES], ip[SYS_MECH_QUADRATURES], ip[SYS_MECH_FLOATS], ip[SYS_MECH_INTS]


@compiled(inline="always")
def _segment(t, f, ip):
    """Index of the spline segment holding ``t`` inside a sampled record (bisection over the knots)."""
    n, ot = ip[SYS_EXCITATION_KNOTS], ip[SYS_EXCITATION_TIMES]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if f[ot + mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo


@compiled(inline="always")
def track_excitation(j, t, f, ip):
    """Excitation [m] of track ``j`` and its rate [m/s] at time ``t`` [s]: harmonic (every track the same), or
    that track's sampled cubic spline (held beyond its ends)."""
    if ip[SYS_EXCITATION_KIND] == HARMONIC:
        w = 2.0 * math.pi * f[EX_FREQUENCY]
        ph = w * t + f[EX_PHASE]
        return f[EX_OFFSET] + f[EX_AMPLITUDE] * math.sin(ph), f[EX_AMPLITUDE] * w * math.cos(ph)
    n, ot = ip[SYS_EXCITATION_KNOTS], ip[SYS_EXCITATION_TIMES]
    oc = ip[SYS_EXCITATION_COEFFICIENTS] + 4 * n * j
    if t < f[ot]:
        return f[oc], 0.0
    if t > f[ot + n - 1]:
        k = n - 2
        s = f[ot + n - 1] - f[ot + k]
        c = oc + 4 * k
        return f[c] + s * (f[c + 1] + s * (f[c + 2] + s * f[c + 3])), 0.0
    lo = _segment(t, f, ip)
    s = t - f[ot + lo]
    c = oc + 4 * lo
    return (f[c] + s * (f[c + 1] + s * (f[c + 2] + s * f[c + 3])), f[c + 1] + s * (2.0 * f[c + 2] + 3.0 * s * f[c + 3]))


@compiled(inline="always")
def track_excitation_acceleration(j, t, f, ip):
    """Second time derivative of track ``j``'s excitation [m/s^2] at ``t`` [s] (0 outside a sampled record)."""
    if ip[SYS_EXCITATION_KIND] == HARMONIC:
        w = 2.0 * math.pi * f[EX_FREQUENCY]
        return -f[EX_AMPLITUDE] * w * w * math.sin(w * t + f[EX_PHASE])
    n, ot = ip[SYS_EXCITATION_KNOTS], ip[SYS_EXCITATION_TIMES]
    if t < f[ot] or t > f[ot + n - 1]:
        return 0.0
    lo = _segment(t, f, ip)
    c = ip[SYS_EXCITATION_COEFFICIENTS] + 4 * n * j + 4 * lo
    return 2.0 * f[c + 2] + 6.0 * (t - f[ot + lo]) * f[c + 3]


@compiled(inline="always")
def excitation(t, f, ip):
    """Excitation [m] and its rate [m/s] at time ``t`` [s] (the first track): harmonic, or a sampled cubic spline."""
    return track_excitation(0, t, f, ip)


@compiled(inline="always")
def excitation_acceleration(t, f, ip):
    """Second time derivative of the excitation [m/s^2] at ``t`` [s] (0 outside a sampled record)."""
    return track_excitation_acceleration(0, t, f, ip)
