r"""Compiled adaptive Rosenbrock integrator (Rodas4, Hairer & Wanner) for the LFD system.

Rodas4 is a 6-stage, order-4, stiffly accurate and L-stable Rosenbrock method with an
embedded order-3 solution for error control and a continuous (dense) output of order 3
(Hairer & Wanner, *Solving ODEs II*, section IV.7; coefficients as in ``rodas.f`` and
OrdinaryDiffEq.jl's ``Rodas4Tableau``). Each step needs one Jacobian and :math:`\partial f/\partial t`
(analytic, :func:`~airspring.numerics.kernels.system_derivatives`), one LU decomposition and six
solves -- no Newton iteration, so the non-smooth points of the valve law (choke, laminar region,
flow reversal) cannot make it fail to converge. Where the solution crosses a kink of a valve law
(the flow reversal, the laminar boundary, a pressure-limiting valve's opening), the step is redone
to end just past it (``switches``), so that no step straddles a jump of the right-hand side's
derivative.

Everything runs in numba: one call of :func:`integrate` advances the system over a whole
interval with no Python call per step, and releases the GIL (threads can integrate in parallel). Steps land exactly on ``tstops`` (turning points of
the excitation, table breakpoints), where the Jenkins histories are updated.
"""
from __future__ import annotations

import numpy as np
from .._jit import compiled

from .header import I_NJ
from .kernels import switch_count, switch_floors, system_accept, system_derivatives, system_output, system_rhs, system_switches
from .linalg import lu_factor, propagate_variational, solve_stage

__all__ = ["integrate", "OK", "MAX_STEPS", "STEP_TOO_SMALL"]

# Rodas4 tableau (transformed form: stages k_i solve (I/(h*gamma) - J) k_i = f(...) + h d_i f_t + sum C_ij k_j / h)
GAMMA = 0.25
A21 = 1.544
A31, A32 = 0.9466785280815826, 0.2557011698983284
A41, A42, A43 = 3.314825187068521, 2.896124015972201, 0.9986419139977817
A51, A52, A53, A54 = 1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950
C21 = -5.6688
C31, C32 = -2.430093356833875, -0.2063599157091915
C41, C42, C43 = -0.1073529058151375, -9.594562251023355, -20.47028614809616
C51, C52, C53, C54 = 7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160
C61, C62, C63, C64, C65 = (8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136,
                           -6.058818238834054)
CC2, CC3, CC4 = 0.386, 0.21, 0.63
D1, D2, D3, D4 = 0.25, -0.1043, 0.1035, -0.03620000000000023
H21, H22, H23, H24, H25 = (10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823,
                           1.025137723295662)
H31, H32, H33, H34, H35 = (-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386,
                           -6.594389125716872)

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
#: the dense output misplaces it slightly (the redone step straddles the kink by this fraction only: its error
#: from it, ~(fraction h)^2, is nil); a kink within it of a step's end is left as it is
SWITCH_MARGIN = 1e-3


@compiled(inline="always")
def _dense(th, y, ynew, k1, k2, k3, k4, k5, out):
    """The order-3 continuous solution at ``t + th*h`` (Rodas4's dense output from the stages) into ``out``."""
    th1 = 1.0 - th
    for i in range(len(y)):
        c1 = H21 * k1[i] + H22 * k2[i] + H23 * k3[i] + H24 * k4[i] + H25 * k5[i]
        c2 = H31 * k1[i] + H32 * k2[i] + H33 * k3[i] + H34 * k4[i] + H35 * k5[i]
        out[i] = th1 * y[i] + th * (ynew[i] + th1 * (c1 + th * c2))


@compiled(inline="always")
def _crossed(a, b, floor):
    """A switching function changed sign over a step (from ``a`` to ``b``), by more than its noise ``floor``."""
    return a * b < 0.0 and max(abs(a), abs(b)) > floor


@compiled
def _first_switch(P, hist, t, h, y, ynew, k1, k2, k3, k4, k5, gs, ge, gfloor, gtmp, ytmp):
    r"""Where in the step a switching function first changes sign: the fraction :math:`\theta \in (0, 1)`, or 1.

    ``gs``, ``ge``: the switching functions at the step's start and end. Each sign change (above its
    noise ``gfloor``, :func:`_crossed`) is
    located on the dense output by the Illinois variant of regula falsi (to :math:`10^{-10}` of
    the step), on the far side of the kink, so that the next step and its Jacobian start beyond
    it; the earliest one is returned.
    """
    first = 1.0
    for k in range(len(gs)):
        if not _crossed(gs[k], ge[k], gfloor[k]):
            continue
        a, b, ga, gb = 0.0, 1.0, gs[k], ge[k]
        for _ in range(60):
            c = b - gb * (b - a) / (gb - ga)
            _dense(c, y, ynew, k1, k2, k3, k4, k5, ytmp)
            system_switches(t + c * h, ytmp, P, hist, gtmp)
            gc = gtmp[k]
            if gc * gb < 0.0:
                a, ga = b, gb
            else:
                ga *= 0.5
            b, gb = c, gc
            if abs(b - a) < 1e-10 or gc == 0.0:
                break
        far = b if gb * ge[k] > 0.0 or gb == 0.0 else a     # just past the kink: the next step starts beyond it
        if far < first:
            first = far
    return first


