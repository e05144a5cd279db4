r"""Periodic steady state of a harmonically driven LFD by Newton shooting (docs/model.md, section 8; paper eq. (18)).

The one-period map :math:`\Phi(x_0) = x(T)` of the dynamic states (masses, energies, Maxwell
forces, mechanical states) is solved for :math:`\Phi(x) = x` by Newton's method. Every period
integration carries the variational equation :math:`\dot M = J M` along (one step of the
L-stable two-stage SDIRK stability function per integrator step, with the Jacobian the
integrator has formed anyway; :func:`~airspring.numerics.linalg.propagate_variational`), so each
evaluation of :math:`\Phi` comes with its Jacobian :math:`\partial\Phi/\partial x` at no extra
period: a point costs one period per Newton step. The variational Jacobian misses the kinks of
friction elements that switch at state-dependent times; where a step on it fails, the Jacobian
is formed once by finite differences of period integrations (one per state), and a step that
fails on that too is the integration noise floor. A backtracking line search guards every step.

Conserved quantities: the total mass is conserved, so :math:`\Phi` has an eigenvalue 1 along
it and the mass residuals sum to zero; one mass row is replaced by :math:`\sum_i m_i = M`.
Without any heat exchange (``h A_W = 0``) the internal energy is conserved too except for the
dissipation that heats the gas every cycle -- there is then no periodic state; the energy is
fixed at its initial value (the state about which the linear theory is taken) and the drift
per cycle is reported.

Why not cycle-to-cycle convergence: the wall time constant :math:`m c_v/(h A_W)` is seconds, so
at 100 Hz it takes hundreds of cycles to settle (docs/model.md, section 8).

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 8.
"""

from __future__ import annotations

import contextlib
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ._slots import SYS_N_DYNAMIC
from .solve import advance

__all__ = [
    "FD_STEP",
    "set_jacobian_threads",
    "jacobian_threads",
    "ShootingResult",
    "PeriodMap",
    "periodic_steady_state",
    "floquet_multipliers",
]


#: relative finite-difference step of the shooting Jacobian (large enough to stay above the
#: integration noise when a slow thermal mode makes the map nearly singular)
FD_STEP = 1e-4

_threads = {"n": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)}


def set_jacobian_threads(n: int) -> None:
    """Threads for the finite-difference columns of the shooting Jacobian (1 inside worker processes)."""
    _threads["n"] = max(1, int(n))


@contextlib.contextmanager
def jacobian_threads(n: int):
    """Use ``n`` threads for the shooting Jacobian inside the ``with`` block."""
    old = _threads["n"]
    set_jacobian_threads(n)
    try:
        yield
    finally:
        _threads["n"] = old


@dataclass
class ShootingResult:
    """Periodic state ``x`` of the dynamic states and how it was reached.

    ``y_end`` and ``out`` are the end state (with the quadratures over the period) and the
    recorded outputs of the last period integrated, which started from ``x``.
    """

    x: np.ndarray
    converged: bool
    residual: float  # largest |Phi(x) - x| relative to the state scale
    iterations: int
    energy_drift: float  # J per cycle gained by the gas (adiabatic case), else 0
    jacobian: np.ndarray
    y_end: np.ndarray
    out: np.ndarray
    periods: int


def floquet_multipliers(jacobian, n_masses, energy_conserved=False) -> np.ndarray:
    r"""Floquet multipliers of a periodic state: the eigenvalues of :math:`\partial\Phi/\partial x` without the conserved ones.

    ``jacobian`` is the scaled :math:`\partial\Phi/\partial x - I` of a :class:`ShootingResult`
    (masses first, all with the same scale, then the energies). The total mass (and, without heat
    exchange, the internal energy) is conserved, so :math:`e^T\,\partial\Phi/\partial x = e^T`
    and the subspace :math:`e^T \delta x = 0` is invariant: the multipliers are those of the
    map restricted to it (the conserved multiplier 1 is left out exactly). All of modulus below
    1: the state is stable, a car near it settles into it.
    """
    m = np.asarray(jacobian, float) + np.eye(len(jacobian))
    rows = [np.r_[np.ones(n_masses), np.zeros(len(m) - n_masses)]]
    if energy_conserved:
        rows.append(np.r_[np.zeros(n_masses), np.ones(n_masses), np.zeros(len(m) - 2 * n_masses)])
    e = np.array(rows)
    q = np.linalg.svd(e)[2][len(rows) :].T  # orthonormal basis of e^T dx = 0
    return np.linalg.eigvals(q.T @ m @ q)


