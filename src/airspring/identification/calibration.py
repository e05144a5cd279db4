r"""Calibration of a whole LFD against test-rig records (paper section 4, Figure 8).

"The existing model is calibrated based on an existing air spring air damping hardware": chosen
parameters of the model -- valve discharge coefficient, heat transfer coefficient, bellows
element parameters -- are fitted by nonlinear least squares to the measured dynamic stiffness
and dissipated energy of a set of harmonic rig records (:func:`~airspring.analysis.records.analyze_directory`).

Residuals are relative: :math:`(c_{sim} - c_{meas})/c_{meas}` and
:math:`w\,(W_{sim} - W_{meas})/W_{meas}` per record. Parameters are fitted in log space (they are
positive); confidence intervals come from the Jacobian at the optimum,
:math:`\mathrm{cov} = s^2 (J^T J)^{-1}` with :math:`s^2` the residual variance; an interval is cut at
the parameter's physical limit (a discharge coefficient is at most 1).

**Whether the fit is good.** A search that stops is not yet a fit that follows the records. Two
more checks (:meth:`CalibrationResult.problems`): a parameter that ends on its bound (the data
pull it beyond its physical range: the model lacks something the records show), and the
*noise ratio*, the RMS over the fitted records of the residuals divided by the records' own
standard errors (``cdyn_se_n_per_mm``, ``wd_se_j`` of the records' analysis). A model that
explains the records up to their noise has a ratio about 1; above :data:`NOISE_RATIO_LIMIT` the
residuals are systematic, not noise.

**Uncertainty of what is held fixed.** The bellows identified from the DMA and the pleat tests
is not exact, and its errors move the fitted gas parameters. ``nuisance`` names parameters of
the registry that stay at their values but carry a relative 1-sigma uncertainty
:math:`\sigma_b` (e.g. ``{"masing.scale": 0.005}``); their effect is propagated to first order:
with :math:`J_b` the residuals' sensitivity to them, the fitted parameters move by
:math:`A\,\delta b`, :math:`A = -(J^TJ)^{-1}J^TJ_b`, and

.. math:: \mathrm{cov} = s^2 (J^T J)^{-1} + A\,\mathrm{diag}(\sigma_b^2)\,A^T.

:func:`bellows_nuisance` derives the :math:`\sigma_b` from the identification results. The simulated
points are periodic steady states (the records are taken at the periodic state), each warm-started
from its own solution at the previous parameter vector.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from ..analysis.harmonic import characterize
from ..physics.elements import Coulomb, Masing, Maxwell, Spring

if TYPE_CHECKING:
    import pandas as pd

    from ..model import LFD

__all__ = [
    "Parameter",
    "PARAMETERS",
    "CalibrationResult",
    "calibrate",
    "simulate_records",
    "bellows_nuisance",
    "simulated_curves",
    "FD_STEP",
    "NOISE_RATIO_LIMIT",
    "HEAT_LAW_PARAMETERS",
    "with_heat_law",
    "aicc_least_squares",
    "compare_heat_laws",
]


#: finite-difference step of the calibration Jacobian in log-parameter space (0.1 %)
FD_STEP = 1e-3

#: largest noise ratio (RMS of the residuals over the records' standard errors) of a fit that follows its
#: records: a model right up to the noise has about 1 (the synthetic records fitted with their generating
#: model give 0.95-1.1); ten times the noise is a systematic misfit, not a chance one
NOISE_RATIO_LIMIT = 10.0


@dataclass(frozen=True)
class Parameter:
    """A calibratable parameter: how to read it from a model and how to set it (SI)."""

    name: str
    unit: str
    get: Callable
    set: Callable
    needs: type | None = None  # the element kind the model must have
    upper: float = float("inf")  # largest physical value (a discharge coefficient is at most 1)


def _elements_of(model, cls):
    return [e for e in model.elements if isinstance(e, cls)]


def _replace_elements(model, cls, fn):
    return model.replace(elements=tuple(fn(e) if isinstance(e, cls) else e for e in model.elements))


def _need(model, cls, name):
    if not _elements_of(model, cls):
        raise ValueError(f"calibration parameter {name!r} needs a {cls.kind} element in the model")


def _conduction(model):
    """The LFD's conduction law (:class:`~airspring.physics.heat.ConductionHeatTransfer`), or ValueError."""
    law = model.heat_transfer
    if law is None or law.kind != "conduction":
        raise ValueError(
            "calibration parameter 'heat_transfer.conductivity' needs [heat_transfer] kind = "
            f'"conduction" in the model; it has the {(law.kind if law else "constant")!r} law'
        )
    return law


