r"""Characteristics of an LFD under harmonic excitation (paper section 3.2, eq. (18), Figure 5).

:func:`characterize` drives the model with :math:`z = z_{off} + \hat z \sin(2\pi f t)` and returns
a :class:`HarmonicResult`: dynamic stiffness, dissipated energy and loss angle of the total
force and of its gas and bellows parts, the force loop and the mean gas temperatures.

Three protocols (docs/model.md, section 8): ``"periodic"`` (default) is the true periodic steady state,
including the thermal balance of dissipation against wall heat transfer, found by Newton
shooting; ``"cycles"`` is the rig protocol "N cycles from rest", whose last cycle is reported
with its cycle-to-cycle change; ``"fixed_energy"`` (a model without heat exchange only) is the
cycle whose states repeat except the gas's total energy, held at its value at rest: the state
about which the linear theory is taken (docs/model.md, section 9), not a periodic state -- the
gas gains the dissipated work every cycle (``energy_drift``, and the ``balance`` says so). Every
result says which it is, whether it converged and whether it is physically valid
(:func:`~airspring.analysis.thermal.check_validity`); where the periodic state is not found or not valid it
carries the thermal balance of the point (:func:`~airspring.analysis.thermal.thermal_balance`), and where that
balance says a plausible periodic state exists but Newton failed from rest, it is found by continuation
(:func:`~airspring.analysis.continuation.rescue`). Every periodic state is held to its own cycle
energy balance (:mod:`~airspring.analysis.energy`: the work done on the gas over the period equals
the heat it lost); one that misses it is not converged, and where a group of chambers dissipates
without a heat path no periodic state is looked for (:class:`~airspring.analysis.energy.NoPeriodicState`).

The code has one function per way of finding the cycle (``_periodic``, also for ``"fixed_energy"``;
``_cycles``), each handing its recorded
period to one builder of the characteristics and their validity (``_result``).
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..excitation import Harmonic
from ..io.arguments import real_number, require_model, whole_number
from ..numerics.kernels import output_fields, pack, update_jenkins
from ..numerics.shooting import periodic_steady_state
from ..numerics.solve import IntegrationError, Stats, advance, rest_state, state_scales
from .continuation import rescue
from .energy import CycleBalance, check_heat_path, gain_balance, period_balance, volume_work_scale
from .history import HistoryResult
from .loops import loop_characteristics
from .thermal import MAX_TEMPERATURE, ThermalBalance, check_validity, thermal_balance, wd_roundoff

if TYPE_CHECKING:
    from ..model import LFD

__all__ = [
    "PROTOCOLS",
    "CYCLE_TOL",
    "MIN_SAMPLES",
    "HarmonicResult",
    "characterize",
    "prime_jenkins",
    "temperature_bound",
]

PROTOCOLS = ("periodic", "cycles", "fixed_energy")
#: "cycles" protocol: the last cycle counts as settled when c_dyn changed less than this over it
CYCLE_TOL = 1e-3
#: "cycles" protocol: cycles from rest when none are given
DEFAULT_CYCLES = 20
#: fewest samples of the recorded period (``characterize(samples=...)``): the loop's DFT and its extremes
MIN_SAMPLES = 16


@dataclass(kw_only=True)
class HarmonicResult(HistoryResult):
    r"""One harmonic operating point: the force history of one period with its characteristics (SI).

    Attributes
    ----------
    amplitude, offset : float
        The compression :math:`z = offset + amplitude \sin 2\pi f t` [m].
    frequency : float
        [Hz].
    protocol : {"periodic", "cycles", "fixed_energy"}
        How the cycle was found (module docstring).
    cdyn, wd, loss_angle : float
        c_dyn [N/m], W_d [J] and loss angle [rad] of the total force (eq. (18)).
    cdyn_gas, wd_gas, loss_angle_gas : float
        The same of the gas force.
    cdyn_elements, wd_elements : float
        c_dyn [N/m] and W_d [J] of the bellows elements.
    mean_temperature : ndarray
        Mean gas temperature per chamber over the cycle [K] (``mean_wall_temperature``: that of the walls,
        the ambient where a wall is held there).
    converged : bool
        The periodic state was found (and closes its cycle energy balance), or for ``"cycles"`` the
        last cycle changed c_dyn by less than its tolerance.
    residual : float
        Relative residual of the periodic map, or the relative change of c_dyn over the last cycle
        for the ``"cycles"`` protocol.
    iterations : int
        Newton iterations of the shooting (0 for ``"cycles"``).
    energy_drift : float
        Energy the gas gains per cycle [J] (``"fixed_energy"``: the dissipated work stays in the gas).
    wd_loop : float
        W_d [J] of the sampled force loop (a check of ``wd``, which comes from the quadratures).
    state, jacobian : ndarray, optional
        The state at the start of the period and the period map's Jacobian (warm starts).
    periods : int
        Periods integrated.
    valid : bool
        The state is physically possible.
    validity : str
        Why not: a temperature, pressure or mass that cannot be physical, a negative W_d, a mean gas
        temperature above ``max_temperature``; empty when valid.
    max_temperature : float
        Largest plausible mean gas temperature [K].
    thermal : ThermalBalance, optional
        Estimated when the periodic state was not found or is not valid (else None).
    continuation : str
        How a failed shooting was rescued (empty if it was not needed).
    balance : CycleBalance, optional
        The cycle energy balance (:class:`~airspring.analysis.energy.CycleBalance`; a periodic state
        that misses it is not converged; for the ``"cycles"`` protocol the energy the gas gained over
        the last cycle, for information).
    time, z, force, ... : ndarray
        As :class:`~airspring.analysis.history.HistoryResult`, over one period.

    Examples
    --------
    >>> import math
    >>> import airspring as asp
    >>> r = asp.characterize(asp.load_config("examples/lfd_2chamber.toml"), 1e-3, 2.0)
    >>> r.converged, r.valid, r.protocol
    (True, True, 'periodic')
    >>> round(r.cdyn * 1e-3, 1), round(r.wd, 4), round(abs(r.wd_loop / r.wd - 1), 4)   # N/mm, J, loop check
    (175.6, 0.4349, 0.0)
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
    state: np.ndarray | None = field(default=None, repr=False)
    jacobian: np.ndarray | None = field(default=None, repr=False)
    periods: int = 0
    valid: bool = True
    validity: str = ""
    max_temperature: float = MAX_TEMPERATURE
    thermal: ThermalBalance | None = field(default=None, repr=False)
    continuation: str = ""
    balance: CycleBalance | None = field(default=None, repr=False)

    @property
    def mean_wall_temperature(self) -> np.ndarray:
        """Wall temperature [K] per chamber averaged over the recorded period."""
        if self.wall_temperature is None:
            raise ValueError("this result has no wall temperatures")
        return self.wall_temperature.mean(axis=0)

    @property
    def balance_residual(self) -> float:
        """Relative residual of the cycle energy balance (NaN where none was formed)."""
        return float("nan") if self.balance is None else self.balance.residual

    @property
    def ok(self) -> bool:
        """Converged and physically valid: a number that can be shown without a warning."""
        return bool(self.converged and self.valid)

    def warning(self) -> str:
        """Why the characteristics must not be taken at face value (empty when :attr:`ok`)."""
        parts = []
        if not self.converged:
            parts.append(f"not converged (residual {self.residual:.3g})")
            if self.protocol == "periodic" and self.balance is not None and not self.balance.ok:
                parts.append(self.balance.text())
        if not self.valid:
            parts.append(f"not valid: {self.validity}")
        if parts and self.thermal is not None:
            parts.append(self.thermal.text())
        return "; ".join(parts)

    def summary(self) -> dict:
        """Scalar characteristics with units in the keys (engineering units)."""
        d = {
            "amplitude_mm": self.amplitude * 1e3,
            "frequency_hz": self.frequency,
            "cdyn_n_per_mm": self.cdyn * 1e-3,
            "wd_j": self.wd,
            "loss_angle_deg": np.degrees(self.loss_angle),
            "cdyn_gas_n_per_mm": self.cdyn_gas * 1e-3,
            "wd_gas_j": self.wd_gas,
            "cdyn_elements_n_per_mm": self.cdyn_elements * 1e-3,
            "wd_elements_j": self.wd_elements,
            "converged": bool(self.converged),
            "valid": bool(self.valid),
            "validity": self.validity,
            "residual": self.residual,
            "protocol": self.protocol,
        }
        if self.balance is not None:
            d.update(self.balance.summary())
        for name, t in zip(self.chamber_names, self.mean_temperature):
            d[f"t_mean_{name}_k"] = float(t)
        if self.thermal is not None:
            d.update(self.thermal.summary())
        if self.continuation:
            d["continuation"] = self.continuation
        return d

    def plot(self, path=None, **kw):
        """Figure 5 of the paper: force and displacement over time, and the hysteresis loop.

        The title says when the result did not converge or is not valid.
        """
        from ..plotting import plot_loop

        if not self.ok and kw.get("title") is None:
            status = {"periodic": "periodic steady state", "cycles": "cycles from rest"}.get(
                self.protocol, "fixed-energy cycle"
            )
            flags = [t for t, bad in (("NOT converged", not self.converged), ("NOT VALID", not self.valid)) if bad]
            kw["title"] = (
                f"{self.amplitude * 1e3:g} mm at {self.frequency:g} Hz ({status}, {', '.join(flags)}: "
                f"not a usable result)"
            )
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


