r"""Global (variance-based, Sobol') sensitivity of a characteristic to configuration values varied together.

The paper's section 3.2 varies one parameter at a time. :func:`sensitivity` varies several
configuration values (:mod:`airspring.vehicle.design` paths such as ``valve[0].area``,
``chamber[upper].volume``, ``initial.pressure`` or ``vehicle.body_mass``), each uniform between
its bounds, all together, and apportions the variance of each metric among them:

.. math:: S_i = \frac{V[E(Y \mid X_i)]}{V(Y)}, \qquad
          S_{T,i} = \frac{E[V(Y \mid X_{\sim i})]}{V(Y)}

(first-order and total indices). :math:`S_i` is the share of the variance that :math:`X_i`
explains alone, :math:`S_{T,i}` its share including every interaction; :math:`S_{T,i} \approx 0`
means the parameter can be fixed anywhere in its range. The estimates and their bootstrap
confidence intervals are SALib's [1]_ [2]_: Saltelli's extension of the Sobol' sequence
(``SALib.sample.sobol``, second-order indices off) with ``samples`` :math:`N` base points gives
:math:`N (D + 2)` evaluations for :math:`D` parameters; ``SALib.analyze.sobol`` estimates the
indices (Saltelli 2010 for :math:`S_i`, Jansen for :math:`S_{T,i}`). :math:`N` is a power of two
(the balance properties of the Sobol' sequence hold for :math:`N = 2^m`).

Every evaluation builds the varied configuration and computes what the metrics need, on the sweep
executors (a local process pool or any ``concurrent.futures.Executor``, e.g. dask) with a
progress bar. An evaluation that did not converge, is not physically valid or failed is counted
per metric; the indices of a metric are computed only when every one of its evaluations is
usable (a Sobol' estimate needs them all, and one over unconverged values would not be a
property of the model): otherwise they are NaN and the result says how many were not.

Metrics (:data:`METRICS`): the rig's ``cdyn``, ``cdyn_gas``, ``wd``, ``wd_gas``, ``loss_angle`` (the
periodic state at one amplitude and frequency, :func:`~airspring.analysis.harmonic.characterize`),
the linear theory's ``c0`` and ``c_inf`` (eqs. (1), (5): closed forms, no integration), and for a
quarter car the design objectives ``comfort``, ``road_holding`` and ``judder``
(:data:`~airspring.vehicle.optimize.OBJECTIVES`).

References
----------
.. [1] A. Saltelli et al., "Variance based sensitivity analysis of model output. Design and
   estimator for the total sensitivity index", Comput. Phys. Commun. 181 (2010) 259-270.
.. [2] J. Herman, W. Usher, "SALib: an open-source Python library for sensitivity analysis",
   J. Open Source Softw. 2 (2017) 97; T. Iwanaga, W. Usher, J. Herman, Socio-Environmental
   Systems Modelling 4 (2022) 18155.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..io.errors import ConfigError, did_you_mean
from .design import DesignVariable, parse_vary
from .optimize import JUDDER_BAND_HZ, JUDDER_POINTS, OBJECTIVES, configurations, evaluate_designs

if TYPE_CHECKING:
    import os
    from concurrent.futures import Executor

    import pandas as pd

    from .road import Road

__all__ = [
    "Metric",
    "METRICS",
    "DEFAULT_METRICS",
    "CONF_LEVEL",
    "RESAMPLES",
    "INDEX_COLUMNS",
    "MAX_SAMPLES",
    "check_samples",
    "saltelli_sample",
    "sobol_indices",
    "SensitivityResult",
    "prepare",
    "sensitivity",
]

#: confidence level of the bootstrap intervals, and the number of bootstrap resamples
CONF_LEVEL, RESAMPLES = 0.95, 1000
#: the columns of :meth:`SensitivityResult.to_pandas`
INDEX_COLUMNS = ("metric", "parameter", "S1", "S1_conf", "ST", "ST_conf")
#: the largest base sample size (2^20)
MAX_SAMPLES = 1 << 20
#: evaluations per task of the executors (the progress bar moves task by task)
CHUNK = 16


@dataclass(frozen=True)
class Metric:
    """A scalar characteristic: its name, table column, axis label and what computes it.

    ``needs``: ``"rig"`` (the periodic state at one amplitude and frequency), ``"linear"`` (the
    linear theory's closed forms), ``"ride"`` or ``"judder"`` (a quarter car's design objectives).
    """

    name: str
    column: str
    label: str
    needs: str

    @property
    def vehicle(self) -> bool:
        return self.needs in ("ride", "judder")


METRICS: dict[str, Metric] = {
    m.name: m
    for m in (
        Metric("cdyn", "cdyn_n_per_mm", "c_dyn [N/mm]", "rig"),
        Metric("cdyn_gas", "cdyn_gas_n_per_mm", "c_dyn of the gas [N/mm]", "rig"),
        Metric("wd", "wd_j", "W_d [J]", "rig"),
        Metric("wd_gas", "wd_gas_j", "W_d of the gas [J]", "rig"),
        Metric("loss_angle", "loss_angle_deg", "loss angle [deg]", "rig"),
        Metric("c0", "c0_n_per_mm", "c_0, valves open (eq. 1) [N/mm]", "linear"),
        Metric("c_inf", "c_inf_n_per_mm", "c_inf, valves closed (eq. 5) [N/mm]", "linear"),
        *(Metric(o.name, o.column, o.label, o.needs) for o in OBJECTIVES.values()),
    )
}
DEFAULT_METRICS = ("cdyn", "wd", "loss_angle")


def _metrics(names) -> list[Metric]:
    out = []
    for n in names:
        if n not in METRICS:
            raise ValueError(f"unknown metric {n!r}{did_you_mean(n, METRICS)}; expected one of {', '.join(METRICS)}")
        if METRICS[n] in out:
            raise ValueError(f"metric {n!r} is given twice")
        out.append(METRICS[n])
    if not out:
        raise ValueError(f"no metric: expected at least one of {', '.join(METRICS)}")
    return out


def check_samples(samples) -> int:
    """``samples`` (the base sample size N) as an int: a power of two >= 2, else a ValueError saying why."""
    import numbers

    if isinstance(samples, bool) or not isinstance(samples, numbers.Integral):
        raise ValueError(f"samples = {samples!r}: expected a whole number, a power of two >= 2 (the base sample size)")
    n = int(samples)
    if n < 2 or n & (n - 1):
        raise ValueError(
            f"samples = {n}: expected a power of two >= 2 (2, 4, 8, ..., 1024): the base sample size of "
            f"SALib's Sobol' sampling, whose balance properties hold for N = 2^m"
        )
    if n > MAX_SAMPLES:
        raise ValueError(
            f"samples = {n}: expected at most {MAX_SAMPLES} (2^20): N x (D + 2) evaluations, each a "
            f"model to build and solve"
        )
    return n


def _problem(variables) -> dict:
    return {
        "num_vars": len(variables),
        "names": [v.path for v in variables],
        "bounds": [[v.low, v.high] for v in variables],
    }


def saltelli_sample(variables: Sequence[DesignVariable], samples: int, seed: int = 1) -> np.ndarray:
    """The :math:`N (D + 2)` points [SI] of SALib's Saltelli/Sobol' sampling over the bounds of ``variables``.

    Uniform over each variable's ``[low, high]``; scrambled Sobol' sequence seeded with ``seed``;
    second-order indices off.
    """
    from SALib.sample import sobol as sobol_sample

    return sobol_sample.sample(_problem(variables), check_samples(samples), calc_second_order=False, seed=int(seed))


def sobol_indices(variables: Sequence[DesignVariable], Y, seed: int = 1, conf_level: float = CONF_LEVEL) -> dict:
    """First-order and total Sobol' indices of ``Y`` (values at :func:`saltelli_sample`'s points, in order).

    Returns ``{"S1", "S1_conf", "ST", "ST_conf"}`` (arrays over the variables; ``*_conf`` the
    half-widths of the bootstrap intervals at ``conf_level``), SALib's estimates. A ``Y`` without
    variance has no indices (a ValueError).
    """
    from SALib.analyze import sobol as sobol_analyze

    Y = np.asarray(Y, float)
    if not np.all(np.isfinite(Y)):
        raise ValueError(f"{int((~np.isfinite(Y)).sum())} of {len(Y)} values are not finite: no indices")
    if not np.var(Y) > 0:
        raise ValueError("the metric does not vary over the bounds: its variance is 0, no indices")
    res = sobol_analyze.analyze(
        _problem(variables),
        Y,
        calc_second_order=False,
        num_resamples=RESAMPLES,
        conf_level=conf_level,
        print_to_console=False,
        seed=int(seed),
    )
    return {k: np.asarray(res[k], float) for k in ("S1", "S1_conf", "ST", "ST_conf")}


@dataclass(frozen=True)
class _Plan:
    """What every evaluation computes (pickled to the workers)."""

    metrics: tuple
    amplitude: float | None
    frequency: float | None
    road: object = None
    speed: float | None = None
    judder_amplitude: float = 3e-4
    judder_frequencies: tuple = ()

    def needs(self, what) -> bool:
        return any(METRICS[m].needs in what for m in self.metrics)


def _rig_model(data, source, plan):
    """The LFD of ``data``, its stroke checked against the plan's amplitude (ValueError naming it)."""
    from .config import build_lfd

    model = build_lfd(data, source)
    if plan.amplitude is not None:
        model.check_stroke(-plan.amplitude, plan.amplitude)
    return model


