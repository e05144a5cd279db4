r"""The tuning point of an LFD: frequency and value of the largest dissipated energy (paper eqs. (6), (20), (22)).

For the linear (Zener) model the maximum of :math:`W_d(f)` lies at :math:`f_0 = 1/(2\pi\tau)`; for
the turbulent orifice it moves with the amplitude. :func:`tuning_point` locates it on the
simulated model: a coarse log-spaced scan, then golden-section search on :math:`\log f`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .harmonic import characterize

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["TuningPoint", "tuning_point"]


@dataclass(frozen=True)
class TuningPoint:
    """The largest dissipated energy over frequency at one amplitude (:func:`tuning_point`).

    Attributes
    ----------
    frequency : float
        Where W_d is largest [Hz].
    wd : float
        That W_d [J].
    cdyn : float
        c_dyn there [N/m].
    converged : bool
        Every point evaluated converged and the bracket closed.
    evaluations : int
        Points characterized.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> t = asp.tuning_point(model, 1e-3)
    >>> r = asp.characterize(model, 1e-3, t.frequency)      # the maximum: W_d at f [Hz] and at f +- 10 %
    >>> t.converged, all(asp.characterize(model, 1e-3, t.frequency * s).wd < t.wd for s in (0.9, 1.1))
    (True, True)
    >>> round(r.wd, 3) == round(t.wd, 3)
    True
    """

    frequency: float
    wd: float
    cdyn: float
    converged: bool
    evaluations: int


def tuning_point(
    model: LFD,
    amplitude: float,
    f_lo: float = 1e-2,
    f_hi: float = 1e2,
    scan: int = 9,
    rel_width: float = 2e-3,
    **kw: Any,
) -> TuningPoint:
    """Locate the maximum of W_d over frequency for one amplitude [m] within [f_lo, f_hi] [Hz].

    ``rel_width`` is the final bracket width in ln f (2e-3: the frequency to 0.1 %).
    Extra keywords go to :func:`~airspring.analysis.harmonic.characterize`.

    Parameters
    ----------
    model : LFD
        The air spring air damping system.
    amplitude : float
        Compression amplitude [m].
    f_lo, f_hi : float
        Frequency bracket [Hz] searched for the maximum.
    scan : int
        Log-spaced frequencies evaluated first to bracket the maximum.
    rel_width : float
        Final bracket width in ln f [-].
    **kw
        Passed to :func:`~airspring.analysis.harmonic.characterize`.

    Returns
    -------
    TuningPoint
        The frequency [Hz] of the largest W_d, that W_d [J] and c_dyn [N/m] there, and whether the search converged.

    Examples
    --------
    >>> import airspring as asp
    >>> t = asp.tuning_point(asp.load_config("examples/lfd_2chamber.toml"), 1e-3)
    >>> t.converged, round(t.frequency, 2), round(t.wd, 3)       # Hz, J: the largest W_d at 1 mm
    (True, 3.82, 0.66)
    """
    cache = {}
    ok = [True]

    def wd(lf):
        if lf not in cache:
            r = characterize(model, amplitude, math.exp(lf), **kw)
            ok[0] &= r.converged
            cache[lf] = r
        return cache[lf].wd

    grid = np.linspace(math.log(f_lo), math.log(f_hi), scan)
    vals = [wd(g) for g in grid]
    k = int(np.argmax(vals))
    if k in (0, scan - 1):
        r = cache[grid[k]]
        return TuningPoint(r.frequency, r.wd, r.cdyn, False, len(cache))  # maximum at the edge: not bracketed
    a, b = grid[k - 1], grid[k + 1]
    g = (math.sqrt(5) - 1) / 2
    c, d = b - g * (b - a), a + g * (b - a)
    while b - a > rel_width:
        if wd(c) > wd(d):
            b, d = d, c
            c = b - g * (b - a)
        else:
            a, c = c, d
            d = a + g * (b - a)
    best = max(cache, key=lambda lf: cache[lf].wd)
    r = cache[best]
    return TuningPoint(r.frequency, r.wd, r.cdyn, ok[0], len(cache))
