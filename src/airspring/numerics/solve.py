"""Thin Python layer over the compiled integrator: rest state, tolerances, one call per interval."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from ._entry import integrator
from ._slots import SYS_MODE, SYS_N_DYNAMIC
from .kernels import KernelParams, filter_scales, level_scales, output_count
from .rosenbrock import METHODS, OK

__all__ = ["IntegrationError", "Stats", "rest_state", "state_scales", "advance", "DEFAULT_METHOD"]

#: the method of ``SolverOptions.method = "auto"`` (a ride chooses its own: :data:`airspring.vehicle.RIDE_METHOD`)
DEFAULT_METHOD = "rodas4"

_STATUS = {1: "too many steps", 2: "step size underflow (the solution may have left the physical range)"}


class IntegrationError(RuntimeError):
    """The integrator could not advance the solution."""


@dataclass
class Stats:
    """Integrator effort, summed over calls (thread-safe)."""

    accepted: int = 0
    rejected: int = 0
    rhs_evaluations: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)

    def add(self, acc, rej, nfev):
        with self._lock:
            self.accepted += int(acc)
            self.rejected += int(rej)
            self.rhs_evaluations += int(nfev)


def rest_state(model, P: KernelParams) -> np.ndarray:
    """State at rest: every chamber at p0, T0 at z = 0 (mass), same mass and T0 at any offset; no stress in the bellows,
    heat-law states zero (no boundary layer), walls that store heat at T0 and controlled valves at their off area."""
    lay = P.layout
    y = np.zeros(lay["size"])
    m = model.initial_masses()
    y[lay["mass"]] = m
    y[lay["energy"]] = m * model.gas.cv * model.initial_temperature
    y[lay["wall"]] = model.initial_temperature  # walls that store heat start at the gas's temperature
    y[lay["control"]] = [c.off_area for c in model.controls]  # controlled valves at their off area
    y[lay["level"]] = 0.0  # a level controller's filtered height at z = 0, nothing fed yet
    return y


def state_scales(model, P: KernelParams, length_scale: float = 1e-3) -> np.ndarray:
    """Typical magnitude of every state, for absolute tolerances and finite-difference steps.

    Masses and energies: their values at rest. Maxwell branch forces: the force the LFD
    carries (the static force, or the branches' stiffness times ``length_scale`` [m] if larger),
    so that their absolute tolerance matches the precision of the total force. Mechanical
    states as the mechanics declares them (:meth:`~airspring.numerics.mechanics.MechanicsSpec.scales`):
    positions ``length_scale``, velocities that at 10 Hz. Heat-law states and wall temperatures [K]: the
    initial temperature. Controlled valve areas: the larger of their on and off areas. A level controller's
    states: :func:`~airspring.numerics.kernels.level_scales`. Quadratures: the internal energy.
    """
    lay = P.layout
    s = np.empty(lay["size"])
    m = model.initial_masses()
    u = m * model.gas.cv * model.initial_temperature
    s[lay["mass"]] = m.sum() / P.n
    s[lay["energy"]] = u.sum() / P.n
    branches = sum(abs(c) for c, _ in model.primitives.maxwell) * length_scale
    s[lay["maxwell"]] = max(abs(model.static_force(0.0)), branches, 1.0)
    s[lay["heat"]] = model.initial_temperature  # temperatures [K]
    s[lay["wall"]] = model.initial_temperature
    s[lay["control"]] = [max(c.on_area, c.off_area) for c in model.controls]  # valve areas [m^2]
    s[lay["level"]] = level_scales(model, length_scale)  # a level controller's height, air mass, enthalpy
    s[lay["filter"]] = filter_scales(model)  # band-pass states: the threshold [m/s] and what it sets
    s[lay["mechanics"]] = P.mechanics.scales(length_scale)  # positions [m], velocities [m/s]
    s[lay["n_dynamic"] :] = u.sum()
    return s


def advance(
    P,
    hist,
    y0,
    t0,
    t1,
    rtol,
    atol,
    h0,
    hmax,
    tstops,
    t_out=None,
    max_steps=2_000_000,
    stats=None,
    mono=None,
    switches=True,
    method="auto",
    n_outputs=None,
):
    r"""Integrate from t0 to t1; returns (y1, out, h_last). Raises :class:`IntegrationError` on failure.

    ``mono``: an ``(n_dynamic, n_dynamic)`` array, multiplied in place by the linearized flow
    :math:`\partial y(t_1)/\partial y(t_0)` of the dynamic states (start it at the identity for the
    monodromy matrix of a period; :func:`~airspring.numerics.linalg.propagate_variational`).
    ``switches=False``: no step lands on the valve laws' kinks (the integrator's ``switches``; for tests).
    ``method``: a key of :data:`~airspring.numerics.rosenbrock.METHODS` or ``"auto"`` (:data:`DEFAULT_METHOD`;
    ``SolverOptions.method``). ``n_outputs``: columns of an output row (default
    :func:`~airspring.numerics.kernels.output_count` of ``P``).
    """
    if t_out is None:
        t_out = np.zeros(0)
    if mono is None:
        mono = np.zeros((0, 0))
    columns = output_count(P) if n_outputs is None else int(n_outputs)
    out = np.empty((len(t_out), columns))
    method = DEFAULT_METHOD if method == "auto" else method
    integrate = integrator(int(P.i[SYS_MODE]), method)  # compiled for this mechanics and method only
    status, y, h, acc, rej, nfev = integrate(
        P,
        hist,
        y0,
        float(t0),
        float(t1),
        float(rtol),
        atol,
        float(h0),
        float(hmax),
        int(P.i[SYS_N_DYNAMIC]),
        np.asarray(tstops, float),
        np.asarray(t_out, float),
        out,
        int(max_steps),
        mono,
        METHODS[method],
        True,
        bool(switches),
    )
    if stats is not None:
        stats.add(acc, rej, nfev)
    if status != OK:
        raise IntegrationError(
            f"integration stopped at the interval [{t0:.6g}, {t1:.6g}] s: {_STATUS.get(status, status)}"
        )
    return y, out, h
