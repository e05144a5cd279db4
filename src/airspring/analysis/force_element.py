r"""The LFD as a force element stepped by an outside master (co-simulation, an FMU, a vehicle code).

:class:`ForceElement` advances the compiled model from one communication point to the next:
the master gives the compression ``z`` [m] and its rate ``zdot`` [m/s] at the end of the step,
the element integrates with its own stiff solver and step control (the compiled Rodas4 of
:mod:`airspring.numerics.rosenbrock`) and returns the force and the observables there. Across
the step the input is the cubic Hermite segment through :math:`(z_0, \dot z_0)` at :math:`t_0`
and :math:`(z_1, \dot z_1)` at :math:`t_1` (:class:`~airspring.excitation.Hermite`), so the
compression seen by the gas and the bellows is continuously differentiable across communication
points; its turning points inside a step are integrator stops, so the Jenkins elements (updated
exactly at every accepted step) stay exact. Between calls the state is kept: gas masses and
energies, Maxwell branch forces, Jenkins histories, the last step size.

:meth:`ForceElement.state` / :meth:`ForceElement.restore` (and :meth:`to_bytes` /
:meth:`from_bytes`) copy and reinstate all of it, so a master can roll a step back and redo it:
the redone step reproduces the first bit for bit.

Sign convention (docs/model.md): ``z > 0`` compresses the spring, ``F > 0`` pushes back.

All the code that touches the kernels' packed layout is in this module
(:func:`_set_segment`: the excitation's slots ``SYS_EXCITATION_TIMES``, ``SYS_EXCITATION_COEFFICIENTS``
of :mod:`airspring.numerics.blocks`): the model is packed once (:func:`~airspring.numerics.kernels.pack`
costs about a millisecond), and each step only rewrites the eight excitation coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..excitation import Hermite
from ..numerics import _slots
from ..numerics.kernels import output_fields, pack
from ..numerics.solve import IntegrationError, Stats, advance, rest_state, state_scales
from ..physics.valves import PARAMETER_LAYOUT, valve_mass_flow

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["ForceElement", "ForceElementState", "StepOutput", "IntegrationError", "extrapolate"]

_MAGIC = 0x41534645  # "ASFE": the header of a serialized state
_HEAD = 10  # header length of a serialized state [float64 values]


@dataclass(frozen=True)
class StepOutput:
    """What the force element gives at a communication point (SI, signs of docs/model.md).

    Attributes
    ----------
    time : float
        [s].
    z, zdot : float
        Compression [m] and its rate [m/s] (the interpolated input at ``time``).
    force, force_gas, force_elements : float
        Total, gas and bellows forces [N], positive pushing back.
    pressure, temperature : ndarray
        Per chamber [Pa] (absolute), [K].
    mass_flow : ndarray
        Per valve [kg/s], positive from its first chamber to its second (``between``).
    """

    time: float
    z: float
    zdot: float
    force: float
    force_gas: float
    force_elements: float
    pressure: np.ndarray = field(repr=False)
    temperature: np.ndarray = field(repr=False)
    mass_flow: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class ForceElementState:
    """A snapshot of a :class:`ForceElement`: time, input at that time, solver state, Jenkins histories."""

    time: float
    z: float
    zdot: float
    h: float
    y: np.ndarray = field(repr=False)
    hist: np.ndarray = field(repr=False)
    #: the last input given to :meth:`ForceElement.step_extrapolated`: (t [s], z [m], zdot [m/s]), NaN if none
    previous: tuple = (np.nan, np.nan, np.nan)
    #: the state before the last :meth:`ForceElement.step_extrapolated` (for its correction), or None
    before: "ForceElementState | None" = None


def extrapolate(previous, current, t):
    r"""Compression and rate at ``t`` [s] on the cubic through two samples ``(t, z, zdot)`` of the input.

    The cubic Hermite polynomial of :class:`~airspring.excitation.Hermite` through ``previous`` and
    ``current``, evaluated beyond ``current``; its error for a smooth input is
    :math:`z^{(4)} s^2 (s - h)^2 / 24` with :math:`h` the sample spacing and :math:`s` the
    distance from ``previous`` (:math:`z^{(4)} h^4 / 6` one spacing ahead). Without a
    ``previous`` sample (NaN time) the rate is held: :math:`z = z_c + \dot z_c (t - t_c)`.

    Examples
    --------
    >>> extrapolate((0.0, 0.0, 0.0), (1.0, 1.0, 2.0), 2.0)   # z = t^2 exactly
    (4.0, 4.0)
    """
    tc, zc, vc = current
    if not np.isfinite(previous[0]):
        return zc + vc * (t - tc), vc
    c0, c1, c2, c3 = Hermite(previous[0], tc, previous[1], previous[2], zc, vc).coefficients()
    s = t - previous[0]
    return c0 + s * (c1 + s * (c2 + s * c3)), c1 + s * (2.0 * c2 + 3.0 * s * c3)


def _set_segment(P, segment: Hermite) -> None:
    """Write the excitation of ``segment`` into the packed model ``P`` in place (the one kernel-layout access)."""
    _, _, xt, xz = segment.kernel_arrays()
    ot, oz = int(P.i[_slots.SYS_EXCITATION_TIMES]), int(P.i[_slots.SYS_EXCITATION_COEFFICIENTS])
    P.f[ot : ot + 2] = xt
    P.f[oz : oz + 8] = xz


class ForceElement:
    r"""An LFD stepped from communication point to communication point by an outside master.

    Parameters
    ----------
    model : LFD
    z0 : float
        Compression at the start [m]; the gas starts at rest there (isothermally preloaded from
        ``z = 0``, as in :func:`~airspring.analysis.history.simulate`), the bellows unstressed.
    zdot0 : float
        Rate of compression at the start [m/s] (the first step's Hermite segment starts with it).
    t0 : float
        Start time [s].
    length_scale : float
        Typical stroke [m] that sets the absolute tolerances of the Maxwell and mechanical
        states (:func:`~airspring.numerics.solve.state_scales`); default 10 mm.

    Examples
    --------
    >>> import numpy as np
    >>> from airspring import load_config
    >>> w = 2 * np.pi * 2.0                       # 1 mm at 2 Hz, 1 ms communication steps
    >>> fe = ForceElement(load_config("examples/lfd_2chamber.toml"), zdot0=1e-3 * w)
    >>> for k in range(1, 126):
    ...     t = k * 1e-3
    ...     out = fe.step(t, 1e-3 * np.sin(w * t), 1e-3 * w * np.cos(w * t))
    >>> out.force > 0 and round(out.time, 6)      # a quarter period: compressed by 1 mm
    0.125
    """

    def __init__(self, model: LFD, z0: float = 0.0, zdot0: float = 0.0, t0: float = 0.0, length_scale: float = 1e-2):
        if not (np.isfinite(z0) and np.isfinite(zdot0) and np.isfinite(t0)):
            raise ValueError(f"z0 = {z0} m, zdot0 = {zdot0} m/s, t0 = {t0} s: expected finite values")
        if not length_scale > 0:
            raise ValueError(f"length_scale = {length_scale} m: expected a positive stroke")
        model.check_stroke(z0, z0)
        self.length_scale = float(length_scale)
        self.stats = Stats()
        self._load(model)
        self._y = rest_state(model, self._P)
        self._hist = np.zeros(self._P.nj + 1)
        self._hist[-1] = z0
        self._t, self._z, self._zdot, self._h = float(t0), float(z0), float(zdot0), 0.0
        self._previous = (np.nan, np.nan, np.nan)
        self._before: ForceElementState | None = None
        #: an input farther than this [m] from the predicted end of the last step makes
        #: :meth:`step_extrapolated` redo that step onto the input (see there)
        self.correction_tolerance = 1e-6 * self.length_scale
        self._output = self._evaluate()

    # -- the model -----------------------------------------------------------------------------
    def _load(self, model) -> None:
        P = pack(model, Hermite(0.0, 1.0, 0.0, 0.0, 0.0, 0.0))
        self.model = model
        self._P = P
        self._atol = model.solver.atol * state_scales(model, P, self.length_scale)
        g = model.gas
        self._valves = [(v.code, v.parameters(), v.area_schedule(), *v.between) for v in model.valves]
        self._gas = (g.kappa, g.gas_constant)

    def set_model(self, model) -> None:
        """Change the model's parameters (valve areas, heat transfer, ...) keeping the current state.

        ``model`` must have the same chambers, Jenkins elements and Maxwell branches (the same
        state layout); raises ValueError otherwise.
        """
        old = self._P
        new = pack(model, None)
        if (new.n, new.nq, new.nj, len(model.valves)) != (old.n, old.nq, old.nj, len(self.model.valves)):
            raise ValueError(
                "set_model: the new model has another set of chambers, valves or bellows elements "
                "(a different state layout); build a new ForceElement instead"
            )
        self._load(model)
        self._output = self._evaluate()

    # -- stepping ------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Time of the current communication point [s]."""
        return self._t

    @property
    def output(self) -> StepOutput:
        """Force and observables at the current communication point."""
        return self._output

    def step(self, t1: float, z1: float, zdot1: float) -> StepOutput:
        r"""Advance to ``t1`` [s], where the compression is ``z1`` [m] and its rate ``zdot1`` [m/s].

        The input between the current point and ``t1`` is the cubic Hermite segment of the two
        ends. Raises :class:`~airspring.numerics.solve.IntegrationError` (state unchanged) if the
        integrator cannot reach ``t1``, ValueError for a non-finite input or ``t1`` not after the
        current time.
        """
        seg = Hermite(self._t, float(t1), self._z, self._zdot, float(z1), float(zdot1))
        _set_segment(self._P, seg)
        dt = seg.t1 - seg.t0
        h0 = min(self._h, dt) if self._h > 0 else 1e-2 * dt
        hist = self._hist.copy()
        opts = self.model.solver
        try:
            y, row, h = advance(
                self._P,
                hist,
                self._y,
                seg.t0,
                seg.t1,
                opts.rtol,
                self._atol,
                h0,
                dt,
                seg.stops(seg.t0, seg.t1),
                t_out=np.array([seg.t1]),
                max_steps=opts.max_steps,
                method=opts.method,
                stats=self.stats,
            )
        except IntegrationError as exc:
            lo, hi = seg.range
            self.model.check_stroke(lo, hi)  # a clearer message if a chamber was squeezed to nothing
            raise exc
        self._y, self._hist, self._h = y, hist, h
        self._t, self._z, self._zdot = seg.t1, seg.z1, seg.zdot1
        self._output = self._make_output(row)  # the row at t1 (the end of the last step, exactly)
        return self._output

    def step_extrapolated(self, t1: float, z: float, zdot: float) -> StepOutput:
        r"""Advance to ``t1`` [s] given the input at the *current* time (FMI co-simulation semantics).

        A co-simulation master sets the inputs valid at the current communication point
        :math:`t_k` and asks for the step to :math:`t_{k+1}`. The end of the step is predicted
        with :func:`extrapolate` from this input and the one of the previous call (the rate
        held on the first call), and :meth:`step` integrates along the Hermite segment from the
        element's own end of the last step to that prediction: the input the model sees stays
        continuously differentiable, and each step aims at a fresh prediction. For a smooth input
        the prediction error is :math:`z^{(4)} h^4 / 6` at the end of a step of size :math:`h`.

        If the input at :math:`t_k` misses the predicted end of the last step by more than
        :attr:`correction_tolerance` [m] (in ``z``, or in ``zdot`` times the last step), that step
        is first redone onto the input (the first step, whose prediction holds the rate; an input
        that is not smooth): an error of the prediction does not persist in the hysteresis of the
        Jenkins elements or in the gas energy. The output already given at :math:`t_k` stays as it was.
        """
        z, zdot = float(z), float(zdot)
        current = (self._t, z, zdot)
        snapshot = self.state()
        try:
            b = self._before
            if (
                b is not None
                and max(abs(z - self._z), abs(zdot - self._zdot) * (self._t - b.time)) > self.correction_tolerance
            ):
                previous = self._previous
                self._set(b)
                self.step(current[0], z, zdot)
                self._previous = previous
            before = ForceElementState(self._t, self._z, self._zdot, self._h, self._y, self._hist, self._previous)
            z1, zdot1 = extrapolate(self._previous, current, float(t1))
            out = self.step(t1, z1, zdot1)
        except (IntegrationError, ValueError):
            self.restore(snapshot)  # a failed step leaves the element as it was
            raise
        self._previous, self._before = current, before
        return out

    def _evaluate(self) -> StepOutput:
        """Outputs at the current point: the packed segment is set to start here (a zero-length integration)."""
        t = self._t
        _set_segment(self._P, Hermite(t, t + 1.0, self._z, self._zdot, self._z, self._zdot))
        opts = self.model.solver
        _, row, _ = advance(
            self._P, self._hist, self._y, t, t, opts.rtol, self._atol, 1.0, 1.0, np.zeros(0), t_out=np.array([t])
        )
        return self._make_output(row)

    def _make_output(self, row) -> StepOutput:
        cols = output_fields(row, self._P.n)
        p, T = cols["pressure"][0].copy(), cols["temperature"][0].copy()
        return StepOutput(
            time=self._t,
            z=float(cols["z"][0]),
            zdot=float(cols["zdot"][0]),
            force=float(cols["force"][0]),
            force_gas=float(cols["force_gas"][0]),
            force_elements=float(cols["force_elements"][0]),
            pressure=p,
            temperature=T,
            mass_flow=self._mass_flows(self._t, p, T),
        )

    def _mass_flows(self, t, p, T) -> np.ndarray:
        """Mass flow of each valve [kg/s] from the chamber states (the compiled valve law)."""
        kappa, R = self._gas
        out = np.empty(len(self._valves))
        for k, (code, par, sched, i, j) in enumerate(self._valves):
            law = dict(zip(PARAMETER_LAYOUT, par))
            law["area"] = float(np.interp(t, sched[0], sched[1])) if sched is not None else law["area"]
            out[k] = valve_mass_flow(code, *(law[name] for name in PARAMETER_LAYOUT), p[i], T[i], p[j], T[j], kappa, R)
        return out

    # -- rollback ------------------------------------------------------------------------------
    def state(self) -> ForceElementState:
        """A copy of everything :meth:`step` depends on (restore it with :meth:`restore`)."""
        return ForceElementState(
            self._t, self._z, self._zdot, self._h, self._y.copy(), self._hist.copy(), self._previous, self._before
        )

    def restore(self, state: ForceElementState) -> None:
        """Go back (or forward) to a snapshot taken by :meth:`state` of an element of the same model."""
        if state.y.shape != self._y.shape or state.hist.shape != self._hist.shape:
            raise ValueError("restore: the state belongs to a model with another state layout")
        self._set(state)
        self._before = state.before
        self._output = self._evaluate()

    def _set(self, state: ForceElementState) -> None:
        self._t, self._z, self._zdot, self._h = state.time, state.z, state.zdot, state.h
        self._y, self._hist = state.y.copy(), state.hist.copy()
        self._previous = tuple(state.previous)

    def to_bytes(self, state: ForceElementState | None = None) -> bytes:
        """The current state (or ``state``) as bytes: per snapshot, float64 ``[magic, len(y), len(hist),
        t, z, zdot, h, previous (3 values)]``, y, hist; then the same for ``state.before`` if any."""
        s = self.state() if state is None else state
        blocks = [s] if s.before is None else [s, s.before]
        return b"".join(
            np.concatenate(
                (np.array([_MAGIC, len(b.y), len(b.hist), b.time, b.z, b.zdot, b.h, *b.previous], float), b.y, b.hist)
            ).tobytes()
            for b in blocks
        )

    def from_bytes(self, data: bytes) -> ForceElementState:
        """The state serialized by :meth:`to_bytes` (pass it to :meth:`restore`); ValueError if it is not one."""
        a = np.frombuffer(data, dtype=float) if len(data) % 8 == 0 else np.zeros(0)
        states: list[ForceElementState] = []
        pos = 0
        while pos < len(a) and len(states) < 2:
            if len(a) - pos < _HEAD or a[pos] != _MAGIC or len(a) - pos < _HEAD + int(a[pos + 1]) + int(a[pos + 2]):
                break
            ny, nh = int(a[pos + 1]), int(a[pos + 2])
            b = a[pos : pos + _HEAD + ny + nh]
            states.append(
                ForceElementState(
                    float(b[3]),
                    float(b[4]),
                    float(b[5]),
                    float(b[6]),
                    b[_HEAD : _HEAD + ny].copy(),
                    b[_HEAD + ny :].copy(),
                    tuple(float(v) for v in b[7:10]),
                )
            )
            pos += len(b)
        if not states or pos != len(a) or states[0].y.shape != self._y.shape:
            raise ValueError("from_bytes: not a serialized state of this ForceElement")
        if len(states) == 2:
            states[0] = ForceElementState(**{**states[0].__dict__, "before": states[1]})
        return states[0]