def _discharge_coefficient(model):
    alphas = [v.discharge_coefficient for v in model.valves if hasattr(v, "discharge_coefficient")]
    if not alphas:
        raise ValueError(
            "calibration parameter 'discharge_coefficient' needs an orifice or pressure-limiting valve in the model"
        )
    return float(np.mean(alphas))


#: Registry of the parameters :func:`calibrate` can fit (one alpha for all orifice-type valves).
PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter(
            "discharge_coefficient",
            "",
            _discharge_coefficient,
            lambda m, x: m.replace(
                valves=tuple(
                    replace(v, discharge_coefficient=x) if hasattr(v, "discharge_coefficient") else v for v in m.valves
                )
            ),
            upper=1.0,
        ),
        Parameter(
            "heat_transfer_coefficient",
            "W/(m^2*K)",
            lambda m: m.heat_transfer_coefficient,
            lambda m, x: m.replace(heat_transfer_coefficient=x),
        ),
        Parameter(
            "heat_transfer.conductivity",
            "W/(m*K)",
            lambda m: _conduction(m).conductivity,
            lambda m, x: m.replace(heat_transfer=_conduction(m).replace(conductivity=x)),
        ),
        Parameter(
            "coulomb.slip_force",
            "N",
            lambda m: float(_elements_of(m, Coulomb)[0].slip_force),
            lambda m, x: _replace_elements(m, Coulomb, lambda e: replace(e, slip_force=x)),
            Coulomb,
        ),
        Parameter(
            "spring.stiffness",
            "N/m",
            lambda m: float(_elements_of(m, Spring)[0].stiffness),
            lambda m, x: _replace_elements(m, Spring, lambda e: replace(e, stiffness=x)),
            Spring,
        ),
        Parameter(
            "masing.scale",
            "",
            lambda m: 1.0,
            lambda m, x: _replace_elements(
                m, Masing, lambda e: Masing(tuple(np.array(e.stiffness) * x), tuple(np.array(e.slip_force) * x))
            ),
            Masing,
        ),
        Parameter(
            "maxwell.scale",
            "",
            lambda m: 1.0,
            lambda m, x: _replace_elements(
                m,
                Maxwell,
                lambda e: Maxwell(tuple(np.array(e.stiffness) * x), e.relaxation_time, e.elastic_stiffness * x),
            ),
            Maxwell,
        ),
    )
}