@compiled(nogil=True)
def integrate(P, hist, y0, t0, t1, rtol, atol, h0, hmax, n_jac, tstops, t_out, out, max_steps, mono, analytic=True,
              switches=True):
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
    analytic : bool
        Analytic Jacobian of the gas and Maxwell states (:func:`~airspring.numerics.kernels.system_jacobian`);
        False: forward differences of all ``n_jac`` columns (the reference it is tested against).
    switches : bool
        Land a step on every kink of a valve law the solution crosses
        (:func:`~airspring.numerics.kernels.system_switches`; located on the dense output and the
        step redone to end there), so that no step straddles a jump of the right-hand side's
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
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    k5 = np.empty(n)
    k6 = np.empty(n)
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
        nfev += 1 + system_derivatives(t, y, P, hist, f0, jac, fx, ytmp, ftmp, atol, rtol, sgn,
                                       1.5e-8 * max(abs(t), h), analytic)
        redo = False
        hprop = h
        while True:
            fac = 1.0 / (h * GAMMA)
            for i in range(n_jac):
                for j in range(n_jac):
                    e[i, j] = -jac[i, j]
                e[i, i] += fac
            ok = lu_factor(e, piv, n_jac)
            if ok:
                for i in range(n):
                    k1[i] = f0[i] + h * D1 * fx[i]
                solve_stage(e, piv, n_jac, jac, fac, k1)
                for i in range(n):
                    ytmp[i] = y[i] + A21 * k1[i]
                system_rhs(t + CC2 * h, ytmp, P, hist, ftmp)
                for i in range(n):
                    k2[i] = ftmp[i] + h * D2 * fx[i] + C21 * k1[i] / h
                solve_stage(e, piv, n_jac, jac, fac, k2)
                for i in range(n):
                    ytmp[i] = y[i] + A31 * k1[i] + A32 * k2[i]
                system_rhs(t + CC3 * h, ytmp, P, hist, ftmp)
                for i in range(n):
                    k3[i] = ftmp[i] + h * D3 * fx[i] + (C31 * k1[i] + C32 * k2[i]) / h
                solve_stage(e, piv, n_jac, jac, fac, k3)
                for i in range(n):
                    ytmp[i] = y[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i]
                system_rhs(t + CC4 * h, ytmp, P, hist, ftmp)
                for i in range(n):
                    k4[i] = ftmp[i] + h * D4 * fx[i] + (C41 * k1[i] + C42 * k2[i] + C43 * k3[i]) / h
                solve_stage(e, piv, n_jac, jac, fac, k4)
                for i in range(n):
                    ytmp[i] = y[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]
                system_rhs(t + h, ytmp, P, hist, ftmp)
                for i in range(n):
                    k5[i] = ftmp[i] + (C51 * k1[i] + C52 * k2[i] + C53 * k3[i] + C54 * k4[i]) / h
                solve_stage(e, piv, n_jac, jac, fac, k5)
                for i in range(n):
                    ytmp[i] += k5[i]
                system_rhs(t + h, ytmp, P, hist, ftmp)
                for i in range(n):
                    k6[i] = ftmp[i] + (C61 * k1[i] + C62 * k2[i] + C63 * k3[i] + C64 * k4[i] + C65 * k5[i]) / h
                solve_stage(e, piv, n_jac, jac, fac, k6)
                for i in range(n):
                    ynew[i] = ytmp[i] + k6[i]
                nfev += 5
                err = _error_norm(k6, y, ynew, rtol, atol)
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
            fac = max(1.0 / 6.0, min(5.0, err ** 0.25 / 0.9))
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
                        theta = _first_switch(P, hist, t, h, y, ynew, k1, k2, k3, k4, k5, gs, ge, gfloor, gtmp,
                                               ytmp) + SWITCH_MARGIN
                        if theta < 1.0:
                            # the next step starts from the proposal of the full one (not above it after a rejection)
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
            h = hnew
            if nacc + nrej >= max_steps:
                break
        if not np.isfinite(err) or err > 1.0:
            status = STEP_TOO_SMALL if not (nacc + nrej >= max_steps) else MAX_STEPS
            break
        # dense output inside (t, t + h]
        tn = tnext if landing else t + h
        while ko < n_out and t_out[ko] <= tn:
            _dense(min((t_out[ko] - t) / h, 1.0), y, ynew, k1, k2, k3, k4, k5, ytmp)
            system_output(t_out[ko], ytmp, P, hist, row)
            out[ko, :] = row
            ko += 1
        if nm:
            propagate_variational(jac, tn - t, mono, am, pm, wm)
        t = tn
        y[:] = ynew
        system_accept(t, y, P, hist)
        if nsw and P.i[I_NJ]:
            system_switches(t, y, P, hist, gs)       # the Jenkins switches start from the updated histories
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
        reject_last = False
        h = min(hnew, hmax)
    return status, y, h, nacc, nrej, nfev
