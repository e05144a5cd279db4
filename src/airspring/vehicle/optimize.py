r"""The design search that cures micro juddering: comfort against road holding, NSGA-II.

The paper's Figure 1 is the conflict of a suspension: ride comfort (small body acceleration)
against driving safety (small wheel-load fluctuation). An LFD tuned for comfort damps too
little at small road amplitudes, where the wheel-hop resonance (10-15 Hz) makes the wheel
load fluctuate: micro juddering. :func:`optimize` varies configuration values of a quarter
car (:mod:`airspring.vehicle.design` paths such as ``valve[0].area``) between bounds and searches
the Pareto set of the chosen objectives with pymoo's NSGA-II; every design is evaluated by the
compiled quarter car (:mod:`airspring.vehicle.dynamics`) on the sweep executors (a local thread or process pool
or any ``concurrent.futures.Executor``, e.g. dask).

Objectives (all minimized; :data:`OBJECTIVES`):

* ``comfort`` -- ISO 2631-1 :math:`W_k` weighted rms body acceleration [m/s^2] on the road;
* ``road_holding`` -- wheel-load ratio rms on the road, :math:`\sigma(F_t)/((M+m)g)` [-];
* ``judder`` -- the largest first-harmonic wheel-load ratio over 5-30 Hz under a small
  harmonic road (default 0.3 mm): the micro-juddering peak [-]; 11 log-spaced frequencies,
  refined twice at the midpoints beside the peak (4.5 % apart there).

A full car (``kind = "full"``; :data:`FULL_OBJECTIVES`) varies its front and rear designs
(``front.valve[0].area``, ``rear.chamber[lower].volume``: paths in that axle's LFD; ``vehicle.front.track``)
and is judged at a seat point: ``comfort`` (W_k of the seat's vertical acceleration) or
``total_vibration`` (ISO 2631-1's total vibration value), ``road_holding`` and ``judder`` as the largest of
its four corners (both tracks alike in the judder response, the rear a wheelbase later), or
``road_holding_front`` / ``_rear``, ``judder_front`` / ``_rear`` of one axle's corners.

A design is *valid* when its ride ran and every point of its judder response converged (residual
below :data:`JUDDER_RESIDUAL_TOL`; the count of points the engine flags as unconverged and the
largest residual are columns of the evaluations); invalid designs are infeasible for NSGA-II (a constraint) and
never enter the Pareto set.

References
----------
.. [1] K. Deb, A. Pratap, S. Agarwal, T. Meyarivan, "A fast and elitist multiobjective genetic
   algorithm: NSGA-II", IEEE Trans. Evol. Comp. 6 (2002) 182-197; pymoo (J. Blank, K. Deb,
   IEEE Access 8, 2020).
.. [2] docs/model.md, "Quarter car"; the paper, Figure 1 and section 5.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..io.errors import did_you_mean
from .design import DesignVariable, get_value, set_value

if TYPE_CHECKING:
    from concurrent.futures import Executor

    import pandas as pd

    from .road import Road

__all__ = [
    "Objective",
    "OBJECTIVES",
    "FULL_OBJECTIVES",
    "objectives_of",
    "DEFAULT_OBJECTIVES",
    "JUDDER_BAND_HZ",
    "JUDDER_RESIDUAL_TOL",
    "evaluate_design",
    "optimize",
    "configurations",
    "evaluate_designs",
    "OptimizationResult",
    "non_dominated",
    "knee_index",
]

#: the band of the judder objective [Hz] (the wheel-hop resonance and around it)
JUDDER_BAND_HZ = (5.0, 30.0)
#: frequencies of the judder response in that band (log-spaced), and the refinements around its peak
JUDDER_POINTS = 11
JUDDER_REFINEMENTS = 2
DEFAULT_OBJECTIVES = ("comfort", "judder")
#: A judder point counts when the shooting converged (``vehicle.RESPONSE_SHOOTING_TOL``) or its
#: residual (the largest one-period change of a state relative to its scale) is below this: a
#: shooting that stalls at the integration noise of rtol 1e-8 there still gives first harmonics that
#: agree with the independent scipy peer to 1e-5 (tests/test_baseline_vehicle.py). Points above it
#: make the design invalid.
JUDDER_RESIDUAL_TOL = 1e-6


@dataclass(frozen=True)
class Objective:
    """One objective: its name, table column, axis label and where its value comes from.

    ``needs``: ``"ride"`` (the largest of the ride summary's ``keys``, or its ``summary_key``) or ``"judder"``
    (the largest of the judder response's usable ``keys`` columns, default ``wheel_load_ratio``).
    """

    name: str
    column: str
    label: str
    needs: str  # "ride" or "judder"
    summary_key: str = ""
    keys: tuple = ()

    def value(self, ride_summary: dict | None, judder_table) -> float:
        if self.needs == "ride":
            if ride_summary is None:
                raise ValueError(f"objective {self.name}: needs the summary of a ride")
            return max(float(ride_summary[k]) for k in (self.keys or (self.summary_key,)))
        ok = judder_table[_judder_usable(judder_table)]
        values = ok[list(self.keys or ("wheel_load_ratio",))].to_numpy(float)
        return float(values.max()) if values.size else float("nan")


def _judder_usable(table):
    """Points of a judder response whose periodic state is accurate: converged, or a shooting residual
    below :data:`JUDDER_RESIDUAL_TOL` (see there)."""
    residual = table["residual"] if "residual" in table else np.inf
    return table["converged"].astype(bool) | (np.asarray(residual, float) <= JUDDER_RESIDUAL_TOL)


OBJECTIVES: dict[str, Objective] = {
    o.name: o
    for o in (
        Objective(
            "comfort",
            "comfort_wk_rms_m_s2",
            "comfort: W_k weighted body acceleration rms [m/s²]",
            "ride",
            "body_accel_wk_rms_m_s2",
        ),
        Objective(
            "road_holding",
            "road_holding_wheel_load_ratio_rms",
            "road holding: wheel-load ratio rms on the road [-]",
            "ride",
            "wheel_load_ratio_rms",
        ),
        Objective(
            "judder",
            "judder_wheel_load_ratio_max",
            "judder: largest wheel-load ratio 5-30 Hz, small harmonic road [-]",
            "judder",
        ),
    )
}


def _corners(prefix, where=("fl", "fr", "rl", "rr")):
    return tuple(f"{prefix}{c}" for c in where)


_AXLES = {"": ("fl", "fr", "rl", "rr"), "_front": ("fl", "fr"), "_rear": ("rl", "rr")}
#: the objectives of a full car (:func:`optimize` of a ``kind = "full"`` configuration): the comfort at the seat
#: point (ISO 2631-1 W_k of its vertical acceleration; the total vibration value), and road holding and judder
#: as the largest of the car's four corners, or of one axle's two
FULL_OBJECTIVES: dict[str, Objective] = {
    o.name: o
    for o in (
        Objective(
            "comfort",
            "comfort_seat_wk_rms_m_s2",
            "comfort: W_k weighted seat acceleration rms [m/s²]",
            "ride",
            "seat_accel_wk_rms_m_s2",
        ),
        Objective(
            "total_vibration",
            "total_vibration_value_m_s2",
            "comfort: ISO 2631-1 total vibration value at the seat [m/s²]",
            "ride",
            "total_vibration_value_m_s2",
        ),
        *(
            Objective(
                f"road_holding{axle}",
                f"road_holding{axle}_wheel_load_ratio_rms_max",
                f"road holding{axle.replace('_', ' ')}: largest corner wheel-load ratio rms [-]",
                "ride",
                keys=_corners("wheel_load_ratio_rms_", where),
            )
            for axle, where in _AXLES.items()
        ),
        *(
            Objective(
                f"judder{axle}",
                f"judder{axle}_wheel_load_ratio_max",
                f"judder{axle.replace('_', ' ')}: largest corner wheel-load ratio 5-30 Hz, small road [-]",
                "judder",
                keys=_corners("wheel_load_ratio_", where),
            )
            for axle, where in _AXLES.items()
        ),
    )
}


def objectives_of(kind: str) -> dict:
    """:data:`OBJECTIVES` of a quarter car or :data:`FULL_OBJECTIVES` of a full car (``kind``)."""
    return FULL_OBJECTIVES if kind == "full" else OBJECTIVES


def _objectives(names, kind: str = "quarter") -> list[Objective]:
    table = objectives_of(kind)
    out = []
    for n in names:
        if n not in table:
            raise ValueError(
                f"unknown objective {n!r}{did_you_mean(n, table)}; expected one of "
                f"{', '.join(table)}" + (" (a full car's)" if kind == "full" else "")
            )
        if table[n] in out:
            raise ValueError(f"objective {n!r} is given twice")
        out.append(table[n])
    if len(out) < 2:
        raise ValueError(
            f"objectives {list(names)}: a design search needs at least two objectives "
            f"(one of {', '.join(table)} against another)"
        )
    return out


def _kind(data) -> str:
    from .config import vehicle_kind

    return vehicle_kind(data) if isinstance(data, dict) and "vehicle" in data else "quarter"


def evaluate_design(
    data: dict,
    objective_names: Sequence[str],
    road,
    speed: float,
    judder_amplitude: float,
    judder_frequencies: Sequence[float],
    source: str = "<design>",
    seat=(0.0, 0.0),
) -> dict:
    """Evaluate one configuration: the objective values, ``valid`` and a ``note`` (never raises for the design).

    Parameters
    ----------
    data : dict
        A complete quarter-car configuration (TOML dict with ``[vehicle]``), or a full car's with its axles'
        LFDs read in (:func:`~airspring.vehicle.config.inline_lfds`).
    objective_names : sequence of str
        Keys of :data:`OBJECTIVES` (a full car: :data:`FULL_OBJECTIVES`).
    road : airspring.vehicle.road.Road
    speed : float
        [m/s].
    judder_amplitude : float
        Road amplitude of the judder response [m] (a full car: both tracks alike).
    judder_frequencies : sequence of float
        [Hz].
    seat : (float, float)
        A full car's seat point [m] (:func:`~airspring.vehicle.full_ride.full_ride`).
    """
    from .config import build_vehicle
    from .dynamics import ride
    from .full_ride import full_ride

    kind = _kind(data)
    objectives = [objectives_of(kind)[n] for n in objective_names]
    row: dict[str, Any] = {o.column: np.nan for o in objectives}
    t0 = _time.perf_counter()
    try:
        car = build_vehicle(data, source)
        summary = table = None
        notes = []
        if any(o.needs == "ride" for o in objectives):
            summary = (full_ride(car, road, speed, seat=seat) if kind == "full" else ride(car, road, speed)).summary()
            row["lift_off_fraction"] = summary["lift_off_fraction"]
        if any(o.needs == "judder" for o in objectives):
            table = _judder_response(car, judder_amplitude, judder_frequencies, speed=speed)
            row["judder_unconverged_points"] = int((~table["converged"].astype(bool)).sum())
            row["judder_residual_max"] = float(np.nanmax(table["residual"])) if "residual" in table else np.nan
            bad = int((~_judder_usable(table)).sum())
            if bad:
                notes.append(
                    f"{bad} of {len(table)} judder points did not converge (residual above {JUDDER_RESIDUAL_TOL:g})"
                )
        for o in objectives:
            row[o.column] = o.value(summary, table)
        valid = not notes and all(np.isfinite(row[o.column]) for o in objectives)
        row.update(valid=bool(valid), note="; ".join(notes))
    except (ValueError, RuntimeError, ArithmeticError, np.linalg.LinAlgError) as exc:
        row.update(valid=False, note=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
    row["seconds"] = _time.perf_counter() - t0
    return row


def _judder_response(car, amplitude, frequencies, refinements=JUDDER_REFINEMENTS, speed=None):
    """The harmonic response over ``frequencies``, refined at the geometric midpoints beside its peak.

    The wheel-hop resonance is sharp at small amplitudes (a 11-point grid over 5-30 Hz is 18 %
    apart); each refinement adds the two midpoints around the largest usable wheel-load ratio,
    halving the spacing there. A full car (both tracks alike at ``speed`` [m/s]) is refined beside
    the peak of each axle (its front and rear wheels hop at their own frequencies).
    """
    import pandas as pd

    from .dynamics import response
    from .full_car import FullCar
    from .full_response import full_response

    if isinstance(car, FullCar):
        groups = (_corners("wheel_load_ratio_", ("fl", "fr")), _corners("wheel_load_ratio_", ("rl", "rr")))

        def respond(freqs):
            return full_response(car, [amplitude], freqs, speed=speed, tracks="parallel", workers=1).table
    else:
        groups = (("wheel_load_ratio",),)

        def respond(freqs):
            return response(car, [amplitude], freqs, workers=1, progress=False).table

    table = respond(sorted(frequencies))
    for _ in range(refinements):
        ok = table[_judder_usable(table)].sort_values("frequency_hz")
        f = table["frequency_hz"].sort_values().to_numpy()
        if not len(ok) or len(f) < 2:
            break
        new = set()
        for cols in groups:
            peak = ok[list(cols)].max(axis=1)
            k = int(np.searchsorted(f, ok.loc[peak.idxmax(), "frequency_hz"]))
            new |= {float(np.sqrt(f[j] * f[j + 1])) for j in (k - 1, k) if 0 <= j < len(f) - 1}
        more = respond(sorted(new))
        table = pd.concat([table, more], ignore_index=True).sort_values("frequency_hz").reset_index(drop=True)
    return table


def _evaluate_chunk(designs, objective_names, road, speed, amplitude, freqs, seat=(0.0, 0.0)):
    """Worker: evaluate a list of (index, configuration) -> rows (a task of the sweep executors)."""
    import multiprocessing

    if multiprocessing.current_process().name != "MainProcess":
        from ..numerics.shooting import set_jacobian_threads

        set_jacobian_threads(1)
    return [
        {
            "design": k,
            **evaluate_design(d, objective_names, road, speed, amplitude, freqs, source=f"<design {k}>", seat=seat),
        }
        for k, d in designs
    ]


def configurations(base: dict, variables: Sequence[DesignVariable], X, first: int = 0) -> list[tuple[int, dict]]:
    """``(first + k, configuration)`` for every row ``k`` of ``X`` (values [SI] of ``variables``, set into ``base``)."""
    designs = []
    for k, x in enumerate(np.atleast_2d(np.asarray(X, float))):
        data = base
        for v, value in zip(variables, x):
            data = set_value(data, v.path, float(value))
        designs.append((first + k, data))
    return designs


def evaluate_designs(
    worker, designs, args, *, executor=None, workers=1, progress=True, label="designs", parts=None, warm=None
) -> list[dict]:
    """The rows of ``worker(chunk, *args)`` over every ``(index, configuration)`` of ``designs``, by index.

    The designs are dealt into ``parts`` chunks (default one per worker, one per design on an
    ``executor``), run on the sweep executors (:func:`~airspring.analysis.sweep.run_tasks`, with a
    progress bar); each row names its ``design``. A chunk whose worker died gives rows with
    ``valid = False`` and the reason in ``note``. ``warm()``, when given, runs here before a local pool starts.
    """
    from ..analysis.sweep import run_tasks

    if parts is None:
        parts = workers if executor is None or isinstance(executor, str) else len(designs)
    parts = max(1, min(len(designs), int(parts)))
    tasks = [(designs[k::parts], *args) for k in range(parts)]

    def failed(task, exc):
        return [{"design": k, "valid": False, "note": f"{type(exc).__name__}: {exc}"} for k, _ in task[0]]

    results = run_tasks(
        worker,
        tasks,
        lambda t: len(t[0]),
        failed,
        executor=executor,
        workers=workers,
        progress=progress,
        label=label,
        warm=warm,
    )
    return sorted((r for chunk in results for r in chunk), key=lambda r: r["design"])


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``F`` (n x m, minimized) that no other row dominates (duplicates kept once)."""
    F = np.asarray(F, float)
    keep: list[int] = []
    for i in range(len(F)):
        dominated = np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1))
        duplicate = any(np.array_equal(F[i], F[j]) for j in keep)
        if not dominated and not duplicate:
            keep.append(i)
    return np.array(keep, int)