@dataclass
class CalibrationResult:
    """Fitted parameters with 95 % confidence intervals, the calibrated model and the residuals per record.

    Attributes
    ----------
    names : list of str
        The fitted parameters (:data:`PARAMETERS`).
    values, ci_low, ci_high : ndarray
        Their values and 95 % confidence intervals [SI].
    model : LFD
        The calibrated model.
    table : pandas.DataFrame
        One row per record, the ones outside the fit window too (``fitted`` False): measured and
        simulated c_dyn [N/mm] (and its gas and bellows parts) and W_d [J], errors in %.
    cost : float
        Half the sum of the squared (weighted) residuals at the solution [-].
    converged : bool
        The least-squares search ended on its convergence test and every record's simulation converged.
    message : str
        The search's own report.
    evaluations : int
        Model evaluations (each simulates every record).
    label : str
        A name for the result.
    start : ndarray, optional
        The starting values [SI].
    sd_fit, sd_nuisance : ndarray, optional
        Log-space 1-sigma of each value from the residuals alone and from the nuisance parameters.
    nuisance : dict
        Registry name -> relative 1-sigma [-] of the parameters held at their values.
    at_bound : tuple of str
        The fitted parameters that ended on their bound.
    noise_ratio : float
        RMS of the residuals over the records' standard errors (NaN: none given).

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.io.config import merge_fragment
    >>> from airspring.io.quantities import load_toml
    >>> truth = {k: v for k, v in load_toml("tests/data/truth.toml").items() if k != "noise"}
    >>> data = merge_fragment(merge_fragment(load_toml("examples/lfd_2chamber.toml"), truth),
    ...                       {"valve": {"discharge_coefficient": 0.6}})     # the generating model, alpha from 0.6
    >>> records = asp.analyze_directory("tests/data/rig", pattern="a2mm_f*.csv")         # 7 synthetic records
    >>> c = asp.calibrate(asp.build_model(data), records, ["discharge_coefficient"], fmin=0.8, fmax=6.0)
    >>> c.table["fitted"].tolist()                                   # 1, 2 and 5 Hz fitted; the others shown
    [False, False, True, True, True, False, False]
    >>> round(float(c.values[0]), 3), bool(c.model.valves[0].discharge_coefficient == c.values[0])
    (0.85, True)
    """

    names: list
    values: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    model: LFD
    table: pd.DataFrame  # record, measured, simulated, errors
    cost: float
    converged: bool
    message: str
    evaluations: int
    label: str = ""
    start: np.ndarray | None = field(default=None, repr=False)
    sd_fit: np.ndarray | None = field(default=None, repr=False)  # log-space 1-sigma from the residuals alone
    sd_nuisance: np.ndarray | None = field(default=None, repr=False)  # log-space 1-sigma from the nuisance parameters
    nuisance: dict = field(default_factory=dict)
    at_bound: tuple = ()  # the fitted parameters that ended on their bound
    noise_ratio: float = float("nan")  # RMS of the residuals over the records' standard errors (nan: none given)

    def problems(self) -> list:
        """Why the fit does not follow the records (empty: it does): no convergence, a parameter on its
        bound, residuals above :data:`NOISE_RATIO_LIMIT` times the records' noise."""
        out = [] if self.converged else [f"the search did not converge ({self.message})"]
        for name in self.at_bound:
            out.append(
                f"{name} ended on its bound {PARAMETERS[name].upper:g} (its largest physical value): "
                "the records pull it beyond what the model can be"
            )
        if self.noise_ratio > NOISE_RATIO_LIMIT:
            out.append(
                f"the residuals are {self.noise_ratio:.3g} times the records' noise (RMS of the residuals "
                f"over the records' standard errors; a model that follows the records has about 1, "
                f"the limit is {NOISE_RATIO_LIMIT:g})"
            )
        return out

    def to_toml(self) -> str:
        """The complete calibrated model as a configuration (``airspring check`` accepts it; SI units)."""
        from ..io.config import model_to_toml

        return model_to_toml(self.model)

    def parameters(self) -> dict:
        """name -> (value, low, high), SI."""
        return {
            n: (float(v), float(a), float(b)) for n, v, a, b in zip(self.names, self.values, self.ci_low, self.ci_high)
        }

    def to_toml_fragment(self) -> dict:
        """The fitted values as a configuration fragment, SI numbers (``airspring.io.config.fragment_to_toml``
        writes it with units; ``merge_fragment`` applies it to a configuration).

        Discharge and heat transfer coefficients go to their sections; when bellows parameters
        were fitted, the calibrated elements replace the configuration's ``[[element]]`` list.
        """
        frag: dict = {}
        fitted = dict(zip(self.names, self.values))
        if "discharge_coefficient" in fitted:
            frag["valve"] = {"discharge_coefficient": float(fitted["discharge_coefficient"])}
        if "heat_transfer_coefficient" in fitted:
            frag["heat_transfer"] = {"coefficient": float(fitted["heat_transfer_coefficient"])}
        if "heat_transfer.conductivity" in fitted:
            frag["heat_transfer"] = {"kind": "conduction", "conductivity": float(fitted["heat_transfer.conductivity"])}
        if set(fitted) - {"discharge_coefficient", "heat_transfer_coefficient", "heat_transfer.conductivity"}:
            frag["element"] = _element_entries(self.model.elements)
        return frag

    def to_pandas(self):
        """The per-record table (measured against simulated)."""
        return self.table

    def summary(self) -> dict:
        """name -> value, 95 % interval and the share of the interval's variance the nuisance parameters cause."""
        out: dict[str, Any] = {}
        for k, n in enumerate(self.names):
            v, lo, hi = self.parameters()[n]
            sd_fit, sd_nuisance, share = self.sd_fit, self.sd_nuisance, 0.0
            if sd_fit is not None and sd_nuisance is not None:
                total = sd_fit[k] ** 2 + sd_nuisance[k] ** 2
                share = float(sd_nuisance[k] ** 2 / total) if total > 0 else 0.0
            out[n] = {"value": v, "ci_low": lo, "ci_high": hi, "nuisance_share": share}
        out["converged"] = self.converged
        out["at_bound"] = list(self.at_bound)
        out["noise_ratio"] = self.noise_ratio
        out["problems"] = self.problems()
        return out

    def plot(self, path=None, title=None):
        """Figure 8: measured points and the model's c_dyn on a dense frequency grid, one panel per amplitude."""
        from ..plotting_records import plot_calibration

        return plot_calibration([self], path=path, title=title, curves=[simulated_curves(self)])


