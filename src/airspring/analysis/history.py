"""Response of an LFD to a displacement history (harmonic or sampled, e.g. read from CSV), from rest.

The gas starts at rest at the history's first compression (isothermally preloaded from z = 0,
like :func:`~airspring.analysis.harmonic.characterize`), the bellows unstressed. This is the
"what does the rig measure for this stroke" computation; it does not look for a periodic state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..io.arguments import require_model
from ..numerics.kernels import output_fields, pack
from ..numerics.solve import Stats, advance, rest_state, state_scales

if TYPE_CHECKING:
    import numpy.typing as npt

    from ..excitation import Excitation
    from ..model import LFD

__all__ = ["history_table", "HistoryResult", "simulate"]


def history_table(r):
    """The time series of a result (``time, z, force, force_gas, force_elements, pressure, temperature,
    chamber_names`` attributes, SI) as a DataFrame in engineering units."""
    import pandas as pd

    d = {
        "time_s": r.time,
        "displacement_mm": r.z * 1e3,
        "force_n": r.force,
        "force_gas_n": r.force_gas,
        "force_elements_n": r.force_elements,
    }
    for k, name in enumerate(r.chamber_names):
        d[f"p_{name}_bar"] = r.pressure[:, k] * 1e-5
        d[f"t_{name}_k"] = r.temperature[:, k]
    for k in getattr(r, "walls", ()):
        d[f"t_wall_{r.chamber_names[k]}_k"] = r.wall_temperature[:, k]
    return pd.DataFrame(d)


@dataclass
class HistoryResult:
    """Time histories (SI) of the forces, pressures [Pa] and temperatures [K], and the integrator's effort.

    Attributes
    ----------
    time : ndarray
        Output instants [s].
    z : ndarray
        Compression [m].
    force, force_gas, force_elements : ndarray
        Total force, the gas's and the bellows elements' [N].
    pressure, temperature : ndarray
        Absolute pressure [Pa] and temperature [K], one row per output instant and one column per
        chamber (in ``chamber_names`` order).
    chamber_names : list of str
    steps : int
        Accepted integrator steps.
    wall_temperature : ndarray
        Wall temperature [K] per chamber (the ambient where the wall is held there).
    walls : tuple of int
        The chambers whose wall stores heat (their temperatures are states, and columns of :meth:`to_pandas`).

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> h = asp.simulate(asp.load_config("examples/lfd_2chamber.toml"), asp.Harmonic(1e-3, 2.0))
    >>> h.pressure.shape, h.chamber_names                    # instants x chambers [Pa]
    ((2001, 2), ['upper', 'lower'])
    >>> bool(np.allclose(h.force, h.force_gas + h.force_elements))   # the total force [N]
    True
    """

    time: np.ndarray = field(repr=False)
    z: np.ndarray = field(repr=False)
    force: np.ndarray = field(repr=False)
    force_gas: np.ndarray = field(repr=False)
    force_elements: np.ndarray = field(repr=False)
    pressure: np.ndarray = field(repr=False)
    temperature: np.ndarray = field(repr=False)
    chamber_names: list
    steps: int
    wall_temperature: np.ndarray | None = field(default=None, repr=False)
    walls: tuple = ()

    def to_pandas(self):
        """time_s, displacement_mm, force_n, force_gas_n, force_elements_n, p_<chamber>_bar, t_<chamber>_k, and
        t_wall_<chamber>_k for the walls that store heat."""
        return history_table(self)

    def plot(self, path=None, title=None):
        """Force and displacement over time, and the force-displacement curve."""
        from ..plotting import plot_history

        return plot_history(self, path=path, title=title)


def simulate(model: LFD, excitation: Excitation, t_out: npt.ArrayLike | None = None) -> HistoryResult:
    """Integrate ``model`` under ``excitation`` (:class:`~airspring.excitation.Harmonic` or ``Sampled``) from rest.

    Parameters
    ----------
    model : LFD
    excitation : Harmonic or Sampled
    t_out : ndarray, optional
        Output instants [s], from the start of the history on (a ``Sampled`` one starts at its
        first sample, a ``Harmonic`` one at t = 0); default the samples of a ``Sampled``
        excitation, or 200 per period over 10 periods of a ``Harmonic`` one.

    Returns
    -------
    HistoryResult
        The histories of the forces [N], pressures [Pa] and temperatures [K].

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> h = asp.simulate(model, asp.Harmonic(1e-3, 2.0))         # 10 periods from rest
    >>> len(h.time), round(float(h.force.min()), 1), round(float(h.force.max()), 1)
    (2001, 6225.2, 6579.3)
    """
    require_model(model)
    if t_out is None:
        if hasattr(excitation, "time"):
            t_out = excitation.time
        else:
            t_out = np.arange(2001) * excitation.period / 200  # type: ignore[union-attr]  # no time: a Harmonic
    t_out = np.asarray(t_out, float)
    if t_out.ndim != 1 or len(t_out) < 2 or np.any(np.diff(t_out) <= 0):
        raise ValueError("t_out: expected at least 2 strictly increasing output instants [s]")
    model.check_stroke(*excitation.range)
    P = pack(model, excitation)
    t0 = float(excitation.time[0]) if hasattr(excitation, "time") else 0.0  # the history starts from rest here
    t1 = float(t_out[-1])
    if t_out[0] < t0:
        raise ValueError(f"t_out starts at {t_out[0]:.6g} s, before the history ({t0:.6g} s)")
    lo, hi = excitation.range
    scales = state_scales(model, P, max(hi - lo, 1e-6))
    y0 = rest_state(model, P)
    hist = np.zeros(P.nj + 1)
    hist[P.nj] = float(np.atleast_1d(excitation.at(t0))[0])  # unstressed bellows at the first compression
    opts = model.solver
    stats = Stats()
    span = t1 - t0
    _, out, _ = advance(
        P,
        hist,
        y0,
        t0,
        t1,
        opts.rtol,
        opts.atol * scales,
        span * 1e-4,
        span / 20,
        excitation.stops(t0, t1),
        t_out=t_out,
        max_steps=opts.max_steps,
        method=opts.method,
        stats=stats,
    )
    cols = output_fields(out, P.n)
    cols.pop("zdot")
    return HistoryResult(
        time=t_out, **cols, chamber_names=model.chamber_names, steps=stats.accepted, walls=model.wall_chambers
    )