class PeriodMap:
    r"""The one-period map :math:`\Phi(x) = x(T)` of the dynamic states, by the compiled integrator.

    Every evaluation starts from ``x`` with the quadratures at zero and a copy of the Jenkins
    histories ``hist`` (not modified), so :math:`\Phi` depends on ``x`` alone. With ``origin``
    (a function of ``x`` giving the compression at t = 0, for mechanics whose start compression
    is a state) the Jenkins forces of ``hist`` are taken at that compression, so that they do
    not jump when ``x`` moves (a slipping element would make :math:`\Phi` kinked). The first-step
    guess is carried from one evaluation to the next (``keep_step``), and :attr:`count` counts
    the periods integrated (thread-safe: the Jacobian columns run in parallel threads).
    """

    def __init__(self, P, hist, y_rest, period, stops, atol, opts, t_out, stats=None, origin=None):
        self.P, self.hist, self.y_rest, self.period, self.stops = P, hist, y_rest, period, stops
        self.origin = origin
        self.atol, self.opts, self.t_out, self.stats = atol, opts, t_out, stats
        self.nd = int(P.i[SYS_N_DYNAMIC])
        self.h = period / 50.0
        self.count = 0
        self._lock = threading.Lock()

    def __call__(self, x, record=False, keep_step=True):
        """One period from ``x`` -> (end state with the quadratures, recorded outputs or an empty array).

        ``keep_step=False`` (parallel Jacobian columns) leaves the first-step guess alone, so that
        every column starts alike and the result does not depend on timing.
        """
        return self._period(x, record, keep_step, None)

    def _period(self, x, record, keep_step, mono):
        y = self.y_rest.copy()
        y[: self.nd] = x
        y[self.nd :] = 0.0
        opts = self.opts
        hist = self.hist.copy()
        if self.origin is not None and self.P.nj:
            hist[self.P.nj] = self.origin(x)  # Jenkins forces held, relative to this start's compression
        y1, out, h_last = advance(
            self.P,
            hist,
            y,
            0.0,
            self.period,
            opts.rtol,
            self.atol,
            self.h,
            self.period / 4.0,
            self.stops,
            t_out=self.t_out if record else None,
            max_steps=opts.max_steps,
            method=opts.method,
            stats=self.stats,
            mono=mono,
        )
        with self._lock:
            self.count += 1
            if keep_step:
                self.h = h_last
        return y1, out

    def linearized(self, x, sc):
        r"""One recorded period from ``x`` with its Jacobian -> (end state, outputs, :math:`\partial\Phi/\partial x - I` scaled by ``sc``).

        The Jacobian is the monodromy matrix of the variational equation integrated along the
        period (:func:`~airspring.numerics.linalg.propagate_variational`), in the variables
        :math:`x_j / s_j` like the finite-difference one of :meth:`jacobian`.
        """
        mono = np.eye(self.nd)
        y1, out = self._period(x, True, True, mono)
        return y1, out, mono * (sc[None, :] / sc[:, None]) - np.eye(self.nd)

    def jacobian(self, x, fx, sc):
        r""":math:`\partial\Phi/\partial x - I` in the variables scaled by ``sc``, by forward differences.

        One period integration per column; the compiled integrator releases the GIL, so the
        columns run in parallel threads (:func:`set_jacobian_threads`).
        """
        nd = self.nd

        def column(j):
            xp = x.copy()
            xp[j] += FD_STEP * sc[j]
            return (self(xp, keep_step=False)[0][:nd] - fx) / FD_STEP / sc

        if _threads["n"] > 1:
            with ThreadPoolExecutor(min(_threads["n"], nd)) as pool:
                cols = list(pool.map(column, range(nd)))
        else:
            cols = [column(j) for j in range(nd)]
        return np.column_stack(cols) - np.eye(nd)


@dataclass
class _Constraints:
    r"""Conserved quantities of the map, per strut: its gas mass (always) and its internal energy (no heat exchange).

    ``groups``: per strut ``(masses, energies, adiabatic)`` (slices of the dynamic states and whether it
    exchanges no heat). Their first rows of the Newton system are replaced by :math:`\sum_i m_i = M_s` (and
    :math:`\sum_i U_i = U_s`); the residual leaves them out (:meth:`residual`).
    """

    groups: tuple
    nd: int
    m_totals: tuple
    u_totals: tuple
    sc: np.ndarray

    def __post_init__(self):
        skip = set()
        for m, u, adiabatic in self.groups:
            skip.add(m.start)
            if adiabatic:
                skip.add(u.start)
        #: the rows the residual is measured on (not replaced by a conservation row)
        self.keep = np.array([k for k in range(self.nd) if k not in skip], int)
        #: the states that must stay positive (every chamber's mass and energy)
        self.positive = np.concatenate(
            [np.r_[np.arange(m.start, m.stop), np.arange(u.start, u.stop)] for m, u, _ in self.groups]
        )

    def residual(self, x, fx):
        """Scaled residual :math:`(\\Phi(x) - x)/s` and its largest entry outside the replaced rows."""
        r = (fx - x) / self.sc
        keep = self.keep
        return r, (float(np.max(np.abs(r[keep]))) if len(keep) else 0.0)

    def system(self, jac, r, x):
        """The Newton system ``a dx = b`` (scaled ``dx``) with the conservation rows."""
        sc = self.sc
        a = jac.copy()
        b = -r.copy()
        for (m, u, adiabatic), mt, ut in zip(self.groups, self.m_totals, self.u_totals):
            a[m.start, :] = 0.0
            a[m.start, m] = sc[m] / mt
            b[m.start] = (mt - x[m].sum()) / mt
            if adiabatic:
                a[u.start, :] = 0.0
                a[u.start, u] = sc[u] / ut
                b[u.start] = (ut - x[u].sum()) / ut
        return a, b