def _element_entries(elements) -> list:
    """``[[element]]`` entries of ``elements`` with SI numbers (``io.config.fragment_to_toml`` adds the units)."""
    out = []
    for e in elements:
        entry = {"kind": e.kind}
        for f in dataclasses.fields(e):
            v = getattr(e, f.name)
            if v is not None:
                entry[f.name] = list(v) if isinstance(v, tuple) else float(v)
        out.append(entry)
    return out


def simulated_curves(result, points_per_decade: float = 12):
    """The calibrated model's c_dyn [N/mm] and W_d [J] on a dense frequency grid at each amplitude of ``result.table``.

    The grid spans the records' frequencies, ``points_per_decade`` per decade, ends included.
    Returns a DataFrame ``amplitude_mm, frequency_hz, cdyn_n_per_mm, wd_j, converged``.
    """
    import pandas as pd

    t = result.table
    f = t["frequency_hz"].to_numpy()
    n = max(int(np.ceil(np.log10(f.max() / f.min()) * points_per_decade)) + 1, 2)
    grid = np.logspace(np.log10(f.min()), np.log10(f.max()), n)
    amps = np.unique(t["amplitude_mm"].to_numpy())
    pts = pd.DataFrame({"amplitude_mm": np.repeat(amps, n), "frequency_hz": np.tile(grid, len(amps))})
    c, w, ok, _, _ = simulate_records(result.model, pts)
    return pts.assign(cdyn_n_per_mm=c * 1e-3, wd_j=w, converged=ok)


def simulate_records(model, records, cache=None):
    """Simulated c_dyn [N/m], W_d [J] and convergence at every record's amplitude and frequency.

    ``records`` is a table with ``amplitude_mm`` (or ``amplitude_class_mm``) and ``frequency_hz``;
    ``cache`` (dict) keeps each point's periodic state for a warm start at the next call.
    """
    cache = {} if cache is None else cache
    amp = records["amplitude_class_mm"] if "amplitude_class_mm" in records else records["amplitude_mm"]
    order = np.lexsort((records["frequency_hz"].to_numpy(), amp.to_numpy()))
    prev = None
    res = [None] * len(records)
    for k in order:
        a, f = float(amp.iloc[k]) * 1e-3, float(records["frequency_hz"].iloc[k])
        guess = cache.get(k, prev)
        r = characterize(model, a, f, x_guess=guess)
        if r.converged:
            cache[k] = r.state
            prev = cache[k]
        res[k] = (r.cdyn, r.wd, r.converged, r.cdyn_gas, r.cdyn_elements)
    out = np.array(res, dtype=float)
    return out[:, 0], out[:, 1], out[:, 2].astype(bool), out[:, 3], out[:, 4]


