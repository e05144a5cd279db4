r"""Rescue of a periodic state that Newton shooting did not find from rest (docs/model.md, section 8).

Used by :func:`~airspring.analysis.harmonic.characterize` only where the thermal balance
(:func:`~airspring.analysis.thermal.thermal_balance`) says a periodic state of plausible
temperature exists. Two continuations, cheapest first:

1. **Warm-up**: integrate about two thermal time constants (``2 x settling_cycles``, at
   least ``MIN_WARMUP`` and at most ``MAX_WARMUP`` cycles) from rest, so that the slow
   thermal mode has settled before Newton starts;
2. **Homotopy in amplitude**: the periodic state at a small amplitude (found from rest),
   followed up to the requested amplitude in geometric steps, each warm-started from the
   state and shooting Jacobian of the previous one; a step that fails is shortened.
"""

from __future__ import annotations

import math

__all__ = ["rescue", "STRATEGIES", "MIN_WARMUP", "MAX_WARMUP"]

MIN_WARMUP = 10
MAX_WARMUP = 300
#: the homotopy starts at this fraction of the amplitude (halved up to three times if needed)
START_FRACTION = 1 / 8
#: first ratio of consecutive amplitudes of the homotopy; a failed step takes its square root
STEP_RATIO = 2.0
MAX_SHORTENINGS = 4


def rescue(point, amplitude, balance):
    """``((ShootingResult, point), how)`` of a rescued periodic state, or ``(None, what was tried)``.

    Parameters
    ----------
    point : callable
        ``point(amplitude)`` -> an operating point with ``shoot(x_guess)`` (a
        ShootingResult, None where the integration failed) and ``warm(cycles)`` (the dynamic
        states after that many cycles from rest, or None).
    amplitude : float
        The amplitude wanted [m].
    balance : ThermalBalance
        Its thermal balance (``settling_cycles`` sizes the warm-up).
    """
    tried = []
    for attempt in STRATEGIES:
        got, how = attempt(point, amplitude, balance)
        if got is not None:
            return got, how
        tried.append(how)
    return None, "; ".join(tried)


def _warmup(point, amplitude, balance):
    settle = balance.settling_cycles if math.isfinite(balance.settling_cycles) else MAX_WARMUP
    cycles = int(min(MAX_WARMUP, max(MIN_WARMUP, math.ceil(2 * settle))))
    p = point(amplitude)
    x = p.warm(cycles)
    sh = None if x is None else p.shoot(x)
    if sh is not None and sh.converged:
        return (sh, p), f"shooting after a warm-up of {cycles} cycles from rest"
    return None, f"a warm-up of {cycles} cycles did not help"


def _homotopy(point, amplitude, balance):
    a, sh = amplitude * START_FRACTION, None
    for _ in range(4):
        p = point(a)
        sh = p.shoot()
        if sh is not None and sh.converged:
            break
        a *= 0.5
    else:
        return None, "no periodic state at a small amplitude to continue from"
    start, steps, ratio, short = a, 0, STEP_RATIO, 0
    while a < amplitude:
        nxt = min(amplitude, a * ratio)
        q = point(nxt)
        new = q.shoot(sh.x)
        if new is not None and new.converged:
            a, sh, p, steps = nxt, new, q, steps + 1
            continue
        short += 1
        if short > MAX_SHORTENINGS:
            return None, f"the continuation in amplitude stalled at {a * 1e3:.4g} mm"
        ratio = math.sqrt(ratio)
    return (sh, p), f"continuation in amplitude from {start * 1e3:.3g} mm in {steps} steps"


#: the rescues, tried in this order (cheapest first)
STRATEGIES = (_warmup, _homotopy)
