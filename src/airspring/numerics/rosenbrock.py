r"""Compiled adaptive Rosenbrock integrator (Rodas4, Rodas5P) for the LFD system.

A Rosenbrock method advances :math:`y' = f(t, y)` by ``s`` linear stages per step, with one
Jacobian :math:`J`, one :math:`\partial f/\partial t` (analytic,
:func:`~airspring.numerics.kernels.system_derivatives`) and one LU decomposition of
:math:`I/(h\gamma) - J` -- no Newton iteration, so the non-smooth points of the valve law (choke,
laminar region, flow reversal) cannot make it fail to converge. In the transformed form
(Hairer & Wanner, *Solving ODEs II*, section IV.7, eq. 7.25) stage ``i`` solves

.. math::
    \left(\frac{I}{h\gamma} - J\right) k_i = f\Big(t + c_i h,\; y + \sum_{j<i} a_{ij} k_j\Big)
        + h\, d_i\, \frac{\partial f}{\partial t} + \frac{1}{h} \sum_{j<i} C_{ij} k_j ,

and both methods are stiffly accurate: the last stages are evaluated at :math:`t + h`, each one's
argument the previous one's plus the previous :math:`k` (:attr:`Tableau.chain`), the solution is
the last argument plus :math:`k_s`, and :math:`k_s` itself is the difference to the embedded
solution, the error estimate. The continuous (dense) output is a polynomial in the stages
(:func:`_dense`).

* **Rodas5P** (:data:`RODAS5P`): 8 stages, order 5, embedded order 4, L-stable,
  dense output of order 4 (Steinebach, "Construction of Rosenbrock-Wanner method Rodas5P and
  numerical benchmarks within the Julia Differential Equations package", *BIT Numer. Math.* 63,
  27 (2023); its coefficients to 16 digits).
* **Rodas4** (:data:`RODAS4`, the default: ``SolverOptions.method = "auto"``): 6 stages,
  order 4, embedded order 3, dense output of order 3 (Hairer & Wanner, ``rodas.f``).

The coefficients are :mod:`airspring.numerics.tableaus`; the stages are the generated
:mod:`airspring.numerics._stages`. On a rough road the tire force follows the road's spline, and
Rodas5P takes a third of Rodas4's steps at the same tolerance (the ride's default,
:data:`airspring.vehicle.RIDE_METHOD`); on the test rig, with the orifice law's kinks and rtol 1e-8,
Rodas4 is faster and more accurate (docs/engine.md, "Two methods").

Where the solution crosses a kink of a valve law (the flow reversal, the laminar boundary, a
pressure-limiting valve's opening) or of a friction element (a Jenkins element's slip onset, the
stroke's turning point), the step is redone to end just past it (``switches``), so that no step
straddles a jump of the right-hand side's derivative. The friction kinks, which come several per
stroke cycle on a quarter car, are also predicted before a step (:func:`_predicted_switch`), so that
the step is aimed at the kink rather than rejected across it first.

Everything runs in numba: one call of :func:`integrate` advances the system over a whole
interval with no Python call per step, and releases the GIL (threads can integrate in parallel).
Steps land exactly on ``tstops`` (turning points of the excitation, table breakpoints), where the
Jenkins histories are updated.
"""

from __future__ import annotations

import numpy as np
from .._jit import compiled

from ._slots import SYS_JENKINS
from .kernels import (
    mechanics_switches,
    switch_count,
    switch_floors,
    system_accept,
    system_derivatives,
    system_output,
    system_rhs,
    system_switches,
)
from .linalg import lu_factor, propagate_variational
from .tableaus import METHODS, RODAS4, RODAS5P, Tableau
from ._stages import stages_rodas4, stages_rodas5p

__all__ = ["integrate", "Tableau", "RODAS4", "RODAS5P", "METHODS", "OK", "MAX_STEPS", "STEP_TOO_SMALL"]


#: status codes of :func:`integrate`
OK, MAX_STEPS, STEP_TOO_SMALL = 0, 1, 2


@compiled
def _error_norm(err, y, ynew, rtol, atol):
    s = 0.0
    n = len(y)
    for i in range(n):
        sk = atol[i] + rtol * max(abs(y[i]), abs(ynew[i]))
        r = err[i] / sk
        s += r * r
    return np.sqrt(s / n)