# -- inputs ----------------------------------------------------------------------------------


def _quantity(value, name, unit, what):
    """A float in SI from a number (already SI) or a pint quantity / string with units; TypeError otherwise."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, str) or hasattr(value, "units"):
        from ..io.quantities import parse_quantity

        return parse_quantity(value, unit, key=name)
    example = {"m": "1 mm", "Hz": "2 Hz", "K": "150 degC"}[unit]
    raise TypeError(
        f"{name} = {value!r}: expected {what} -- a number in SI units [{unit}] or a quantity with "
        f"units such as {example!r}"
        + ("" if unit == "K" else " (one operating point; use airspring.sweep for several)")
    )


def _inputs(amplitude, frequency, offset):
    a = _quantity(amplitude, "amplitude", "m", "an amplitude")
    f = _quantity(frequency, "frequency", "Hz", "a frequency")
    off = _quantity(offset, "offset", "m", "a static compression")
    if not np.isfinite(off):
        raise ValueError(f"offset = {off!r} m: expected a finite static compression")
    return a, f, off


def temperature_bound(value) -> float:
    """``max_temperature`` [K]: a number (K) or a quantity (``"150 degC"``), finite and above 0 K."""
    t = _quantity(value, "max_temperature", "K", "a temperature")
    return real_number(t, "max_temperature", "K", minimum=0.0)


def _check_protocol(protocol, cycles):
    """The protocol name, and the number of cycles from rest (None for the periodic state)."""
    if protocol not in PROTOCOLS:
        import difflib

        close = difflib.get_close_matches(str(protocol), PROTOCOLS, n=1)
        raise ValueError(
            f"protocol = {protocol!r}: expected one of {PROTOCOLS}" + (f"; did you mean {close[0]!r}?" if close else "")
        )
    if protocol != "cycles":
        if cycles is not None:
            raise ValueError(
                f"cycles = {cycles!r} applies to protocol='cycles' (N cycles from rest); the "
                f"protocol {protocol!r} takes no number of cycles: pass protocol='cycles' or drop cycles"
            )
        return None
    if cycles is None:
        return DEFAULT_CYCLES
    whole = isinstance(cycles, numbers.Integral) or (isinstance(cycles, numbers.Real) and float(cycles).is_integer())
    if isinstance(cycles, bool) or not whole or cycles < 2:
        raise ValueError(f"cycles = {cycles!r}: expected a whole number of at least 2 cycles from rest")
    return int(cycles)


# -- the protocols ---------------------------------------------------------------------------


@dataclass
class _Run:
    """What a protocol hands to the characteristics builder: the recorded period and how it was reached."""

    out: np.ndarray  # outputs over the recorded period (samples x fields)
    converged: bool
    residual: float
    wd_gas: float | None = None  # from the period quadratures; None: from the samples
    wd_elements: float | None = None
    iterations: int = 0
    energy_drift: float = 0.0
    state: np.ndarray | None = None
    jacobian: np.ndarray | None = None
    periods: int = 0
    masses: tuple = ()
    thermal: ThermalBalance | None = None
    continuation: str = ""
    y_end: np.ndarray | None = None  # end state with the quadratures over the period (periodic protocol)
    layout: dict | None = None  # the state layout of y_end
    energy_change: float | None = None  # the gas's energy gain over the recorded period [J] (cycles protocol)


def _setup(model, exc):
    P = pack(model, exc)
    return P, state_scales(model, P, exc.amplitude), rest_state(model, P)


class _Point:
    """One operating point for the shooting: ``shoot(x_guess)`` and ``warm(cycles)``."""

    def __init__(self, model, exc, t_out, stats):
        self.model, self.exc, self.t_out, self.stats = model, exc, t_out, stats
        self.P, self.scales, self.y_rest = _setup(model, exc)
        self.hist0 = prime_jenkins(self.P, exc.offset, exc.amplitude)
        self.error = ""  # the integrator's message of the last failed attempt

    def shoot(self, x_guess=None):
        """The :class:`~airspring.numerics.shooting.ShootingResult`; None where the integration failed."""
        T = self.exc.period
        try:
            return periodic_steady_state(
                self.P,
                self.hist0,
                self.y_rest,
                T,
                self.exc.stops(0.0, T),
                self.scales,
                self.model.solver,
                self.t_out,
                x_guess,
                self.stats,
            )
        except IntegrationError as exc:
            self.error = str(exc)
            return None

    def warm(self, cycles):
        """The dynamic states after ``cycles`` cycles from rest (None where the integration failed)."""
        opts, T = self.model.solver, self.exc.period
        try:
            y, _, _ = advance(
                self.P,
                self.hist0.copy(),
                self.y_rest,
                0.0,
                cycles * T,
                opts.rtol,
                opts.atol * self.scales,
                T / 50,
                T / 4,
                self.exc.stops(0.0, cycles * T),
                max_steps=opts.max_steps,
                method=opts.method,
                stats=self.stats,
            )
        except IntegrationError as exc:
            self.error = str(exc)
            return None
        return y[: self.P.layout["n_dynamic"]].copy()


def _from_shooting(sh, P, continuation="") -> _Run:
    lay, n = P.layout, P.n
    return _Run(
        out=sh.out,
        converged=bool(sh.converged),
        residual=float(sh.residual),
        wd_gas=float(sh.y_end[lay["w_gas"]]),
        wd_elements=float(sh.y_end[lay["w_elements"]]),
        iterations=sh.iterations,
        energy_drift=sh.energy_drift,
        state=sh.x.copy(),
        jacobian=sh.jacobian,
        periods=sh.periods,
        masses=(sh.x[:n], sh.y_end[:n]),
        continuation=continuation,
        y_end=sh.y_end,
        layout=lay,
    )


def _periodic(model, exc, t_out, stats, x_guess=None, max_temperature=MAX_TEMPERATURE) -> _Run:
    """The periodic steady state by shooting; from rest again if a warm start misled it, and by
    continuation (:func:`~airspring.analysis.continuation.rescue`) where it still fails but the
    thermal balance says a plausible periodic state exists."""
    point = _Point(model, exc, t_out, stats)
    sh = point.shoot(x_guess)
    if (sh is None or not sh.converged) and x_guess is not None:
        sh = point.shoot()
    if sh is not None and sh.converged:
        return _from_shooting(sh, point.P)
    balance = _balance(model, exc, max_temperature)
    how = ""
    if balance is not None and balance.plausible:
        rescued, how = rescue(
            lambda a: _Point(model, Harmonic(a, exc.frequency, exc.offset), t_out, stats), exc.amplitude, balance
        )
        if rescued is not None:
            sh, point = rescued
    if sh is None:
        why = balance.text() if balance is not None else "the cycles from rest failed too"
        raise IntegrationError(
            f"{exc.amplitude * 1e3:.4g} mm at {exc.frequency:.4g} Hz: no periodic state found ({point.error}); {why}"
        )
    run = _from_shooting(sh, point.P, how)
    run.thermal = balance
    return run


def _balance(model, exc, max_temperature):
    """The thermal balance of the point, None where even its cycles from rest cannot be integrated."""
    try:
        return thermal_balance(model, exc.amplitude, exc.frequency, exc.offset, max_temperature=max_temperature)
    except IntegrationError:
        return None


def _cycles(model, exc, t_out, stats, cycles) -> _Run:
    r"""The rig protocol: ``cycles`` cycles from rest; the last one is recorded with the one before.

    The gas's energy gain over the last cycle is its energy at the end less that at the first sample
    of the cycle, :math:`\sum_i p_i V_i/(\kappa - 1)`.
    """
    P, scales, y_rest = _setup(model, exc)
    opts, T, samples = model.solver, exc.period, len(t_out)
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = exc.offset
    t_rec = np.concatenate(((cycles - 2) * T + t_out, (cycles - 1) * T + t_out))
    y_end, both, _ = advance(
        P,
        hist,
        y_rest,
        0.0,
        cycles * T,
        opts.rtol,
        opts.atol * scales,
        T / 50,
        T / 4,
        exc.stops(0.0, cycles * T),
        t_out=t_rec,
        max_steps=opts.max_steps,
        method=opts.method,
        stats=stats,
    )
    out_prev, out = both[:samples], both[samples:]
    p = output_fields(out_prev, P.n)
    c = output_fields(out, P.n)
    prev = loop_characteristics(p["z"], p["force"], p["zdot"] * T, exc.amplitude)
    last = loop_characteristics(c["z"], c["force"], c["zdot"] * T, exc.amplitude)
    residual = abs(last.cdyn - prev.cdyn) / abs(last.cdyn)
    u_start = sum(c["pressure"][0, k] * ch.volume_at(c["z"][0]) for k, ch in enumerate(model.chambers))
    gained = float(y_end[P.layout["energy"]].sum() - u_start / (model.gas.kappa - 1.0))
    # the quadratures ran from rest: W_d of the last cycle comes from its samples (wd_gas None)
    return _Run(
        out=out,
        converged=bool(residual <= CYCLE_TOL),
        residual=float(residual),
        periods=cycles,
        masses=(y_end[: P.n],),
        energy_change=gained,
    )


# -- the characteristics ---------------------------------------------------------------------


def _result(model, exc, protocol, run: _Run, t_out, stats, max_temperature) -> HarmonicResult:
    """Characteristics of the recorded period of ``run``, with their validity."""
    T, a = exc.period, exc.amplitude
    cols = output_fields(run.out, model.n_chambers)
    z, zdot = cols["z"], cols.pop("zdot")
    total = loop_characteristics(z, cols["force"], zdot * T, a)
    gas = loop_characteristics(z, cols["force_gas"], zdot * T, a)
    elem = loop_characteristics(z, cols["force_elements"], zdot * T, a)
    wd_gas = gas.wd if run.wd_gas is None else run.wd_gas
    wd_el = elem.wd if run.wd_elements is None else run.wd_elements
    mean_t = cols["temperature"].mean(axis=0)
    if run.y_end is not None:
        balance = period_balance(model, run.layout, run.y_end, z, cols["pressure"], run.residual)
    else:  # the rig protocol: the energy gained over the last cycle (W_pV + Q_in by the first law)
        balance = gain_balance(run.energy_change, wd_gas + wd_el, volume_work_scale(model, z, cols["pressure"]))
    valid, why = check_validity(
        model,
        temperature=cols["temperature"],
        pressure=cols["pressure"],
        mean_temperature=mean_t,
        masses=run.masses,
        wd_parts={"": wd_gas + wd_el, "_gas": wd_gas, "_bellows": wd_el},
        roundoff=wd_roundoff(a, max(abs(total.f_max), abs(total.f_min), abs(gas.f_max), abs(gas.f_min))),
        periodic=protocol != "cycles",
        max_temperature=max_temperature,
    )
    return HarmonicResult(
        amplitude=a,
        frequency=exc.frequency,
        offset=exc.offset,
        protocol=protocol,
        cdyn=total.cdyn,
        wd=wd_gas + wd_el,
        loss_angle=total.loss_angle,
        cdyn_gas=gas.cdyn,
        wd_gas=wd_gas,
        loss_angle_gas=gas.loss_angle,
        cdyn_elements=elem.cdyn,
        wd_elements=wd_el,
        mean_temperature=mean_t,
        converged=bool(run.converged and (protocol != "periodic" or balance.ok)),
        residual=run.residual,
        iterations=run.iterations,
        energy_drift=run.energy_drift,
        chamber_names=model.chamber_names,
        time=t_out,
        **cols,
        wd_loop=total.wd,
        state=run.state,
        jacobian=run.jacobian,
        steps=stats.accepted,
        periods=run.periods,
        valid=bool(valid),
        validity=why,
        max_temperature=float(max_temperature),
        thermal=run.thermal,
        continuation=run.continuation,
        balance=balance,
        walls=model.wall_chambers,
    )


def characterize(
    model: LFD,
    amplitude: float,
    frequency: float,
    offset: float = 0.0,
    protocol: str = "periodic",
    cycles: int | None = None,
    samples: int = 200,
    x_guess: np.ndarray | None = None,
    max_temperature: float = MAX_TEMPERATURE,
) -> HarmonicResult:
    """Characteristics of ``model`` driven harmonically, with their convergence and validity.

    Parameters
    ----------
    model : LFD
    amplitude : float, str or pint.Quantity
        :math:`\\hat z` [m] (a number is SI; ``"1 mm"`` or a pint quantity is converted).
    frequency : float, str or pint.Quantity
        [Hz].
    offset : float, str or pint.Quantity
        Static compression [m]; the gas starts from rest, isothermally preloaded to it.
    protocol : {"periodic", "cycles", "fixed_energy"}
        Periodic steady state (default), ``cycles`` cycles from rest (test-rig protocol), or the
        cycle at the gas's energy at rest of a model without heat exchange (module docstring).
    cycles : int, optional
        Number of cycles from rest (>= 2, default 20); only with ``protocol="cycles"`` (a
        ValueError with the periodic protocol, which takes no number of cycles).
    samples : int
        Samples of the recorded period.
    x_guess : ndarray, optional
        Periodic state of a neighbouring point (warm start).
    max_temperature : float
        Upper bound [K] of a plausible mean gas temperature (default 423.15 K = 150 degC);
        a result above it is flagged ``valid = False``.

    Raises
    ------
    NoPeriodicState
        ``protocol="periodic"`` where a group of chambers dissipates in its valves without a heat
        path (:func:`~airspring.analysis.energy.no_periodic_state`), before any shooting.
    ValueError
        ``protocol="fixed_energy"`` on a model with heat exchange (its energy is not conserved).

    Returns
    -------
    HarmonicResult
        ``converged``/``residual`` and ``valid``/``validity`` say whether the numbers can be
        used (:attr:`HarmonicResult.ok`, :meth:`HarmonicResult.warning`). Where the periodic
        state is not found or not valid, ``thermal`` holds the thermal-balance diagnosis
        (:func:`~airspring.analysis.thermal.thermal_balance`).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.characterize(model, "1 mm", "2 Hz")
    >>> r.converged, r.valid, round(r.cdyn * 1e-3)
    (True, True, 176)
    """
    require_model(model)
    amplitude, frequency, offset = _inputs(amplitude, frequency, offset)
    cycles = _check_protocol(protocol, cycles)
    samples = whole_number(samples, "samples", MIN_SAMPLES)
    max_temperature = temperature_bound(max_temperature)
    exc = Harmonic(amplitude, frequency, offset)
    model.check_stroke(*exc.range)
    t_out = np.arange(samples) * exc.period / samples
    stats = Stats()
    if protocol == "periodic":
        check_heat_path(model)  # no periodic state to look for: say so before any shooting
    elif protocol == "fixed_energy" and model.exchanges_heat:
        raise ValueError(
            f"protocol = 'fixed_energy' holds the gas's energy at rest, which needs a model without heat "
            f"exchange; this one exchanges {model.heat_conductance():.4g} W/K with the ambient: "
            f"use protocol='periodic'"
        )
    if protocol == "cycles":
        run = _cycles(model, exc, t_out, stats, cycles)
    else:
        run = _periodic(model, exc, t_out, stats, x_guess, max_temperature)
    r = _result(model, exc, protocol, run, t_out, stats, max_temperature)
    if r.thermal is None and not r.ok:
        r.thermal = _balance(model, exc, max_temperature)
    return r