def _check_parameters(model, names):
    unknown = [p for p in names if p not in PARAMETERS]
    if unknown:
        import difflib

        hints = [difflib.get_close_matches(p, PARAMETERS, n=1) for p in unknown]
        hint = "; ".join(f"did you mean {h[0]!r}?" for h in hints if h)
        raise ValueError(
            f"unknown calibration parameter(s) {unknown}: expected some of {sorted(PARAMETERS)}"
            + (f" ({hint})" if hint else "")
        )
    for p in names:
        if PARAMETERS[p].needs is not None:
            _need(model, PARAMETERS[p].needs, p)


def _window(records, fmin, fmax):
    used = np.ones(len(records), dtype=bool)
    if fmin is not None:
        used &= records["frequency_hz"].to_numpy() >= fmin
    if fmax is not None:
        used &= records["frequency_hz"].to_numpy() <= fmax
    return used


def _record_table(everything, used, sim):
    import pandas as pd

    c, w, ok, cg, ce = sim
    c_all = everything["cdyn_n_per_mm"].to_numpy() * 1e3
    w_all = everything["wd_j"].to_numpy()
    return pd.DataFrame(
        {
            "file": everything["file"] if "file" in everything else np.arange(len(everything)),
            "amplitude_mm": (
                everything["amplitude_class_mm"] if "amplitude_class_mm" in everything else everything["amplitude_mm"]
            ),
            "frequency_hz": everything["frequency_hz"],
            "fitted": used,
            "cdyn_measured_n_per_mm": c_all * 1e-3,
            "cdyn_simulated_n_per_mm": c * 1e-3,
            "cdyn_gas_n_per_mm": cg * 1e-3,
            "cdyn_bellows_n_per_mm": ce * 1e-3,
            "cdyn_error_pct": 100 * (c / c_all - 1),
            "wd_measured_j": w_all,
            "wd_simulated_j": w,
            "wd_error_pct": 100 * (w / w_all - 1),
            "converged": ok,
        }
    )


def _log_covariance(jac, fun, n_par, jac_nuisance, sigma_nuisance):
    """Log-space 1-sigma of the fitted parameters: from the residuals, and from the nuisance parameters."""
    dof = max(1, len(fun) - n_par)
    s2 = float(fun @ fun) / dof
    try:
        inv = np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return np.full(n_par, np.inf), np.zeros(n_par)
    sd_fit = np.sqrt(np.maximum(np.diag(s2 * inv), 0.0))
    if jac_nuisance is None:
        return sd_fit, np.zeros(n_par)
    a = -inv @ jac.T @ jac_nuisance  # d(fitted)/d(nuisance), first order
    sd_nuis = np.sqrt(np.maximum(np.diag(a @ np.diag(np.asarray(sigma_nuisance) ** 2) @ a.T), 0.0))
    return sd_fit, sd_nuis


def _nuisance_jacobian(residuals_of, model, nuisance):
    """Residuals' sensitivity to each nuisance parameter moved by FD_STEP (relative), the fitted ones held."""
    r0 = residuals_of(model)
    cols = []
    for name in nuisance:
        par = PARAMETERS[name]
        cols.append((residuals_of(par.set(model, par.get(model) * np.exp(FD_STEP))) - r0) / FD_STEP)
    return np.column_stack(cols)


def _relative_errors(sel, model_error):
    """Relative 1-sigma of each record's c_dyn and W_d: its measurement error and ``model_error`` in quadrature.

    Without standard errors in the table (or ``model_error`` None): ones (plain relative residuals).
    """
    n = len(sel)
    if model_error is None or "cdyn_se_n_per_mm" not in sel or "wd_se_j" not in sel:
        return np.ones(n), np.ones(n)
    c = np.abs(sel["cdyn_n_per_mm"].to_numpy())
    w = np.maximum(np.abs(sel["wd_j"].to_numpy()), 1e-3 * np.max(np.abs(sel["wd_j"].to_numpy())))
    return (
        np.hypot(sel["cdyn_se_n_per_mm"].to_numpy() / c, model_error),
        np.hypot(sel["wd_se_j"].to_numpy() / w, model_error),
    )


