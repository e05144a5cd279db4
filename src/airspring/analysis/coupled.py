r"""Force-coupled simulation: the LFD carrying a mass over a moving base.

The same compiled gas and element kernels as the prescribed-displacement characterization,
with the compression now a result of the mechanics: base displacement :math:`u(t)` (the
excitation), mass displacement :math:`x` (upwards), compression :math:`z = u - x` and

.. math:: M \ddot x = F_{gas}(z) + F_{el}(z) - W

with the weight :math:`W` [N] (by default the static force at z = 0, so that z = 0 is the
equilibrium) and the mass :math:`M = W/g` unless given. Jenkins elements keep their exact
per-step update, so stick-slip does not stall the integrator. This is the building block of
the quarter-car model.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..numerics.kernels import MASS_ON_BASE, output_fields, pack
from ..numerics.solve import Stats, advance, rest_state, state_scales
from ..physics.constants import STANDARD_GRAVITY
from .history import HistoryResult

if TYPE_CHECKING:
    import numpy.typing as npt

    from ..excitation import Excitation
    from ..model import LFD

__all__ = ["G", "CoupledResult", "mass_on_base"]

G = STANDARD_GRAVITY  # [m/s^2]


@dataclass
class CoupledResult(HistoryResult):
    """A :class:`~airspring.analysis.history.HistoryResult` with the base and mass motion [m] and the integrator's
    effort.

    Attributes
    ----------
    time, z, force, ... : ndarray
        As :class:`~airspring.analysis.history.HistoryResult`.
    base : ndarray
        Base displacement :math:`u` [m].
    x : ndarray
        Displacement of the mass [m].
    mass : float
        [kg].
    weight : float
        [N].
    rejected, rhs_evaluations : int
        Rejected steps and right-hand-side evaluations of the integrator.
    seconds : float
        Wall time of the integration [s].

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.mass_on_base(model, asp.Harmonic(1e-3, 1.0), 2.0)
    >>> round(r.weight, 6) == round(model.static_force(), 6), round(r.weight / r.mass, 5)   # [N], g [m/s^2]
    (True, 9.80665)
    >>> float(r.base.max()) <= 1e-3 + 1e-12, len(r.x) == len(r.time)                      # u [m], x [m]
    (True, True)
    """

    base: np.ndarray | None = field(default=None, repr=False)
    x: np.ndarray | None = field(default=None, repr=False)
    mass: float = 0.0
    weight: float = 0.0
    rejected: int = 0
    rhs_evaluations: int = 0
    seconds: float = 0.0

    def to_pandas(self):
        df = super().to_pandas()
        df.insert(1, "base_mm", self.base * 1e3)
        df.insert(2, "mass_mm", self.x * 1e3)
        return df


def mass_on_base(
    model: LFD,
    base: Excitation,
    t_end: float,
    t_out: npt.ArrayLike | None = None,
    mass: float | None = None,
    weight: float | None = None,
) -> CoupledResult:
    """Simulate ``model`` carrying a mass whose base follows ``base`` (an excitation) from rest.

    Parameters
    ----------
    model : LFD
    base : Harmonic or Sampled
        Base displacement :math:`u(t)` [m] (upwards compresses the spring).
    t_end : float
        [s]
    t_out : ndarray, optional
        Output instants [s]; default 1000 per second.
    mass : float, optional
        [kg]; default :math:`W/g`.
    weight : float, optional
        [N]; default the static force at z = 0.

    Returns
    -------
    CoupledResult
        The histories of the LFD's forces [N], pressures [Pa] and temperatures [K], the base and the mass's
        displacements [m].

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.mass_on_base(model, asp.Harmonic(1e-3, 1.0), 2.0)   # 1 mm base motion at 1 Hz, 2 s
    >>> round(r.mass, 1)                                              # kg: the static force / g
    652.6
    """
    weight = model.static_force(0.0) if weight is None else float(weight)
    mass = weight / G if mass is None else float(mass)
    P = pack(model, base, mode=MASS_ON_BASE, mass=mass, weight=weight)
    opts = model.solver
    t_out = np.linspace(0.0, t_end, int(1000 * t_end) + 1) if t_out is None else np.asarray(t_out, float)
    atol = opts.atol * state_scales(model, P)
    y0 = rest_state(model, P)
    hist = np.zeros(P.nj + 1)
    stats = Stats()
    t0 = _time.perf_counter()
    stops = base.stops(0.0, t_end)
    _, out, _ = advance(
        P,
        hist,
        y0,
        0.0,
        float(t_end),
        opts.rtol,
        atol,
        1e-4,
        t_end / 20,
        stops,
        t_out=t_out,
        max_steps=opts.max_steps,
        method=opts.method,
        stats=stats,
    )
    secs = _time.perf_counter() - t0
    u = base.at(t_out)
    cols = output_fields(out, P.n)
    cols.pop("zdot")
    return CoupledResult(
        time=t_out,
        **cols,
        chamber_names=model.chamber_names,
        steps=stats.accepted,
        base=u,
        x=u - cols["z"],
        mass=mass,
        weight=weight,
        rejected=stats.rejected,
        rhs_evaluations=stats.rhs_evaluations,
        seconds=secs,
    )