def _car(data, source):
    from .config import build_quarter_car

    return build_quarter_car(data, source)


def _evaluate_one(k, data, plan: _Plan) -> dict:
    """One evaluation: the metric columns, ``ok_<needs>`` per kind of computation and a ``note``."""
    from ..analysis.harmonic import characterize
    from ..analysis.linear import c0, c_inf
    from ..analysis.sweep import POINT_ERRORS
    from .optimize import evaluate_design

    row, notes, source = {"design": k}, [], f"<evaluation {k}>"
    t0 = _time.perf_counter()

    def failed(exc, *kinds):
        row.update({f"ok_{k}": False for k in kinds})
        notes.append(f"{type(exc).__name__}: {' '.join(str(exc).split())}")

    model = None
    if plan.needs(("rig", "linear")):
        try:
            model = _rig_model(data, source, plan)
        except POINT_ERRORS as exc:
            failed(exc, "rig", "linear")
    if model is not None and plan.needs(("linear",)):
        row.update(c0_n_per_mm=c0(model) * 1e-3, c_inf_n_per_mm=c_inf(model) * 1e-3, ok_linear=True)
    if model is not None and plan.needs(("rig",)):
        try:
            assert plan.amplitude is not None and plan.frequency is not None  # prepare() checked them
            s = characterize(model, plan.amplitude, plan.frequency).summary()
        except POINT_ERRORS as exc:
            failed(exc, "rig")
        else:
            row.update({m.column: s[m.column] for m in METRICS.values() if m.needs == "rig"})
            row.update(converged=s["converged"], valid=s["valid"], ok_rig=bool(s["converged"] and s["valid"]))
            if not row["ok_rig"]:
                notes.append(
                    "rig: "
                    + "; ".join(
                        [
                            w
                            for w, bad in (("not converged", not s["converged"]), (s["validity"], not s["valid"]))
                            if bad
                        ]
                    )
                )
    if plan.needs(("ride", "judder")):
        names = [m for m in plan.metrics if METRICS[m].vehicle]
        # a quarter car's judder needs no speed (prepare() asks for one where a ride or a full car needs it)
        speed = float("nan") if plan.speed is None else plan.speed
        r = evaluate_design(
            data, names, plan.road, speed, plan.judder_amplitude, plan.judder_frequencies, source=source
        )
        r.pop("seconds", None)
        valid, note = r.pop("valid"), r.pop("note")
        row.update(r, ok_vehicle=bool(valid))
        if note:
            notes.append(f"vehicle: {note}")
    row.update(note="; ".join(notes), seconds=_time.perf_counter() - t0)
    return row