def _noise_ratio(sel, c, w) -> float:
    """RMS of the residuals of c_dyn [N/m] and W_d [J] over the records' standard errors (nan without them)."""
    if "cdyn_se_n_per_mm" not in sel or "wd_se_j" not in sel:
        return float("nan")
    se = np.concatenate((sel["cdyn_se_n_per_mm"].to_numpy() * 1e3, sel["wd_se_j"].to_numpy()))
    res = np.concatenate((c - sel["cdyn_n_per_mm"].to_numpy() * 1e3, w - sel["wd_j"].to_numpy()))
    ok = np.isfinite(se) & (se > 0) & np.isfinite(res)
    return float(np.sqrt(np.mean((res[ok] / se[ok]) ** 2))) if ok.any() else float("nan")


def calibrate(
    model: LFD,
    records: pd.DataFrame,
    parameters: Sequence[str],
    *,
    wd_weight: float = 1.0,
    fmin: float | None = None,
    fmax: float | None = None,
    label: str = "",
    max_evaluations: int = 60,
    progress: Callable[[int], object] | None = None,
    nuisance: dict[str, float] | None = None,
    model_error: float | None = None,
) -> CalibrationResult:
    """Fit ``parameters`` (names in :data:`PARAMETERS`) of ``model`` to rig ``records``.

    Parameters
    ----------
    model : LFD
        Starting model (its current values are the initial guess).
    records : pandas.DataFrame
        From :func:`~airspring.analysis.records.analyze_directory`: ``amplitude_mm``,
        ``frequency_hz``, ``cdyn_n_per_mm``, ``wd_j``.
    parameters : sequence of str
    wd_weight : float
        Weight of the W_d residuals against the c_dyn residuals.
    fmin, fmax : float, optional
        Use only records within [fmin, fmax] Hz (e.g. the paper's "above 0.8 Hz").
    label : str
        A name for the result (plots, tables).
    max_evaluations : int
        Bound on the least-squares iterations (each simulates every record).
    progress : callable, optional
        Called with the number of model evaluations so far after each one.
    nuisance : dict, optional
        Registry name -> relative 1-sigma [-] of a parameter held at its value (e.g. the
        identified bellows, :func:`bellows_nuisance`); propagated into the intervals.
    model_error : float, optional
        Relative 1-sigma [-] of what the model cannot follow; given (and the table has
        ``cdyn_se_n_per_mm`` and ``wd_se_j``, as :func:`~airspring.analysis.records.analyze_directory`
        writes), each residual is divided by its record's measurement error and this in quadrature
        (weighted least squares); default: plain relative residuals, all records alike.

    Returns
    -------
    CalibrationResult

    References
    ----------
    The paper, section 4 (calibration against rig records, Figure 8); docs/model.md, sections 6-8;
    docs/bellows.md (the method and its numbers).

    Examples
    --------
    >>> import dataclasses
    >>> import airspring as asp
    >>> bellows = (asp.Spring(8e3), asp.Masing((2e5, 6e4, 1.5e4), (15.0, 25.0, 20.0)),
    ...            asp.Maxwell((6e3, 4e3, 3e3, 2e3), (0.002, 0.02, 0.2, 2.0)))          # tests/data/truth.toml
    >>> ref = asp.load_config("examples/lfd_2chamber.toml")
    >>> valve = dataclasses.replace(ref.valves[0], discharge_coefficient=0.7)                  # the starting guess
    >>> start = ref.replace(valves=(valve,), elements=bellows, heat_transfer_coefficient=12.0)
    >>> records = asp.analyze_directory("tests/data/rig", pattern="a1mm_f[125]hz.csv")   # 3 synthetic records
    >>> c = asp.calibrate(start, records, ["discharge_coefficient"])
    >>> c.converged, round(float(c.values[0]), 3), c.at_bound        # truth: alpha = 0.85 (tests/data/truth.toml)
    (True, 0.851, ())
    >>> round(float(c.ci_high[0] - c.ci_low[0]), 4)                   # width of its 95 % interval [-]
    0.0015
    """
    from scipy.optimize import least_squares

    nuisance = dict(nuisance or {})
    _check_parameters(model, list(parameters) + list(nuisance))
    used = _window(records, fmin, fmax)
    sel = records[used].reset_index(drop=True)
    if len(sel) < len(parameters):
        raise ValueError(f"{len(sel)} records in the frequency window for {len(parameters)} parameters")
    c_meas = sel["cdyn_n_per_mm"].to_numpy() * 1e3
    w_meas = sel["wd_j"].to_numpy()
    w_scale = np.maximum(np.abs(w_meas), 1e-3 * np.max(np.abs(w_meas)))
    sd_c, sd_w = _relative_errors(sel, model_error)
    x0 = np.log([PARAMETERS[p].get(model) for p in parameters])
    x_hi = np.log([PARAMETERS[p].upper for p in parameters])
    cache: dict = {}
    calls = [0]

    def build(x, base=model):
        m = base
        for p, v in zip(parameters, np.exp(x)):
            m = PARAMETERS[p].set(m, float(v))
        return m

    def residuals_of(m):
        calls[0] += 1
        c, w, ok, _, _ = simulate_records(m, sel, cache)
        if progress is not None:
            progress(calls[0])
        return np.concatenate(((c - c_meas) / c_meas / sd_c, wd_weight * (w - w_meas) / w_scale / sd_w))

    last = {}

    def fun(x):
        r = residuals_of(build(x))
        last["x"], last["r"] = x.copy(), r
        return r

    def jac(x):
        # one-sided differences with a fixed step of 0.1 % in every parameter (log space), backward
        # where the forward step would leave the physical range (a discharge coefficient near 1)
        r0 = last["r"] if "x" in last and np.array_equal(last["x"], x) else residuals_of(build(x))
        cols = []
        for j in range(len(x)):
            step = FD_STEP if x[j] + FD_STEP <= x_hi[j] else -FD_STEP
            xp = x.copy()
            xp[j] += step
            cols.append((residuals_of(build(xp)) - r0) / step)
        return np.column_stack(cols)

    bounded = bool(np.any(np.isfinite(x_hi)))
    sol = least_squares(
        fun,
        x0,
        jac=jac,
        x_scale=1.0,
        max_nfev=max_evaluations,
        method="trf",
        bounds=(-np.inf, x_hi) if bounded else (-np.inf, np.inf),
    )
    m_fit = build(sol.x)
    jac_nuis = _nuisance_jacobian(residuals_of, m_fit, nuisance) if nuisance else None
    sd_fit, sd_nuis = _log_covariance(sol.jac, sol.fun, len(x0), jac_nuis, list(nuisance.values()))
    sd = np.hypot(sd_fit, sd_nuis)
    everything = records.reset_index(drop=True)
    sim = simulate_records(m_fit, everything)
    # on the bound: scipy's active constraint, or within 1e-6 of it in log space (trf keeps its iterates
    # strictly inside, so a parameter pressed against the bound ends a hair below it)
    at_bound = tuple(p for p, a, x, hi in zip(parameters, sol.active_mask, sol.x, x_hi) if a != 0 or hi - x < 1e-6)
    return CalibrationResult(
        names=list(parameters),
        values=np.exp(sol.x),
        ci_low=np.exp(sol.x - 1.96 * sd),
        ci_high=np.exp(np.minimum(sol.x + 1.96 * sd, x_hi)),
        model=m_fit,
        table=_record_table(everything, used, sim),
        cost=float(sol.cost),
        converged=bool(sol.success and sim[2][used].all()),
        message=str(sol.message),
        evaluations=calls[0],
        label=label,
        start=np.exp(x0),
        sd_fit=sd_fit,
        sd_nuisance=sd_nuis,
        nuisance=nuisance,
        at_bound=at_bound,
        noise_ratio=_noise_ratio(sel, sim[0][used], sim[1][used]),
    )