#: a step that crosses a valve-law kink (:func:`~airspring.numerics.kernels.system_switches`) is redone to end
#: this fraction of it past the kink, so that the next step and its Jacobian start beyond the kink even where
#: the dense output misplaces it slightly; a kink within it of a step's end is left as it is. The redone step
#: straddles the kink by this fraction only; its error from it, ~fraction h^2 (:data:`SWITCH_AIM`), stays small
#: because a step across a kink is accepted only once its rejections have shortened it
SWITCH_MARGIN = 1e-3

#: a step that a friction kink is predicted inside (:func:`_predicted_switch`) is shortened to end this fraction
#: of it past the kink, at rtol >= 1e-6; the kink found within twice this of the step's end needs no redo. A
#: straddle of a fraction a of a step h errs by ~a h^2 (the step's last stages see the other side of the kink),
#: while h grows as rtol^(1/5): below rtol 1e-6 the fraction shrinks as (rtol/1e-6)^0.6 (:data:`AIM_EXPONENT`),
#: so that the straddle's error stays in proportion to rtol
SWITCH_AIM = 5e-4
AIM_EXPONENT = 0.6


@compiled(inline="always")
def _dense(th, y, ynew, K, H, w, out):
    """The continuous solution at ``t + th*h`` into ``out``: the tableau's ``dense`` rows ``H`` on the stages ``K``.

    ``w``: work (one weight per stage).
    """
    th1 = 1.0 - th
    w1 = th * th1
    w2 = w1 * th
    w3 = w2 * th
    for s in range(K.shape[0]):
        w[s] = w1 * H[0, s] + w2 * H[1, s] + w3 * H[2, s]
    for i in range(len(y)):
        out[i] = th1 * y[i] + th * ynew[i]
    for s in range(K.shape[0]):
        ws = w[s]
        for i in range(len(y)):
            out[i] += ws * K[s, i]


@compiled(inline="always")
def _crossed(a, b, floor):
    """A switching function changed sign over a step (from ``a`` to ``b``), by more than its noise ``floor``."""
    return a * b < 0.0 and max(abs(a), abs(b)) > floor


@compiled(inline="always")
def _taylor(tau, y, D, out):
    """The Taylor path :math:`y + \\tau\\dot y + \\tau^2\\ddot y/2 + \\tau^3 \\dddot y/6` at ``tau`` into ``out``
    (``D``: the three derivatives, one per row)."""
    for i in range(len(y)):
        out[i] = y[i] + tau * (D[0, i] + tau * (0.5 * D[1, i] + tau * D[2, i] / 6.0))


@compiled
def _root(P, hist, t, h, y, ynew, K, H, w, D, on_path, k, ga, gb, tol, gtmp, ytmp):
    """The sign change of switching function ``k`` over a step, from ``ga`` at its start to ``gb`` at its end,
    by the Illinois variant of regula falsi to ``tol`` of the step: on the Taylor path ``D``
    (:func:`_taylor`) if ``on_path``, else on the dense output (:func:`_dense`). Returns the last
    bracket ``(a, b, g(b))`` as fractions of the step, ``b`` the latest point."""
    a, b = 0.0, 1.0
    for _ in range(60):
        c = b - gb * (b - a) / (gb - ga)
        if on_path:
            _taylor(c * h, y, D, ytmp)
        else:
            _dense(c, y, ynew, K, H, w, ytmp)
        system_switches(t + c * h, ytmp, P, hist, gtmp)
        gc = gtmp[k]
        if gc * gb < 0.0:
            a, ga = b, gb
        else:
            ga *= 0.5
        b, gb = c, gc
        if abs(b - a) < tol or gc == 0.0:
            break
    return a, b, gb


