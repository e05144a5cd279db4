r"""Characteristics of an LFD under harmonic excitation (paper section 3.2, eq. (18), Figure 5).

:func:`characterize` drives the model with :math:`z = z_{off} + \hat z \sin(2\pi f t)` and returns
a :class:`HarmonicResult`: dynamic stiffness, dissipated energy and loss angle of the total
force and of its gas and bellows parts, the force loop and the mean gas temperatures.

Two protocols (MODEL.md): ``"periodic"`` (default) is the true periodic steady state,
including the thermal balance of dissipation against wall heat transfer, found by Newton
shooting; ``"cycles"`` is the rig protocol "N cycles from rest", whose last cycle is reported
with its cycle-to-cycle change. Every result says which it is and whether it converged.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..excitation import Harmonic
from ..numerics.kernels import output_fields, pack, update_jenkins
from ..numerics.shooting import periodic_steady_state
from ..numerics.solve import Stats, advance, rest_state, state_scales
from .history import HistoryResult
from .loops import loop_characteristics

PROTOCOLS = ("periodic", "cycles")
#: "cycles" protocol: the last cycle counts as settled when c_dyn changed less than this over it
CYCLE_TOL = 1e-3


@dataclass(kw_only=True)
class HarmonicResult(HistoryResult):
    r"""One harmonic operating point: the force history of one period with its characteristics.

    Attributes (SI): ``cdyn`` [N/m], ``wd`` [J], ``loss_angle`` [rad] of the total force;
    ``cdyn_gas``, ``wd_gas``, ``loss_angle_gas`` and ``cdyn_elements``, ``wd_elements`` of
    its parts; ``mean_temperature`` [K] per chamber over the cycle; ``converged`` and
    ``residual`` (relative residual of the periodic map, or the relative change of c_dyn
    over the last cycle for the ``"cycles"`` protocol); the loop ``time`` [s], ``z`` [m],
    ``force``, ``force_gas``, ``force_elements`` [N], ``pressure`` [Pa] and
    ``temperature`` [K] (arrays over one period).
    """

    amplitude: float
    frequency: float
    offset: float
    protocol: str
    cdyn: float
    wd: float
    loss_angle: float
    cdyn_gas: float
    wd_gas: float
    loss_angle_gas: float
    cdyn_elements: float
    wd_elements: float
    mean_temperature: np.ndarray
    converged: bool
    residual: float
    iterations: int
    energy_drift: float
    wd_loop: float = 0.0
    state: np.ndarray = field(default=None, repr=False)
    jacobian: np.ndarray = field(default=None, repr=False)
    periods: int = 0

    def summary(self) -> dict:
        """Scalar characteristics with units in the keys (engineering units)."""
        d = {"amplitude_mm": self.amplitude * 1e3, "frequency_hz": self.frequency,
             "cdyn_n_per_mm": self.cdyn * 1e-3, "wd_j": self.wd,
             "loss_angle_deg": np.degrees(self.loss_angle),
             "cdyn_gas_n_per_mm": self.cdyn_gas * 1e-3, "wd_gas_j": self.wd_gas,
             "cdyn_elements_n_per_mm": self.cdyn_elements * 1e-3, "wd_elements_j": self.wd_elements,
             "converged": bool(self.converged), "residual": self.residual, "protocol": self.protocol}
        for name, t in zip(self.chamber_names, self.mean_temperature):
            d[f"t_mean_{name}_k"] = float(t)
        return d

    def plot(self, path=None, **kw):
        """Figure 5 of the paper: force and displacement over time, and the hysteresis loop."""
        from ..plotting import plot_loop
        return plot_loop(self, path=path, **kw)


def prime_jenkins(P, offset, amplitude):
    """Jenkins histories at t = 0 of the periodic loop of :math:`z = z_{off} + \\hat z\\sin\\omega t`.

    One exact pre-cycle from the unstressed state (z: offset -> top -> bottom -> offset) puts
    every Jenkins element on its periodic (Masing) loop.
    """
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = offset
    for z in (offset + amplitude, offset - amplitude, offset):
        update_jenkins(z, P.f, P.i, hist)
    return hist


def characterize(model, amplitude, frequency, offset=0.0, protocol="periodic", cycles=20, samples=200,
                 x_guess=None, jac_guess=None) -> HarmonicResult:
    """Characteristics of ``model`` driven harmonically.

    Parameters
    ----------
    model : LFD
    amplitude : float
        :math:`\\hat z` [m].
    frequency : float
        [Hz].
    offset : float
        Static compression [m]; the gas starts from rest, isothermally preloaded to it.
    protocol : {"periodic", "cycles"}
        Periodic steady state (default), or ``cycles`` cycles from rest (test-rig protocol).
    cycles : int
        Number of cycles from rest for ``protocol="cycles"``.
    samples : int
        Samples of the recorded period.
    x_guess, jac_guess : ndarray, optional
        Periodic state and shooting Jacobian of a neighbouring point (warm start).
    """
    if protocol not in PROTOCOLS:
        import difflib
        close = difflib.get_close_matches(str(protocol), PROTOCOLS, n=1)
        raise ValueError(f"protocol = {protocol!r}: expected one of {PROTOCOLS}"
                         + (f"; did you mean {close[0]!r}?" if close else ""))
    exc = Harmonic(amplitude, frequency, offset)
    model.check_stroke(*exc.range)
    P = pack(model, exc)
    lay = P.layout
    opts = model.solver
    scales = state_scales(model, P, amplitude)
    atol = opts.atol * scales
    y_rest = rest_state(model, P)
    T = exc.period
    stats = Stats()
    t_out = np.arange(samples) * T / samples
    jac = None
    if protocol == "periodic":
        hist0 = prime_jenkins(P, offset, amplitude)
        sh = periodic_steady_state(P, hist0, y_rest, T, exc.stops(0.0, T), scales, opts, t_out,
                                   x_guess, jac_guess, stats)
        if not sh.converged and x_guess is not None:  # a misleading warm start: start again from rest
            sh = periodic_steady_state(P, hist0, y_rest, T, exc.stops(0.0, T), scales, opts, t_out,
                                       stats=stats)
        y_start, converged, residual, iters, drift = sh.x, sh.converged, sh.residual, sh.iterations, sh.energy_drift
        y_end, out, jac, periods = sh.y_end, sh.out, sh.jacobian, sh.periods
        t_begin = 0.0
    else:
        cycles = int(cycles)
        if cycles < 2:
            raise ValueError(f"cycles = {cycles}: expected at least 2 cycles from rest")
        hist = np.zeros(P.nj + 1)
        hist[P.nj] = offset
        t_begin = (cycles - 1) * T
        t_rec = np.concatenate(((cycles - 2) * T + t_out, t_begin + t_out))
        y_end, both, _ = advance(P, hist, y_rest, 0.0, cycles * T, opts.rtol, atol, T / 50, T / 4,
                                 exc.stops(0.0, cycles * T), t_out=t_rec, max_steps=opts.max_steps, stats=stats)
        out_prev, out = both[:samples], both[samples:]
        y_start, drift, iters, periods = None, 0.0, 0, cycles
    cols = output_fields(out, P.n)
    z, zdot = cols["z"], cols.pop("zdot")
    total = loop_characteristics(z, cols["force"], zdot * T, amplitude)
    gas = loop_characteristics(z, cols["force_gas"], zdot * T, amplitude)
    elem = loop_characteristics(z, cols["force_elements"], zdot * T, amplitude)
    if protocol == "cycles":
        p = output_fields(out_prev, P.n)
        prev = loop_characteristics(p["z"], p["force"], p["zdot"] * T, amplitude)
        residual = abs(total.cdyn - prev.cdyn) / abs(total.cdyn)
        converged = residual <= CYCLE_TOL
        wd_gas, wd_el = gas.wd, elem.wd  # the quadratures ran from rest: the last cycle from its samples
    else:
        wd_gas, wd_el = float(y_end[lay["w_gas"]]), float(y_end[lay["w_elements"]])
    return HarmonicResult(
        amplitude=amplitude, frequency=frequency, offset=offset, protocol=protocol,
        cdyn=total.cdyn, wd=wd_gas + wd_el, loss_angle=total.loss_angle,
        cdyn_gas=gas.cdyn, wd_gas=wd_gas, loss_angle_gas=gas.loss_angle,
        cdyn_elements=elem.cdyn, wd_elements=wd_el,
        mean_temperature=cols["temperature"].mean(axis=0), converged=bool(converged),
        residual=float(residual), iterations=iters, energy_drift=drift, chamber_names=model.chamber_names,
        time=t_out, **cols, wd_loop=total.wd,
        state=None if y_start is None else y_start.copy(), jacobian=jac, steps=stats.accepted, periods=periods)