def bellows_nuisance(model, dma_fit=None, pleat_fit=None) -> dict:
    r"""Relative 1-sigma uncertainties of the identified bellows, for :func:`calibrate`'s ``nuisance``.

    ``maxwell.scale``: the DMA fit's RMS relative K' residual (the error of one measured point,
    not of the mean: it covers a misfit of the model's shape as well as the noise);
    ``masing.scale`` and ``spring.stiffness``: the RMS relative c_dyn error of the pleat-test fit
    (fitted against measured per record), at least the DMA's. Only the kinds ``model`` has.
    """
    out = {}
    dma = float(dma_fit.storage_rms_error) if dma_fit is not None else 0.0
    if dma_fit is not None and _elements_of(model, Maxwell):
        out["maxwell.scale"] = dma
    if pleat_fit is not None:
        pleat = max(float(np.sqrt(np.mean((pleat_fit.table["cdyn_error_pct"].to_numpy() / 100) ** 2))), dma)
        if _elements_of(model, Masing):
            out["masing.scale"] = pleat
        if _elements_of(model, Spring):
            out["spring.stiffness"] = pleat
    return out


#: the heat-transfer laws :func:`compare_heat_laws` fits, each by its one parameter
HEAT_LAW_PARAMETERS = {"constant": "heat_transfer_coefficient", "conduction": "heat_transfer.conductivity"}