@compiled
def _first_switch(P, hist, t, h, y, ynew, K, H, w, gs, ge, gfloor, gtmp, ytmp):
    r"""Where in the step a switching function first changes sign: the fraction :math:`\theta \in (0, 1)`, or 1.

    ``gs``, ``ge``: the switching functions at the step's start and end. Each sign change (above its
    noise ``gfloor``, :func:`_crossed`) is
    located on the dense output by the Illinois variant of regula falsi (to :math:`10^{-10}` of
    the step, :func:`_root`), on the far side of the kink, so that the next step and its Jacobian
    start beyond it; the earliest one is returned.
    """
    first = 1.0
    for k in range(len(gs)):
        if not _crossed(gs[k], ge[k], gfloor[k]):
            continue
        a, b, gb = _root(P, hist, t, h, y, ynew, K, H, w, K, False, k, gs[k], ge[k], 1e-10, gtmp, ytmp)
        far = b if gb * ge[k] > 0.0 or gb == 0.0 else a  # just past the kink: the next step starts beyond it
        if far < first:
            first = far
    return first


@compiled
def _predicted_switch(P, hist, t, h, y, f0, fx, jac, n_jac, D, gs, gfloor, gend, gtmp, ytmp, k0):
    r"""Where in a step of ``h`` a switching function is predicted to change sign: the fraction, or 1.

    The solution is taken on its Taylor path from the step's start,
    :math:`y + \tau f + \tfrac{1}{2}\tau^2 \ddot y + \tfrac{1}{6}\tau^3 \dddot y`, with
    :math:`\ddot y = J f + \partial f/\partial t` and :math:`\dddot y \approx J \ddot y` (exact for the
    positions of the mechanics, whose rates are velocities; the first ``n_jac`` states, into the rows
    of ``D``). Each sign change of :func:`~airspring.numerics.kernels.system_switches` on it (above its
    noise floor at the start, :func:`_crossed`) from ``k0`` on -- the mechanics' switches: the
    stroke's turning point and the Jenkins elements' slip onsets -- is located by the Illinois
    variant of regula falsi to :math:`10^{-6}` of the step; the earliest is returned. It is a
    prediction: the step it shortens is still checked for crossings on its own dense output
    (:func:`_first_switch`).

    ``gs``: the switching functions at the step's start, ``gfloor`` their noise floors; ``gend``
    (their values at the path's end), ``gtmp``, ``ytmp``: work.

    On the quarter car with friction, the slip onsets came out within 2e-4 of the step (10 to 90 %
    of them), the turning points within 3e-3. The valve laws' kinks are not predicted: on the gas
    states' path the laminar boundary came out up to 40 % of the step early or late, and the steps
    aimed at valve kinks left an error floor at ~4e-11 on the rig at rtol 1e-10 (against 3e-13);
    they are left to the check after the step, as before.
    """
    D[0, :] = f0
    for r in (1, 2):
        for i in range(n_jac):
            acc = fx[i] if r == 1 else 0.0
            for j in range(n_jac):
                acc += jac[i, j] * D[r - 1, j]
            D[r, i] = acc
    _taylor(h, y, D, ytmp)
    system_switches(t + h, ytmp, P, hist, gend)
    first = 1.0
    for k in range(k0, len(gs)):
        if abs(gs[k]) <= gfloor[k] or not _crossed(gs[k], gend[k], gfloor[k]):
            continue
        _, b, _ = _root(P, hist, t, h, y, y, D, D, f0, D, True, k, gs[k], gend[k], 1e-6, gtmp, ytmp)
        if b < first:
            first = b
    return first