def _evaluate_chunk(designs, plan):
    """Worker: evaluate a list of (index, configuration) -> rows (a task of the sweep executors)."""
    import multiprocessing

    if multiprocessing.current_process().name != "MainProcess":
        from ..numerics.shooting import set_jacobian_threads

        set_jacobian_threads(1)
    return [_evaluate_one(k, d, plan) for k, d in designs]


def _ok_column(metric: Metric) -> str:
    return "ok_vehicle" if metric.vehicle else f"ok_{metric.needs}"


@dataclass
class SensitivityResult:
    """The Sobol' indices of :func:`sensitivity` and every evaluation behind them.

    Attributes
    ----------
    variables : list of DesignVariable
    metrics : list of Metric
    indices : pandas.DataFrame
        One row per (metric, parameter): :data:`INDEX_COLUMNS` (NaN where a metric's indices were
        not computed, :attr:`notes` says why).
    evaluations : pandas.DataFrame
        One row per evaluation (``design`` in SALib's order): the varied values with units, the
        metric columns, ``ok_*`` per kind of computation, ``note``.
    samples, seed : int
        The base sample size N and the seed.
    notes : dict
        metric name -> why its indices were not computed (absent when they were).
    not_ok : dict
        metric name -> its number of evaluations that did not converge, are not valid or failed.
    settings : dict
        What was evaluated (amplitude, frequency, speed, ...), for the record.
    seconds : float
        Wall time.

    Examples
    --------
    >>> import airspring as asp
    >>> vary = ["initial.pressure=8bar:10bar", "valve[0].area=2mm^2:8mm^2"]
    >>> r = asp.sensitivity("examples/lfd_2chamber.toml", vary, metrics=["c_inf"], samples=8, workers=1,
    ...                     progress=False)
    >>> r.ok, len(r.evaluations), r.samples                     # N (D + 2) evaluations of N = 8
    (True, 32, 8)
    >>> ev = r.evaluations
    >>> ratio = ev["c_inf_n_per_mm"] / ev["initial.pressure_bar"]             # [N/mm per bar]
    >>> round(float(ratio.std() / ratio.mean()), 12)                          # c_inf ~ p0 (eq. (5)), no valve in it
    0.0
    >>> list(r.indices.columns)
    ['metric', 'parameter', 'S1', 'S1_conf', 'ST', 'ST_conf']
    """

    variables: list
    metrics: list
    indices: pd.DataFrame
    evaluations: pd.DataFrame
    samples: int
    seed: int
    notes: dict = field(default_factory=dict)
    not_ok: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    seconds: float = 0.0

    def to_pandas(self):
        """The indices: one row per metric and parameter, :data:`INDEX_COLUMNS`."""
        return self.indices

    @property
    def ok(self) -> bool:
        """Every metric's evaluations converged and are valid, and every metric has its indices."""
        return not self.notes and not any(self.not_ok.values())

    def summary(self) -> dict:
        """The record of the study (JSON-ready): the problem, the counts, the indices."""
        return {
            "method": "Sobol' indices (SALib: Saltelli sampling, second order off; bootstrap intervals)",
            "samples": self.samples,
            "evaluations": int(len(self.evaluations)),
            "evaluations_rule": "samples * (parameters + 2)",
            "seed": self.seed,
            "conf_level": CONF_LEVEL,
            "resamples": RESAMPLES,
            "seconds": self.seconds,
            **self.settings,
            "parameters": [
                {"path": v.path, "low": v.display(v.low), "high": v.display(v.high), "unit": v.unit}
                for v in self.variables
            ],
            "metrics": [m.name for m in self.metrics],
            "not_ok": dict(self.not_ok),
            "notes": dict(self.notes),
            "ok": self.ok,
            "indices": self.indices.to_dict(orient="records"),
        }

    def plot(self, path=None, title=None):
        """The indices as bars with their confidence intervals: one panel per metric, S1 and ST per parameter."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        n, d = len(self.metrics), len(self.variables)
        fig = Figure(figsize=(max(5.0, 1.1 * d + 2.5), 2.9 * n + 0.6))
        FigureCanvasAgg(fig)
        axes = np.atleast_1d(fig.subplots(n, 1, squeeze=False)[:, 0])
        x = np.arange(d)
        for ax, m in zip(axes, self.metrics):
            t = self.indices[self.indices["metric"] == m.name]
            for off, key, color in ((-0.2, "S1", "C0"), (0.2, "ST", "C1")):
                ax.bar(
                    x + off,
                    t[key],
                    0.38,
                    yerr=t[f"{key}_conf"],
                    capsize=3,
                    color=color,
                    label={"S1": "first order S1", "ST": "total ST"}[key],
                )
            ax.set_xticks(x, [v.path for v in self.variables], fontsize=8)
            ax.set_ylabel("index [-]")
            ax.axhline(0.0, color="k", lw=0.6)
            bad = self.not_ok.get(m.name, 0)
            label = m.label + (f" -- not computed: {self.notes[m.name]}" if m.name in self.notes else "")
            label += f" ({bad} of {len(self.evaluations)} evaluations not usable)" if bad else ""
            ax.set_title(label, fontsize=9)
            ax.grid(True, axis="y", alpha=0.3)
            ax.legend(fontsize=8)
        fig.suptitle(
            title
            or f"Sobol' indices, N = {self.samples} ({len(self.evaluations)} evaluations), "
            f"{int(CONF_LEVEL * 100)} % intervals",
            fontsize=10,
        )
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig


def _config(config, source):
    """``(data, source)`` of a configuration dict or file."""
    if isinstance(config, dict):
        return config, source
    from ..io.quantities import load_toml
    from .config import _named

    return _named(load_toml(config), config), str(config)


def _variables(vary, data) -> list[DesignVariable]:
    out: list[DesignVariable] = []
    for v in vary:
        v = parse_vary(v, data) if isinstance(v, str) else v
        if not isinstance(v, DesignVariable):
            raise TypeError(f"vary: expected 'PATH=LOW:HIGH' strings or DesignVariable, got {type(v).__name__}")
        if any(v.path == w.path for w in out):
            raise ConfigError("is varied twice", key=f"--vary {v.path}")
        out.append(v)
    if not out:
        raise ValueError("a sensitivity study needs at least one varied value (vary)")
    return out


def _plan(data, metrics, amplitude, frequency, road, speed, judder_amplitude, judder_frequencies, source) -> _Plan:
    """The checked inputs of the evaluations (ValueError naming what is wrong or missing)."""
    from ..io.arguments import real_number
    from .config import vehicle_kind

    names = tuple(m.name for m in metrics)
    rig = any(m.needs == "rig" for m in metrics)
    if rig:
        amplitude = real_number(amplitude, "amplitude", "m", minimum=0.0) if amplitude is not None else None
        frequency = real_number(frequency, "frequency", "Hz", minimum=0.0) if frequency is not None else None
        if amplitude is None or frequency is None:
            raise ValueError(
                f"the rig metrics ({', '.join(m.name for m in metrics if m.needs == 'rig')}) need an "
                f"amplitude and a frequency"
            )
    vehicle = [m.name for m in metrics if m.vehicle]
    if vehicle:
        if not isinstance(data, dict) or "vehicle" not in data or vehicle_kind(data) != "quarter":
            what = "a full car" if isinstance(data, dict) and "vehicle" in data else "an LFD without a [vehicle] table"
            raise ConfigError(
                f"the vehicle metric {vehicle[0]!r} needs a quarter car's configuration (a [vehicle] "
                f"table); this one is {what}",
                source=source,
            )
        if any(OBJECTIVES[n].needs == "ride" for n in vehicle):
            if road is None or speed is None:
                ride = ", ".join(n for n in vehicle if OBJECTIVES[n].needs == "ride")
                raise ValueError(f"the vehicle metrics of a ride ({ride}) need a road and a speed")
            speed = real_number(speed, "speed", "m/s", minimum=0.0)
        judder_amplitude = real_number(judder_amplitude, "judder_amplitude", "m", minimum=0.0)
    freqs = tuple(
        float(f)
        for f in (np.geomspace(*JUDDER_BAND_HZ, JUDDER_POINTS) if judder_frequencies is None else judder_frequencies)
    )
    return _Plan(
        names, amplitude if rig else None, frequency if rig else None, road, speed, float(judder_amplitude), freqs
    )


def _builder(plan: _Plan):
    """``build(data, source)`` that raises a ConfigError where a configuration cannot be evaluated."""

    def build(data, source):
        if plan.needs(("rig", "linear")):
            try:
                _rig_model(data, source, plan)
            except ConfigError:
                raise
            except ValueError as exc:
                raise ConfigError(" ".join(str(exc).split())) from exc
        if plan.needs(("ride", "judder")):
            _car(data, source)

    return build


def prepare(
    config,
    vary,
    metrics,
    amplitude=None,
    frequency=None,
    road=None,
    speed=None,
    judder_amplitude=3e-4,
    judder_frequencies=None,
    source="<config>",
):
    """The checked inputs of :func:`sensitivity` -> ``(data, source, variables, plan)``, before any evaluation.

    Raises a ConfigError (or ValueError) for a configuration, a varied value or a bound that cannot
    be evaluated: every bound of every variable builds (and, for the rig, admits the amplitude).
    """
    from .optimize import _check_bounds

    metric_list = _metrics([m.name if isinstance(m, Metric) else m for m in metrics])
    data, source = _config(config, source)
    variables = _variables(vary, data)
    plan = _plan(data, metric_list, amplitude, frequency, road, speed, judder_amplitude, judder_frequencies, source)
    build = _builder(plan)
    build(data, source)
    for v in variables:  # every bound must give a configuration that can be evaluated (clear error up front)
        _check_bounds(data, v, source, build)
    return data, source, variables, plan


def sensitivity(
    config: str | os.PathLike[str] | dict,
    vary: Sequence[str | DesignVariable],
    *,
    metrics: Sequence[str] = DEFAULT_METRICS,
    amplitude: float | None = None,
    frequency: float | None = None,
    road: Road | None = None,
    speed: float | None = None,
    judder_amplitude: float = 3e-4,
    judder_frequencies: Sequence[float] | None = None,
    samples: int = 64,
    seed: int = 1,
    executor: Executor | str | None = None,
    workers: int | None = None,
    progress: bool = True,
    source: str = "<config>",
) -> SensitivityResult:
    r"""Sobol' first-order and total indices of ``metrics`` over configuration values varied uniformly together.

    Parameters
    ----------
    config : dict or path
        The configuration (a TOML file or its dict): an LFD, or a quarter car for the vehicle metrics.
    vary : sequence of str or DesignVariable
        ``"PATH=LOW:HIGH"`` with units (:func:`~airspring.vehicle.design.parse_vary`), e.g.
        ``"valve[0].area=2mm^2:12mm^2"``; each uniform over its bounds.
    metrics : sequence of str
        Names of :data:`METRICS` (default c_dyn, W_d and the loss angle), all from the same evaluations.
    amplitude, frequency : float, optional
        [m], [Hz]: the rig's operating point (needed by the rig metrics).
    road, speed :
        A :class:`~airspring.vehicle.road.Road` and [m/s] (needed by ``comfort`` and ``road_holding``).
    judder_amplitude, judder_frequencies :
        As :func:`~airspring.vehicle.optimize.optimize` (the ``judder`` metric).
    samples : int
        The base sample size N, a power of two: N (D + 2) evaluations for D varied values.
    seed : int
        Seed of the scrambled Sobol' sequence and of the bootstrap.
    executor, workers, progress :
        As :func:`~airspring.analysis.sweep.sweep` (evaluations run in parallel).
    source : str
        What ``config`` was read from when it is a dict (named in errors).

    Returns
    -------
    SensitivityResult

    Examples
    --------
    c_inf (eq. (5)) is proportional to the pressure and has no valve in it: exactly ST = 1 and 0.

    >>> r = sensitivity("examples/lfd_2chamber.toml", ["initial.pressure=8bar:10bar",
    ...                 "valve[0].area=2mm^2:8mm^2"], metrics=["c_inf"], samples=32, workers=1, progress=False)
    >>> len(r.evaluations), r.ok                  # N (D + 2) evaluations
    (128, True)
    >>> print(r.to_pandas()[["parameter", "ST", "ST_conf"]].round(2).to_string(index=False))
           parameter   ST  ST_conf
    initial.pressure 1.02     0.33
       valve[0].area 0.00     0.00
    """
    import pandas as pd

    from ..analysis.sweep import default_workers
    from ..io.arguments import optional_workers

    t0 = _time.perf_counter()
    metric_list = _metrics(metrics)
    n = check_samples(samples)
    seed = int(seed)
    if seed < 0:
        raise ValueError(f"seed = {seed}: expected a non-negative integer")
    workers = optional_workers(workers) or default_workers()
    data, source, variables, plan = prepare(
        config, vary, metric_list, amplitude, frequency, road, speed, judder_amplitude, judder_frequencies, source
    )
    X = saltelli_sample(variables, n, seed)
    designs = configurations(data, variables, X)
    parts = max(workers, -(-len(designs) // CHUNK)) if executor is None else len(designs)
    warm = None
    if plan.needs(("rig",)):  # the compiled kernels loaded here before the local workers fork (they inherit them)
        from ..analysis.sweep import _warm_compiled_code

        warm = lambda: _warm_compiled_code(_rig_model(data, source, plan))  # noqa: E731
    rows = evaluate_designs(
        _evaluate_chunk,
        designs,
        (plan,),
        executor=executor,
        workers=workers,
        progress=progress,
        label="sensitivity",
        parts=parts,
        warm=warm,
    )
    ev = pd.DataFrame(rows)
    for k, v in enumerate(variables):
        ev.insert(1 + k, v.column, [v.display(x) for x in X[:, k]])
    for m in metric_list:
        for col in (m.column, _ok_column(m)):
            if col not in ev:
                ev[col] = np.nan
    ev["note"] = ev["note"].fillna("")
    records, notes, not_ok = [], {}, {}
    for m in metric_list:
        y = ev[m.column].to_numpy(float)
        usable = ev[_ok_column(m)].eq(1).to_numpy() & np.isfinite(y)  # True (or 1.0), not NaN
        not_ok[m.name] = int((~usable).sum())
        idx = {k: np.full(len(variables), np.nan) for k in ("S1", "S1_conf", "ST", "ST_conf")}
        if not_ok[m.name]:
            notes[m.name] = (
                f"{not_ok[m.name]} of {len(y)} evaluations did not converge, are not physically valid "
                f"or failed (see evaluations: note)"
            )
        else:
            try:
                idx = sobol_indices(variables, y, seed)
            except ValueError as exc:
                notes[m.name] = str(exc)
        records += [
            {"metric": m.name, "parameter": v.path, **{k: float(idx[k][j]) for k in idx}}
            for j, v in enumerate(variables)
        ]
    settings = {
        "amplitude_mm": None if plan.amplitude is None else plan.amplitude * 1e3,
        "frequency_hz": plan.frequency,
        "speed_m_s": plan.speed if any(METRICS[m].needs == "ride" for m in plan.metrics) else None,
        "judder_amplitude_mm": plan.judder_amplitude * 1e3 if "judder" in plan.metrics else None,
    }
    return SensitivityResult(
        variables,
        metric_list,
        pd.DataFrame(records, columns=list(INDEX_COLUMNS)),
        ev,
        n,
        seed,
        notes,
        not_ok,
        settings,
        _time.perf_counter() - t0,
    )