def knee_index(F: np.ndarray) -> int:
    """The knee of a Pareto set: the point nearest the ideal point after scaling each objective to [0, 1]."""
    F = np.asarray(F, float)
    span = F.max(axis=0) - F.min(axis=0)
    scaled = (F - F.min(axis=0)) / np.where(span > 0, span, 1.0)
    return int(np.argmin(np.linalg.norm(scaled, axis=1)))


@dataclass
class OptimizationResult:
    """The designs evaluated by :func:`optimize`, the Pareto set and the chosen designs.

    Attributes
    ----------
    variables : list of DesignVariable
    objectives : list of Objective
    evaluations : pandas.DataFrame
        One row per evaluated design: ``design``, ``generation``, the varied values (columns with
        units, :attr:`DesignVariable.column`), the objectives, ``valid``, ``note``, ``seconds``.
    start : dict
        The row of the starting configuration (design 0).
    base : dict
        The starting configuration.
    seconds : float
        Wall time of the search [s].
    x_si : ndarray, optional
        The varied values [SI] of every evaluated design, one row per ``design`` (:meth:`config`).

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.io.quantities import load_toml
    >>> base = load_toml("examples/quarter_car.toml")
    >>> area = asp.parse_vary("valve[0].area=2mm^2:12mm^2", base)
    >>> r = asp.optimize(base, [area], asp.iso8608("B", 20.0, seed=1), 20.0, population=4, generations=2,
    ...                  judder_frequencies=[8, 12, 16], workers=1, progress=False)    # the smallest search
    >>> len(r.evaluations), len(r.pareto) >= 1, bool(r.evaluations["valve[0].area_mm2"].between(2, 12).all())
    (8, True, True)
    """

    variables: list
    objectives: list
    evaluations: pd.DataFrame
    start: dict
    base: dict
    seconds: float = 0.0
    x_si: np.ndarray | None = field(default=None, repr=False)

    @property
    def pareto(self):
        """The non-dominated valid designs, sorted by the first objective."""
        ev = self.evaluations[self.evaluations["valid"]]
        cols = [o.column for o in self.objectives]
        idx = non_dominated(ev[cols].to_numpy()) if len(ev) else np.zeros(0, int)
        return ev.iloc[idx].sort_values(cols[0]).reset_index(drop=True)

    def to_pandas(self):
        """The Pareto set (:attr:`pareto`): varied values with units, objectives, one row per design."""
        p = self.pareto
        return p[["design", "generation"] + [v.column for v in self.variables] + [o.column for o in self.objectives]]

    def chosen(self) -> dict:
        """``{"best_<objective>": row, ..., "knee": row}`` of the Pareto set."""
        p = self.pareto
        if not len(p):
            return {}
        cols = [o.column for o in self.objectives]
        out = {f"best_{o.name}": p.loc[p[o.column].idxmin()].to_dict() for o in self.objectives}
        out["knee"] = p.iloc[knee_index(p[cols].to_numpy())].to_dict()
        return out

    def config(self, row: dict) -> dict:
        """The complete configuration of a design row (the starting one with the varied values set)."""
        if self.x_si is None:
            raise ValueError("config: the result holds no design values (x_si)")
        data = self.base
        for k, v in enumerate(self.variables):
            data = set_value(data, v.path, float(self.x_si[int(row["design"]), k]))
        return data

    def to_toml(self, row: dict) -> str:
        """TOML text of a design (accepted by ``airspring vehicle response``), with its objectives."""
        from ..io.quantities import format_toml

        lines = [f"# airspring vehicle optimize: design {int(row['design'])} (generation {int(row['generation'])})"]
        lines += [f"#   {v.path} = {row[v.column]:.6g} {v.unit}" for v in self.variables]
        lines += [f"#   {o.name}: {o.column} = {row[o.column]:.6g}" for o in self.objectives]
        return "\n".join(lines) + "\n" + format_toml(self.config(row))

    def summary(self) -> dict:
        p = self.pareto
        ev = self.evaluations
        return {
            "designs_evaluated": int(len(ev)),
            "valid": int(ev["valid"].sum()),
            "pareto_designs": int(len(p)),
            "seconds": self.seconds,
            "objectives": [o.name for o in self.objectives],
            "start": {k: self.start.get(k) for k in [o.column for o in self.objectives] + ["valid", "note"]},
            "chosen": {
                name: {
                    c: r[c]
                    for c in [v.column for v in self.variables] + [o.column for o in self.objectives] + ["design"]
                }
                for name, r in self.chosen().items()
            },
        }

    def plot(self, path=None, title=None):
        """The conflict diagram (the paper's Figure 1): the first objective against each other one.

        All valid designs (grey), the Pareto set (line), the starting design (star), the knee and
        the extreme designs; returns the Figure.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        first, others = self.objectives[0], self.objectives[1:]
        fig = Figure(figsize=(6.5 * len(others), 5.2))
        FigureCanvasAgg(fig)
        axes = np.atleast_1d(fig.subplots(1, len(others)))
        ev, p, chosen = self.evaluations, self.pareto, self.chosen()
        for ax, o in zip(axes, others):
            ok = ev[ev["valid"]]
            ax.plot(ok[first.column], ok[o.column], "o", color="0.75", ms=4, label="designs evaluated")
            q = p.sort_values(first.column)
            ax.plot(q[first.column], q[o.column], "-o", color="C0", ms=5, label="Pareto set")
            if self.start.get("valid"):
                ax.plot(self.start[first.column], self.start[o.column], "*", color="C3", ms=15, label="starting design")
            for name, r in chosen.items():
                marker = "D" if name == "knee" else "s"
                ax.plot(r[first.column], r[o.column], marker, mfc="none", mec="k", ms=9)
                ax.annotate(
                    name.replace("_", " "),
                    (r[first.column], r[o.column]),
                    textcoords="offset points",
                    xytext=(6, 6),
                    fontsize=8,
                )
            ax.set_xlabel(first.label, fontsize=9)
            ax.set_ylabel(o.label, fontsize=9)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle(title or f"design search: {len(ev)} designs, {len(p)} non-dominated (NSGA-II)", fontsize=10)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def _start_vector(base: dict, variables) -> np.ndarray:
    """The starting values of the variables [SI] (a value left to its default starts mid-range), clipped."""
    x = []
    for v in variables:
        value = get_value(base, v.path)
        x.append(0.5 * (v.low + v.high) if value is None else min(max(value, v.low), v.high))
    return np.array(x, float)


def optimize(
    base: dict,
    variables: Sequence[DesignVariable],
    road: Road,
    speed: float,
    *,
    objectives: Sequence[str] = DEFAULT_OBJECTIVES,
    population: int = 12,
    generations: int = 5,
    judder_amplitude: float = 3e-4,
    judder_frequencies: Sequence[float] | None = None,
    seed: int = 1,
    executor: Executor | str | None = None,
    workers: int | None = None,
    progress: bool = True,
    source: str = "<config>",
    seat: tuple[float, float] = (0.0, 0.0),
) -> OptimizationResult:
    r"""Search the Pareto set of a quarter car's or a full car's design by NSGA-II (pymoo).

    Parameters
    ----------
    base : dict
        The starting configuration (a TOML dict with ``[vehicle]``): a quarter car, or a full car
        (``kind = "full"``, its axles' LFD files read in, :func:`~airspring.vehicle.config.inline_lfds`;
        paths still given are read relative to the working directory), whose variables are
        ``front.valve[0].area``, ``rear.chamber[lower].volume``, ``vehicle.front.tire_damping``, ...
    variables : sequence of DesignVariable
        What is varied (:func:`airspring.vehicle.design.parse_vary`).
    road : airspring.vehicle.road.Road
        The road of the ``comfort`` and ``road_holding`` objectives.
    speed : float
        [m/s], > 0.
    objectives : sequence of str
        At least two of :data:`OBJECTIVES` (a full car: :data:`FULL_OBJECTIVES`); default comfort
        against judder.
    population, generations : int
        NSGA-II population size and number of generations: ``population * generations``
        designs are evaluated (the starting design is one of the first generation).
    judder_amplitude : float
        Road amplitude of the judder response [m] (default 0.3 mm).
    judder_frequencies : sequence of float, optional
        [Hz]; default 11 log-spaced over :data:`JUDDER_BAND_HZ`.
    seed : int
        Seed of the search (sampling, crossover, mutation): the same seed gives the same designs.
    executor, workers, progress :
        As :func:`~airspring.analysis.sweep.sweep` (designs run in parallel).
    source : str
        What ``base`` was read from (a file name), named in errors.
    seat : (float, float)
        A full car's seat point [m] of the comfort objectives.

    Returns
    -------
    OptimizationResult

    Examples
    --------
    >>> from airspring.io.quantities import load_toml
    >>> from airspring.vehicle.design import parse_vary
    >>> from airspring.vehicle.road import iso8608
    >>> base = load_toml("examples/quarter_car.toml")
    >>> r = optimize(base, [parse_vary("valve[0].area=2mm^2:12mm^2", base)], iso8608("B", 20.0, seed=1), 20.0,
    ...              population=4, generations=2, judder_frequencies=[8, 12, 16], workers=1, progress=False)
    >>> len(r.evaluations)
    8
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    from .config import inline_lfds

    base = inline_lfds(base, source=source)
    objs = _objectives(objectives, _kind(base))
    variables = list(variables)
    if not variables:
        raise ValueError("a design search needs at least one --vary")
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed = {speed} m/s: expected a positive speed")
    if int(population) < 2 or int(generations) < 1:
        raise ValueError(
            f"population = {population}, generations = {generations}: expected a population of at "
            f"least 2 and at least one generation"
        )
    if not (np.isfinite(judder_amplitude) and judder_amplitude > 0):
        raise ValueError(f"judder amplitude = {judder_amplitude} m: expected a positive amplitude")
    freqs = (
        list(np.geomspace(*JUDDER_BAND_HZ, JUDDER_POINTS))
        if judder_frequencies is None
        else [float(f) for f in judder_frequencies]
    )
    for v in variables:  # every bound must give a configuration that builds (clear error up front)
        _check_bounds(base, v, source)
    names = [o.name for o in objs]
    xl, xu = np.array([v.low for v in variables]), np.array([v.high for v in variables])
    runner = _Runner(
        base,
        variables,
        names,
        road,
        float(speed),
        float(judder_amplitude),
        freqs,
        executor,
        workers,
        progress,
        tuple(float(c) for c in seat),
    )
    t0 = _time.perf_counter()

    class _Problem(Problem):
        def __init__(self):
            super().__init__(n_var=len(variables), n_obj=len(objs), n_ieq_constr=1, xl=xl, xu=xu)

        def _evaluate(self, X, out, *args, **kwargs):
            rows = runner.run(np.atleast_2d(X))
            F = np.array([[r[o.column] if r["valid"] else 1e30 for o in objs] for r in rows], float)
            out["F"] = F
            out["G"] = np.array([[0.0 if r["valid"] else 1.0] for r in rows])

    from scipy.stats import qmc

    # the first generation: the starting design and a Latin hypercube over the bounds (seeded)
    X0 = xl + (xu - xl) * qmc.LatinHypercube(d=len(variables), seed=int(seed)).random(int(population))
    X0[0] = _start_vector(base, variables)
    algorithm = NSGA2(pop_size=int(population), sampling=X0, eliminate_duplicates=True)
    minimize(_Problem(), algorithm, ("n_gen", int(generations)), seed=int(seed), verbose=False)
    return runner.result(objs, _time.perf_counter() - t0)


