r"""The duty of a long run on the rig: harmonic excitation from rest for a duration, cycle by cycle.

Dissipation heats the gas; the walls (held at ambient, or storing heat, :mod:`airspring.physics.heat`)
take the heat away over seconds to minutes. :func:`duty` integrates the rig protocol from rest
("N cycles", by time) and reports, per cycle (or per ``every`` seconds), the characteristics of
that cycle: :math:`c_{dyn}` (eq. (18)) from its samples, the dissipated energy
:math:`W_d = \oint F\,dz` from the force's work quadrature (exact, not from the samples), the
dissipated power :math:`W_d f`, and the mean gas temperature and the wall temperature per chamber.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904 (section 3: the temperature rise).
.. [2] docs/model.md of this repository, sections 3 and 8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..excitation import Harmonic
from ..io.arguments import require_model
from ..numerics.kernels import output_fields, pack
from ..numerics.solve import Stats, advance, rest_state, state_scales
from .loops import loop_characteristics
from .thermal import MAX_TEMPERATURE, TemperatureBound

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["DutyResult", "duty"]


@dataclass
class DutyResult(TemperatureBound):
    """Per recorded cycle of a long harmonic run from rest (SI arrays of equal length).

    Attributes
    ----------
    amplitude, frequency : float
        The excitation [m], [Hz].
    duration : float
        Length of the run [s] (whole cycles).
    chamber_names : list of str
    cycle : ndarray
        The recorded cycles (1-based).
    time : ndarray
        The end of each recorded cycle [s].
    cdyn : ndarray
        c_dyn of each recorded cycle [N/m] (eq. (18)).
    wd : ndarray
        W_d of each recorded cycle [J], from the force's work quadrature.
    power : ndarray
        Dissipated power :math:`W_d f` [W].
    mean_temperature : ndarray
        Mean gas temperature [K], cycles x chambers.
    wall_temperature : ndarray
        Mean wall temperature [K], cycles x chambers (the ambient where a wall is held there).
    walls : tuple of int
        The chambers whose wall stores heat.
    max_temperature : float
        Validity bound on the mean gas temperature [K].
    crossed_at : float or None
        End of the first cycle whose mean gas temperature exceeded the bound [s] (None: never).
    steps : int
        Accepted integrator steps.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> d = asp.duty(asp.load_config("examples/lfd_2chamber.toml"), 1e-3, 2.0, 5.0)
    >>> bool(np.allclose(d.power, d.wd * d.frequency)), d.mean_temperature.shape   # P = W_d f [W]; cycles, chambers
    (True, (10, 2))
    """

    amplitude: float
    frequency: float
    duration: float
    chamber_names: list
    cycle: np.ndarray = field(repr=False)
    time: np.ndarray = field(repr=False)
    cdyn: np.ndarray = field(repr=False)
    wd: np.ndarray = field(repr=False)
    power: np.ndarray = field(repr=False)
    mean_temperature: np.ndarray = field(repr=False)
    wall_temperature: np.ndarray = field(repr=False)
    walls: tuple = ()
    max_temperature: float = MAX_TEMPERATURE
    crossed_at: float | None = None
    steps: int = 0

    def to_pandas(self):
        """cycle, time_s, cdyn_n_per_mm, wd_j, power_w, t_mean_<chamber>_k, and t_wall_<chamber>_k of the walls
        that store heat."""
        import pandas as pd

        d = {
            "cycle": self.cycle,
            "time_s": self.time,
            "cdyn_n_per_mm": self.cdyn * 1e-3,
            "wd_j": self.wd,
            "power_w": self.power,
        }
        return pd.DataFrame({**d, **self.temperature_columns()})

    def summary(self) -> dict:
        """The last recorded cycle and the validity, in engineering units."""
        last = self.to_pandas().iloc[-1].to_dict()
        return {
            "amplitude_mm": self.amplitude * 1e3,
            "frequency_hz": self.frequency,
            "duration_s": self.duration,
            "cycles": int(self.cycle[-1]),
            "integration_steps": int(self.steps),
            **{f"final_{k}": float(v) for k, v in last.items() if k not in ("cycle",)},
            "valid": self.valid,
            "validity": self.validity,
            "max_temperature_crossed_at_s": self.crossed_at,
        }

    def plot(self, path=None, title=None):
        """Temperatures, c_dyn and W_d over time (``duty.png``)."""
        from ..plotting import plot_duty

        return plot_duty(self, path=path, title=title)


def _check(duration, frequency, every, samples):
    for name, value in (("duration", duration), ("frequency", frequency)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r}: expected a finite value > 0")
    if every is not None and not (math.isfinite(every) and every > 0):
        raise ValueError(f"every = {every!r}: expected a finite interval > 0 [s]")
    if int(samples) != samples or samples < 8:
        raise ValueError(f"samples = {samples!r}: expected a whole number of at least 8 per cycle")
    if duration * frequency < 1:
        raise ValueError(
            f"duration = {duration:g} s at {frequency:g} Hz is less than one cycle; expected at least "
            f"{1 / frequency:g} s"
        )


def duty(
    model: LFD,
    amplitude: float,
    frequency: float,
    duration: float,
    *,
    offset: float = 0.0,
    every: float | None = None,
    samples: int = 64,
    max_temperature: float = MAX_TEMPERATURE,
    progress: Callable[[int], None] | None = None,
) -> DutyResult:
    r"""A harmonic run from rest for ``duration`` [s], its cycles recorded one by one (module docstring).

    Parameters
    ----------
    model : LFD
    amplitude, frequency : float
        [m], [Hz].
    duration : float
        [s]; the run has ``round(duration * frequency)`` whole cycles.
    offset : float
        Mean compression [m].
    every : float, optional
        Record one cycle per ``every`` seconds (the last of each interval); default every cycle.
    samples : int
        Samples of a recorded cycle for its c_dyn (eq. (18): the extremes of the sampled force; the
        error of 64 samples is below 0.1 %) and its mean temperatures.
    max_temperature : float
        Validity bound on the mean gas temperature [K]; the time it is first crossed is reported.
    progress : callable, optional
        Called with the number of cycles integrated so far.

    Returns
    -------
    DutyResult

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> d = asp.duty(model, 1e-3, 2.0, 5.0)                 # 10 cycles of 1 mm at 2 Hz from rest
    >>> len(d.cycle), float(d.time[-1]), d.crossed_at       # cycles, [s], never above the bound
    (10, 5.0, None)
    >>> r = asp.characterize(model, 1e-3, 2.0)              # the periodic steady state it approaches
    >>> round(float(d.cdyn[-1] / r.cdyn), 2), round(float(d.power[-1]), 3)   # -, [W]
    (1.0, 0.87)
    """
    require_model(model)
    _check(duration, frequency, every, samples)
    exc = Harmonic(amplitude, frequency, offset)
    model.check_stroke(*exc.range)
    P = pack(model, exc)
    lay, T = P.layout, exc.period
    scales = state_scales(model, P, max(amplitude, 1e-4))
    y = rest_state(model, P)
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = offset
    opts, stats = model.solver, Stats()
    n_cycles = max(1, int(round(duration * frequency)))
    stride = 1 if every is None else max(1, int(round(every * frequency)))
    t_rec = np.arange(samples) * T / samples
    rows: dict[str, list] = {"cycle": [], "time": [], "cdyn": [], "wd": [], "mean_t": [], "wall_t": []}
    done = 0

    def run(y, t0, t1, t_out=None):
        return advance(
            P,
            hist,
            y,
            t0,
            t1,
            opts.rtol,
            opts.atol * scales,
            T / 50,
            T / 4,
            exc.stops(t0, t1),
            t_out=t_out,
            max_steps=opts.max_steps,
            method=opts.method,
            stats=stats,
        )

    work = (lay["w_gas"], lay["w_elements"])
    while done < n_cycles:
        last = min(done + stride, n_cycles)
        if last - 1 > done:
            y, _, _ = run(y, done * T, (last - 1) * T)
        w0 = y[work[0]] + y[work[1]]
        y, out, _ = run(y, (last - 1) * T, last * T, (last - 1) * T + t_rec)
        cols = output_fields(out, P.n)
        ch = loop_characteristics(cols["z"], cols["force"], cols["zdot"] * T, amplitude)
        rows["cycle"].append(last)
        rows["time"].append(last * T)
        rows["cdyn"].append(ch.cdyn)
        rows["wd"].append(float(y[work[0]] + y[work[1]] - w0))
        rows["mean_t"].append(cols["temperature"].mean(axis=0))
        rows["wall_t"].append(cols["wall_temperature"].mean(axis=0))
        done = last
        if progress is not None:
            progress(done)
    mean_t = np.array(rows["mean_t"])
    hot = np.flatnonzero(mean_t.max(axis=1) > max_temperature)
    wd = np.array(rows["wd"])
    return DutyResult(
        amplitude=amplitude,
        frequency=frequency,
        duration=n_cycles * T,
        chamber_names=model.chamber_names,
        cycle=np.array(rows["cycle"]),
        time=np.array(rows["time"]),
        cdyn=np.array(rows["cdyn"]),
        wd=wd,
        power=wd * frequency,
        mean_temperature=mean_t,
        wall_temperature=np.array(rows["wall_t"]),
        walls=model.wall_chambers,
        max_temperature=float(max_temperature),
        crossed_at=float(rows["time"][hot[0]]) if hot.size else None,
        steps=stats.accepted,
    )