def with_heat_law(model, kind: str):
    """``model`` with every chamber on the heat law ``kind`` (``constant`` or ``conduction``), started where its
    steady heat flow per kelvin equals the model's: :math:`h = \\hat h_0 \\lambda/\\ell` with the first
    chamber's :math:`\\ell` (a slab for a constant model, the model's geometry for a conduction one)."""
    from dataclasses import replace as _replace

    from ..physics.heat import GEOMETRIES, ConductionHeatTransfer

    if kind not in HEAT_LAW_PARAMETERS:
        raise ValueError(f"heat law {kind!r}: expected one of {', '.join(HEAT_LAW_PARAMETERS)}")
    c = model.chambers[0]
    if c.wall_area <= 0:
        raise ValueError(f"chamber {c.name!r} has no wall area: no heat law can be fitted")
    law = model.heat_law(0)
    geometry = law.geometry if law.kind == "conduction" else "slab"
    cg, h0 = GEOMETRIES[geometry]
    ell = cg * c.volume / c.wall_area
    chambers = [_replace(ch, heat_transfer=None) for ch in model.chambers]
    if kind == "constant":
        h = law.coefficient if law.kind == "constant" else h0 * law.conductivity / ell
        return model.replace(chambers=chambers, heat_transfer=None, heat_transfer_coefficient=float(h))
    lam = law.conductivity if law.kind == "conduction" else model.heat_transfer_coefficient * ell / h0
    return model.replace(chambers=chambers, heat_transfer=ConductionHeatTransfer(float(lam), geometry))


def aicc_least_squares(rss: float, parameters: int, equations: int) -> float:
    r"""Corrected Akaike criterion of a least-squares fit with unknown noise level [-]:
    :math:`N \ln(\mathrm{RSS}/N) + 2p + 2p(p+1)/(N-p-1)` (Hurvich and Tsai 1989); lower is better."""
    n, p = int(equations), int(parameters)
    return float(n * np.log(rss / n) + 2 * p + 2 * p * (p + 1) / max(n - p - 1, 1))


def compare_heat_laws(model, records, parameters, **kwargs) -> list:
    """Calibrate ``model`` with each heat law of :data:`HEAT_LAW_PARAMETERS` (its parameter added to
    ``parameters``, the others kept) on the same records and rank them by :func:`aicc_least_squares`.

    Returns a list of dicts ``law``, ``parameter``, ``value``, ``rss`` (the residuals' sum of squares),
    ``equations``, ``aicc``, ``result`` (the :class:`CalibrationResult`), best first.
    """
    rows = []
    others = [p for p in parameters if p not in HEAT_LAW_PARAMETERS.values()]
    for kind, name in HEAT_LAW_PARAMETERS.items():
        res = calibrate(with_heat_law(model, kind), records, others + [name], **kwargs)
        n = 2 * int(res.table["fitted"].sum())
        rss = 2.0 * res.cost
        rows.append(
            {
                "law": kind,
                "parameter": name,
                "value": float(res.values[-1]),
                "rss": rss,
                "equations": n,
                "aicc": aicc_least_squares(rss, len(res.names), n),
                "result": res,
            }
        )
    return sorted(rows, key=lambda r: r["aicc"])