def _check_bounds(base, v, source, build=None):
    """Every bound of ``v`` gives a configuration that ``build(data, source)`` accepts (default: a quarter car);
    else a ConfigError naming ``--vary PATH``."""
    from ..io.errors import ConfigError
    from .config import build_vehicle

    build = build or build_vehicle
    for label, value in (("LOW", v.low), ("HIGH", v.high)):
        try:
            build(set_value(base, v.path, value), source)
        except ConfigError as exc:
            raise ConfigError(
                f"the bound {label} = {v.display(value):g} {v.unit} gives an invalid configuration: {exc.reason}",
                key=f"--vary {v.path}",
            ) from exc


class _Runner:
    """Evaluates populations on the sweep executors and keeps every evaluated design."""

    def __init__(self, base, variables, names, road, speed, amplitude, freqs, executor, workers, progress, seat):
        from ..analysis.sweep import default_workers

        self.base, self.variables, self.names = base, variables, names
        self.road, self.speed, self.amplitude, self.freqs = road, speed, amplitude, freqs
        self.executor, self.workers = executor, workers or default_workers()
        self.progress, self.seat = progress, seat
        self.rows, self.x, self.generation = [], [], 0

    def run(self, X: np.ndarray) -> list[dict]:
        first = len(self.x)
        designs = configurations(self.base, self.variables, X, first)
        self.x += [np.array(x, float) for x in X]
        rows = evaluate_designs(
            _evaluate_chunk,
            designs,
            (self.names, self.road, self.speed, self.amplitude, self.freqs, self.seat),
            executor=self.executor,
            workers=self.workers,
            progress=self.progress,
            label=f"generation {self.generation + 1}",
        )
        for r in rows:
            r["generation"] = self.generation
        self.rows += rows
        self.generation += 1
        return rows

    def result(self, objs, seconds) -> OptimizationResult:
        import pandas as pd

        x = np.array(self.x)
        frame = pd.DataFrame(self.rows)
        for k, v in enumerate(self.variables):
            frame.insert(2 + k, v.column, [v.display(val) for val in x[frame["design"].to_numpy(), k]])
        for o in objs:
            if o.column not in frame:
                frame[o.column] = np.nan
        frame["valid"] = frame["valid"].fillna(False).astype(bool)
        frame["note"] = frame["note"].fillna("")
        order = ["design", "generation"] + [v.column for v in self.variables] + [o.column for o in objs]
        frame = frame[order + [c for c in frame.columns if c not in order]]
        return OptimizationResult(self.variables, objs, frame, frame.iloc[0].to_dict(), self.base, seconds, x)
