r"""Periodic steady state of a harmonically driven LFD by Newton shooting (MODEL.md, eq. (18)).

The one-period map :math:`\Phi(x_0) = x(T)` of the dynamic states (masses, energies, Maxwell
forces) is solved for :math:`\Phi(x) = x` with Newton's method: the monodromy matrix
:math:`\partial\Phi/\partial x` by finite differences of compiled period integrations, a
backtracking line search, and the conserved quantities handled explicitly. The total mass is
conserved, so :math:`\Phi` has an eigenvalue 1 along it and the mass residuals sum to zero; one
mass row is replaced by the constraint :math:`\sum_i m_i = M`. Without any heat exchange
(``h A_W = 0``) the internal energy is conserved too except for the dissipation that heats the
gas every cycle -- there is then no periodic state; the energy is fixed at its initial value
(the state about which the linear theory is taken) and the drift per cycle is reported.

Why not cycle-to-cycle convergence: the wall time constant :math:`m c_v/(h A_W)` is seconds, so
at 100 Hz it takes hundreds of cycles to settle (MODEL.md).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import layout
from .solve import advance


@dataclass
class ShootingResult:
    """Periodic state ``x`` of the dynamic states and how it was reached."""

    x: np.ndarray
    converged: bool
    residual: float          # largest |Phi(x) - x| relative to the state scale
    iterations: int
    energy_drift: float      # J per cycle gained by the gas (adiabatic case), else 0
    h_last: float


def periodic_steady_state(P, hist, y_rest, period, stops, scales, opts, x_guess=None, stats=None):
    """Newton shooting on the one-period map.

    Parameters
    ----------
    P : KernelParams
    hist : ndarray
        Jenkins histories at t = 0 (primed for the periodic loop); not modified.
    y_rest : ndarray
        Full state at rest (quadratures zero); the start when ``x_guess`` is None.
    period : float
        [s]
    stops : ndarray
        Turning points in (0, T].
    scales : ndarray
        State scales (:func:`~airspring.numerics.solve.state_scales`).
    opts : SolverOptions
    x_guess : ndarray, optional
        Warm start (the periodic state of a neighbouring sweep point).
    """
    lay = layout(P.n, P.nq)
    nd = lay["n_dynamic"]
    n = P.n
    atol = opts.atol * scales
    sc = scales[:nd]
    conserve_energy = P.gas[4] * np.sum(P.aw) == 0.0
    h = [period / 50.0]

    def phi(x):
        y = y_rest.copy()
        y[:nd] = x
        y[nd:] = 0.0
        y1, _, h[0] = advance(P, hist.copy(), y, 0.0, period, opts.rtol, atol, h[0], period / 4.0, stops,
                              max_steps=opts.max_steps, stats=stats)
        return y1[:nd]

    x = y_rest[:nd].copy() if x_guess is None else np.array(x_guess, float)
    m_total = y_rest[lay["mass"]].sum()
    u_total = y_rest[lay["energy"]].sum()
    if x_guess is None:
        for _ in range(opts.warmup_cycles):
            x = phi(x)
    if conserve_energy:
        x[n:2 * n] *= u_total / x[n:2 * n].sum()
    skip = [0] + ([n] if conserve_energy else [])
    keep = np.array([k for k in range(nd) if k not in skip])

    def residual(x, fx):
        r = (fx - x) / sc
        return float(np.max(np.abs(r[keep]))) if len(keep) else 0.0

    fx = phi(x)
    res = residual(x, fx)
    it = 0
    eps = 1e-6
    while res > opts.shooting_tol and it < opts.max_newton:
        it += 1
        jac = np.empty((nd, nd))
        for j in range(nd):
            xp = x.copy()
            d = eps * sc[j]
            xp[j] += d
            jac[:, j] = (phi(xp) - fx) / d * sc[j] / sc
        jac -= np.eye(nd)
        rhs = -(fx - x) / sc
        jac[0, :] = 0.0
        jac[0, :n] = sc[:n] / m_total
        rhs[0] = (m_total - x[:n].sum()) / m_total
        if conserve_energy:
            jac[n, :] = 0.0
            jac[n, n:2 * n] = sc[n:2 * n] / u_total
            rhs[n] = (u_total - x[n:2 * n].sum()) / u_total
        try:
            dx = np.linalg.solve(jac, rhs) * sc
        except np.linalg.LinAlgError:
            break
        lam = 1.0
        for _ in range(6):
            xn = x + lam * dx
            if np.all(xn[:2 * n] > 0):
                fxn = phi(xn)
                rn = residual(xn, fxn)
                if rn < res or lam < 0.05:
                    break
            lam *= 0.5
        else:
            break
        x, fx, res = xn, fxn, rn
    drift = float(fx[n:2 * n].sum() - x[n:2 * n].sum()) if conserve_energy else 0.0
    return ShootingResult(x=x, converged=res <= opts.shooting_tol, residual=res, iterations=it,
                          energy_drift=drift, h_last=h[0])
