r"""The packed-model header shared by every compiled kernel: integer slots, fixed float slots, the excitation.

:func:`~airspring.numerics.kernels.pack` lays the model out in one float array ``f`` and one
integer array ``ip``. The integer header holds sizes and offsets (``I_*``), the float array
starts with the fixed slots (``F_*``) and then the variable blocks. The mechanics
(:mod:`airspring.numerics.mechanics`) find their own float block at ``ip[I_OMF]``, their first
state at ``ip[I_IMECH]`` and their quadratures at ``ip[I_IMQ]``.

This module sits below the kernels and the mechanics so that both can import it.
"""
from __future__ import annotations

import math

from .._jit import compiled

__all__ = ["HARMONIC", "SAMPLED", "HEADER", "F_FIXED", "excitation", "excitation_acceleration"]

HARMONIC, SAMPLED = 0, 1

# integer header: sizes, then offsets into f, then offsets into i, then the mechanics
(I_N, I_M, I_NQ, I_NJ, I_K, I_S, I_XKIND, I_NX,
 I_OV0, I_OAW, I_ODZ, I_ODA, I_ODC, I_OBZ, I_OBA, I_OVP, I_OVST, I_OVSA, I_OJK, I_OJF, I_OMC, I_OMT, I_OXT, I_OXZ,
 I_ODN, I_OBN, I_OVC, I_OVI, I_OVJ, I_OVSN, I_MODE, I_IMECH, I_IQ, I_OMF, I_IMQ, I_NDT, I_ODTV, I_ODTF,
 HEADER) = range(39)
# fixed float slots: gas, ambient, wall heat, bellows springs and dampers, harmonic excitation, valve law
F_KAPPA, F_R, F_PA, F_TA, F_H, F_KLIN, F_CLIN, F_AMP, F_FREQ, F_OFF, F_PHASE, F_PIC, F_FIXED = range(13)


@compiled(inline="always")
def _segment(t, f, ip):
    """Index of the spline segment holding ``t`` inside a sampled record (bisection over the knots)."""
    n, ot = ip[I_NX], ip[I_OXT]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if f[ot + mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo


@compiled(inline="always")
def excitation(t, f, ip):
    """Excitation [m] and its rate [m/s] at time ``t`` [s]: harmonic, or a sampled cubic spline."""
    if ip[I_XKIND] == HARMONIC:
        w = 2.0 * math.pi * f[F_FREQ]
        ph = w * t + f[F_PHASE]
        return f[F_OFF] + f[F_AMP] * math.sin(ph), f[F_AMP] * w * math.cos(ph)
    n, ot, oc = ip[I_NX], ip[I_OXT], ip[I_OXZ]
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
    return (f[c] + s * (f[c + 1] + s * (f[c + 2] + s * f[c + 3])),
            f[c + 1] + s * (2.0 * f[c + 2] + 3.0 * s * f[c + 3]))


@compiled(inline="always")
def excitation_acceleration(t, f, ip):
    """Second time derivative of the excitation [m/s^2] at ``t`` [s] (0 outside a sampled record)."""
    if ip[I_XKIND] == HARMONIC:
        w = 2.0 * math.pi * f[F_FREQ]
        return -f[F_AMP] * w * w * math.sin(w * t + f[F_PHASE])
    n, ot, oc = ip[I_NX], ip[I_OXT], ip[I_OXZ]
    if t < f[ot] or t > f[ot + n - 1]:
        return 0.0
    lo = _segment(t, f, ip)
    c = oc + 4 * lo
    return 2.0 * f[c + 2] + 6.0 * (t - f[ot + lo]) * f[c + 3]