@compiled(nogil=True)
def integrate(
    P,
    hist,
    y0,
    t0,
    t1,
    rtol,
    atol,
    h0,
    hmax,
    n_jac,
    tstops,
    t_out,
    out,
    max_steps,
    mono,
    tab,
    analytic=True,
    switches=True,
):
    r"""Integrate the system from ``t0`` to ``t1``.

    Parameters
    ----------
    P : KernelParams
    hist : ndarray
        Jenkins histories, updated in place at every accepted step.
    y0 : ndarray
        State at ``t0`` (not modified).
    rtol : float
        Relative tolerance [-].
    atol : ndarray
        Absolute tolerance per state (in the state's unit).
    h0, hmax : float
        First trial step and largest step [s].
    n_jac : int
        The first ``n_jac`` states are the ones the right-hand side depends on (the rest are
        quadratures): only their Jacobian columns are formed.
    tstops : ndarray
        Sorted times the steps must land on.
    t_out : ndarray
        Sorted output times in [t0, t1]; row k of ``out`` receives :func:`system_output` there.
    max_steps : int
    mono : ndarray
        ``(m, m)``: multiplied in place by the variational step of every accepted step
        (:func:`~airspring.numerics.linalg.propagate_variational`), so that the identity becomes
        :math:`\partial y(t_1)/\partial y(t_0)` of the first ``m`` states; ``(0, 0)``: not formed.
    tab : Tableau
        The method (:data:`RODAS5P`, :data:`RODAS4`).
    analytic : bool
        Analytic Jacobian of the gas and Maxwell states (:func:`~airspring.numerics.kernels.system_jacobian`);
        False: forward differences of all ``n_jac`` columns (the reference it is tested against).
    switches : bool
        Land a step on every kink of a valve law or a friction element the solution crosses
        (:func:`~airspring.numerics.kernels.system_switches`; located on the dense output and the
        step redone to end there, friction kinks also predicted before the step,
        :func:`_predicted_switch`), so that no step straddles a jump of the right-hand side's
        derivative, which the error estimate misjudges. False: the kinks are left to the step
        control (the reference the landing is tested against).

    Returns
    -------
    (status, y, h, n_accepted, n_rejected, n_rhs)
    """
    n = len(y0)
    y = y0.copy()
    ynew = np.empty(n)
    ytmp = np.empty(n)
    f0 = np.empty(n)
    ftmp = np.empty(n)
    fx = np.empty(n)
    D = np.zeros((3, n))
    ns = len(tab.c)
    K = np.empty((ns, n))
    wst = np.empty(ns)
    jac = np.zeros((n, n))
    e = np.empty((n, n))
    piv = np.empty(n, dtype=np.int64)
    sgn = np.ones(n)
    row = np.empty(out.shape[1])
    nm = mono.shape[0]
    am = np.empty((nm, nm))
    pm = np.empty(nm, dtype=np.int64)
    wm = np.empty((nm, nm))
    nsw = switch_count(P.i) if switches else 0
    gs = np.empty(nsw)
    ge = np.empty(nsw)
    gtmp = np.empty(nsw)
    gfloor = np.empty(nsw)
    if nsw:
        system_switches(t0, y, P, hist, gs)
        switch_floors(P, rtol, atol, gfloor)
    k0 = mechanics_switches(P.i)  # the friction's switching functions follow the valves'
    aim = SWITCH_AIM * min(1.0, (rtol / 1e-6) ** AIM_EXPONENT)
    t = t0
    h = min(h0, hmax, t1 - t0)
    n_out = len(t_out)
    ko = 0
    while ko < n_out and t_out[ko] <= t0:
        system_output(t0, y, P, hist, row)
        out[ko, :] = row
        ko += 1
    ks = 0
    while ks < len(tstops) and tstops[ks] <= t0 * (1 + 1e-15) + 1e-300:
        ks += 1
    nacc = 0
    nrej = 0
    nfev = 0
    reject_last = False
    status = OK
    while t < t1:
        if nacc + nrej >= max_steps:
            status = MAX_STEPS
            break
        # land on the next stop (or the end); a stop closer than round-off to the step's start or to the end
        # is passed (above the step-size underflow bound below, so no landing leaves a step shorter than that)
        tiny = 1e-13 * max(abs(t), t1 - t0, 1.0)
        while ks < len(tstops) and tstops[ks] <= t + tiny:
            ks += 1
        tnext = t1
        if ks < len(tstops) and tstops[ks] < t1 - tiny:
            tnext = tstops[ks]
        if t + h >= tnext - tiny:
            h = tnext - t
            landing = True
        else:
            landing = False
        if h < 1e-14 * max(abs(t), 1.0):
            status = STEP_TOO_SMALL
            break
        # Jacobian (df/dy for the first n_jac states) and df/dt
        system_rhs(t, y, P, hist, f0)
        nfev += 1 + system_derivatives(
            t, y, P, hist, f0, jac, fx, ytmp, ftmp, atol, rtol, sgn, 1.5e-8 * max(abs(t), h), analytic
        )
        redo = False
        hprop = h
        # a kink predicted inside the step: the step is aimed to end just past it (not rejected across it first)
        predicted = False
        if nsw > k0:
            theta = _predicted_switch(P, hist, t, h, y, f0, fx, jac, n_jac, D, gs, gfloor, ge, gtmp, ytmp, k0)
            theta /= 1.0 - aim
            if theta < 1.0:
                h *= theta
                landing = False
                predicted = True
        while True:
            fac = 1.0 / (h * tab.gamma)
            for i in range(n_jac):
                for j in range(n_jac):
                    e[i, j] = -jac[i, j]
                e[i, i] += fac
            ok = lu_factor(e, piv, n_jac)
            if ok:
                if tab.code == 0:
                    stages_rodas4(P, hist, t, h, y, f0, fx, jac, e, piv, n_jac, fac, K, ytmp, ftmp)
                else:
                    stages_rodas5p(P, hist, t, h, y, f0, fx, jac, e, piv, n_jac, fac, K, ytmp, ftmp)
                for i in range(n):
                    ynew[i] = ytmp[i] + K[ns - 1, i]
                nfev += ns - 1
                err = _error_norm(K[ns - 1], y, ynew, rtol, atol)
            else:
                err = np.inf
            if not np.isfinite(err):
                nrej += 1
                h *= 0.25
                landing = False
                reject_last = True
                redo = False
                if h < 1e-14 * max(abs(t), 1.0) or nacc + nrej >= max_steps:
                    break
                continue
            fac = max(1.0 / 6.0, min(5.0, err ** (1.0 / tab.error_order) / 0.9))
            hnew = h / fac
            if err <= 1.0:
                if nsw:
                    system_switches(t + h, ynew, P, hist, ge)
                    crossed = False
                    for k in range(nsw):
                        if _crossed(gs[k], ge[k], gfloor[k]):
                            crossed = True
                    if crossed and not redo:
                        # a kink inside the step (a valve law, a Jenkins element): the step is redone to end on it
                        theta = _first_switch(P, hist, t, h, y, ynew, K, tab.dense, wst, gs, ge, gfloor, gtmp, ytmp) + (
                            2.0 * aim if predicted else SWITCH_MARGIN
                        )
                        if theta < 1.0:
                            # the next step starts from the proposal of the full one (not above it after a rejection)
                            if predicted:
                                hprop = max(hnew, hprop)
                            else:
                                hprop = min(hnew, h) if reject_last else hnew
                            h *= theta
                            landing = False
                            redo = True
                            continue
                    if redo:
                        hnew = hprop
                        reject_last = False
                break
            nrej += 1
            reject_last = True
            landing = False
            redo = False
            predicted = False
            h = hnew
            if nacc + nrej >= max_steps:
                break
        if not np.isfinite(err) or err > 1.0:
            status = STEP_TOO_SMALL if not (nacc + nrej >= max_steps) else MAX_STEPS
            break
        # dense output inside (t, t + h]
        tn = tnext if landing else t + h
        while ko < n_out and t_out[ko] <= tn:
            _dense(min((t_out[ko] - t) / h, 1.0), y, ynew, K, tab.dense, wst, ytmp)
            system_output(t_out[ko], ytmp, P, hist, row)
            out[ko, :] = row
            ko += 1
        if nm:
            propagate_variational(jac, tn - t, mono, am, pm, wm)
        t = tn
        y[:] = ynew
        system_accept(t, y, P, hist)
        if nsw and P.i[SYS_JENKINS]:
            system_switches(t, y, P, hist, gs)  # the Jenkins switches start from the updated histories
        else:
            for k in range(nsw):
                gs[k] = ge[k]
        nacc += 1
        if landing and ks < len(tstops) and tnext == tstops[ks]:
            ks += 1
        while ks < len(tstops) and tstops[ks] <= t:
            ks += 1
        if reject_last:
            hnew = min(hnew, h)
        elif predicted and not redo:
            hnew = max(hnew, hprop)  # a step shortened to a kink keeps the proposal it was shortened from
        reject_last = False
        h = min(hnew, hmax)
    return status, y, h, nacc, nrej, nfev