def periodic_steady_state(
    P, hist, y_rest, period, stops, scales, opts, t_out, x_guess=None, stats=None, origin=None, struts=None
):
    """Newton shooting on the one-period map (:class:`PeriodMap`) with its variational Jacobian.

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
    t_out : ndarray
        Output times of the recorded period.
    x_guess : ndarray, optional
        Warm start: the periodic state of a neighbouring sweep point.
    origin : callable, optional
        Compression [m] at t = 0 as a function of the dynamic states (:class:`PeriodMap`).
    struts : sequence of (slice, slice, bool), optional
        Per strut its masses and energies in the state and whether it exchanges no heat (a
        :class:`~airspring.numerics.kernels.System`'s struts); default the one strut of ``P``.
    """
    nd = int(P.i[SYS_N_DYNAMIC])
    if struts is None:
        lay = P.layout
        struts = ((lay["mass"], lay["energy"], P.heat_exchange == 0.0),)
    struts = tuple(struts)
    phi = PeriodMap(P, hist, y_rest, period, stops, opts.atol * scales, opts, t_out, stats, origin)
    con = _Constraints(
        struts,
        nd,
        tuple(y_rest[m].sum() for m, _, _ in struts),
        tuple(y_rest[u].sum() for _, u, _ in struts),
        scales[:nd],
    )
    x = y_rest[:nd].copy() if x_guess is None else np.array(x_guess, float)
    if x_guess is None:
        for _ in range(opts.warmup_cycles):
            x = phi(x)[0][:nd]
    for (_, u, adiabatic), ut in zip(struts, con.u_totals):
        if adiabatic:
            x[u] *= ut / x[u].sum()
    y_end, out, jac = phi.linearized(x, scales[:nd])
    r, res = con.residual(x, y_end[:nd])
    x, res, it, jac, y_end, out = _newton(phi, con, x, r, res, y_end, out, jac, opts)
    drift = float(sum(y_end[u].sum() - x[u].sum() for _, u, adiabatic in struts if adiabatic))
    return ShootingResult(
        x=x,
        converged=res <= opts.shooting_tol,
        residual=res,
        iterations=it,
        energy_drift=drift,
        jacobian=jac,
        y_end=y_end,
        out=out,
        periods=phi.count,
    )


def _newton(phi, con, x, r, res, y_end, out, jac, opts):
    r"""Newton steps on the variational Jacobian with a backtracking line search -> (x, res, iterations, jac, y_end, out).

    Converged when the residual is within ``opts.shooting_tol``. With a slow thermal mode (a
    Floquet multiplier :math:`\mu` near 1) a small residual can leave the state :math:`1/(1-\mu)`
    times farther off, so the iteration goes on while the Newton step (the estimated distance to
    the periodic state, in the state scales) exceeds the tolerance and a step still lowers the
    residual; where it no longer does, the residual is at the integration's noise floor and the
    state is kept. Every trial point is integrated with its Jacobian (:meth:`PeriodMap.linearized`),
    so an accepted step brings the Jacobian of the next one. Where no step length reduces a residual
    above the tolerance the Jacobian is formed by finite differences about the current point (friction
    elements switch at state-dependent times, which the variational equation does not see); a
    failure on that one too is the integration noise floor and ends the iteration.
    """
    nd, sc, positive = con.nd, con.sc, con.positive
    finite_difference = False  # jac is the finite-difference Jacobian at the current x
    it = 0
    while it < opts.max_newton:
        a, b = con.system(jac, r, x)
        try:
            dx_s = np.linalg.solve(a, b)
        except np.linalg.LinAlgError:
            dx_s = None
        if res <= opts.shooting_tol and dx_s is not None and np.max(np.abs(dx_s)) <= opts.shooting_tol:
            break
        it += 1
        accepted = False
        lam = 1.0
        polish = res <= opts.shooting_tol  # converged; one full step toward the estimated state, if it helps
        for _ in range(0 if dx_s is None else 1 if polish else 5):
            xn = x + lam * dx_s * sc
            if np.all(xn[positive] > 0):
                yn, outn, jn = phi.linearized(xn, sc)
                rn, resn = con.residual(xn, yn[:nd])
                if resn < res:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            if finite_difference or polish:
                break  # no gain from polishing, or none even on a finite-difference Jacobian: the noise floor
            jac, finite_difference = phi.jacobian(x, y_end[:nd], sc), True
            continue
        x, r, res, y_end, out, jac, finite_difference = xn, rn, resn, yn, outn, jn, False
    return x, res, it, jac, y_end, out
