r"""Masing model of the bellows from double rolling pleat tests (docs/model.md, section 6; paper section 5).

A pleat test records the bellows force alone along a sine of a few amplitudes. The bellows is
modelled as a linear spring, a Masing model (Jenkins elements in parallel) and, optionally, a
generalized Maxwell model known from a DMA (:mod:`airspring.identification.dma`).

**Linear in the unknowns.** A Jenkins element of stiffness :math:`k` and slip force
:math:`F_s = k u` (slip displacement :math:`u`) follows
:math:`f \leftarrow \mathrm{clip}(f + k\,\Delta z, -ku, ku)`, so its force is :math:`k\,\varphi_u(t)`
with :math:`\varphi_u` the force of a unit-stiffness element of slip displacement :math:`u` along
the measured path. With the slip displacements fixed on a logarithmic grid :math:`u_j` the
force is linear,

.. math:: F(t) - F_{Maxwell}(t) = k_{lin}\,z(t) + \sum_j k_j\,\varphi_{u_j}(t) + F_{0,r},

and :func:`fit_masing` solves it by non-negative least squares (:math:`k_{lin}, k_j \ge 0`; a
free force offset :math:`F_{0,r}` per record) on all records jointly. :math:`\varphi` is computed
exactly, sample by sample, with :func:`~airspring.physics.elements.jenkins_force`, from a primed
state (the first cycle, closed, run twice before the record) so the loop is the periodic one.

**Maxwell part.** If a :class:`~airspring.physics.elements.Maxwell` element is given (from the DMA,
with its elastic stiffness :math:`c_e`), its force along the path is computed with the exact branch
update :func:`~airspring.physics.elements.maxwell_branch_update` from the periodic start
(:math:`q_0 = b/(1 - e^{-T/\tau})`, :math:`b` the branch force after one closed cycle from 0) and
subtracted first; :math:`k_{lin}` is then the elastic part that remains on top of :math:`c_e` and
the bellows spring is :math:`c_e + k_{lin}`. Without it, the Maxwell part of the rubber at the test
frequency is lumped into the spring and the Masing elements.

Elements that never slip in any record are springs as far as the data can tell; they are folded
into :math:`k_{lin}`.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 6.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable

import numpy as np
import pandas as pd
from scipy.optimize import nnls

from .._jit import compiled
from ..analysis.loops import loop_characteristics
from ..analysis.records import analyze_record
from ..io.records import Record, RecordError, read_record
from ..physics.elements import Masing, Maxwell, jenkins_force, maxwell_branch_update
from .dma import format_stiffness

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["MasingFit", "fit_masing", "jenkins_unit_forces", "maxwell_path_force", "bellows_force", "harmonic_loop"]


@compiled
def _jenkins_pass(z, u, f):
    """Unit-stiffness Jenkins forces along ``z`` from state ``f`` (modified in place) -> (forces, slipped)."""
    n, m = len(z), len(u)
    out = np.empty((n, m))
    slipped = np.zeros(m, dtype=np.bool_)
    z_prev = z[0]
    for i in range(n):
        for j in range(m):
            trial = f[j] + (z[i] - z_prev)
            f[j] = jenkins_force(f[j], z_prev, z[i], 1.0, u[j])
            if f[j] != trial:
                slipped[j] = True
            out[i, j] = f[j]
        z_prev = z[i]
    return out, slipped


def _prime_length(time, period):
    """Number of samples in the first cycle (at least 2)."""
    return max(int(np.searchsorted(time, time[0] + period * (1 - 1e-9))), 2)


def jenkins_unit_forces(time, z, slip, period):
    r"""Forces :math:`\varphi_{u_j}(t)` [m] (force per unit stiffness) of Jenkins elements along a periodic path.

    Parameters
    ----------
    time : ndarray
        Time [s] (only used to find the first cycle).
    z : ndarray
        Compression [m].
    slip : ndarray
        Slip displacements :math:`u_j = F_{s,j}/k_j` [m].
    period : float
        Excitation period [s]; the first cycle is run twice before the record to prime the state.

    Returns
    -------
    forces : ndarray, shape (len(z), len(slip))
    slipped : ndarray of bool
        Whether each element slipped during the record (after priming).
    """
    z = np.ascontiguousarray(z, float)
    u = np.ascontiguousarray(slip, float)
    n1 = _prime_length(time, period)
    f = np.zeros(len(u))
    prime = np.concatenate([z[:n1], z[:n1], z[:1]])
    _jenkins_pass(prime, u, f)
    return _jenkins_pass(z, u, f)


@compiled
def _maxwell_pass(t, z, c, tau, q):
    """Sum of Maxwell branch forces along (t, z) from state ``q`` (modified in place)."""
    out = np.empty(len(z))
    for i in range(len(z)):
        if i > 0:
            for k in range(len(c)):
                q[k] = maxwell_branch_update(q[k], c[k], tau[k], t[i] - t[i - 1], z[i] - z[i - 1])
        out[i] = np.sum(q)
    return out


def maxwell_path_force(time, z, maxwell: Maxwell, period: float) -> np.ndarray:
    r"""Force [N] of a generalized Maxwell model (elastic part included) along a periodic path, periodic start.

    The first cycle, closed back to its first sample at :math:`t_0 + T`, maps a branch force
    :math:`q \mapsto e^{-T/\tau} q + b`; the periodic start is :math:`q_0 = b / (1 - e^{-T/\tau})`.
    """
    t = np.ascontiguousarray(time, float)
    z = np.ascontiguousarray(z, float)
    c = np.array(maxwell.stiffness, float)
    tau = np.array(maxwell.relaxation_time, float)
    n1 = _prime_length(t, period)
    tp = np.append(t[:n1], t[0] + period)
    zp = np.append(z[:n1], z[0])
    q = np.zeros(len(c))
    _maxwell_pass(tp, zp, c, tau, q)
    q = q / (1.0 - np.exp(-period / tau))
    return maxwell.elastic_stiffness * z + _maxwell_pass(t, z, c, tau, q)


def bellows_force(
    time, z, period, spring_stiffness=0.0, masing: Masing | None = None, maxwell: Maxwell | None = None
) -> np.ndarray:
    """Force [N] of spring [N/m] + Masing + Maxwell along a periodic path (primed/periodic start)."""
    force = spring_stiffness * np.asarray(z, float)
    if masing is not None:
        u = np.array(masing.slip_force) / np.array(masing.stiffness)
        force = force + jenkins_unit_forces(time, z, u, period)[0] @ np.array(masing.stiffness)
    if maxwell is not None:
        force = force + maxwell_path_force(time, z, maxwell, period)
    return force


def harmonic_loop(amplitude, spring_stiffness=0.0, masing=None, maxwell=None, frequency=0.5, n=400):
    """Characteristics of the periodic loop of a bellows under ``amplitude`` [m] sine at ``frequency`` [Hz].

    Without ``maxwell`` the loop is rate independent: the quasi-static loop. Returns
    :class:`~airspring.analysis.loops.LoopCharacteristics` (c_dyn [N/m], W_d [J], ...).
    """
    period = 1.0 / frequency
    t = period * np.arange(n) / n
    z = amplitude * np.sin(2 * np.pi * t / period)
    f = bellows_force(t, z, period, spring_stiffness, masing, maxwell)
    return loop_characteristics(z, f, amplitude=amplitude)


@dataclass(frozen=True, eq=False)
class MasingFit:
    """Result of :func:`fit_masing` (SI units).

    Attributes
    ----------
    masing : Masing or None
        Non-zero Jenkins elements that slip in the data.
    spring_stiffness : float
        Linear stiffness of the bellows [N/m]: the Maxwell elastic part plus :attr:`residual_stiffness`.
    residual_stiffness : float
        :math:`k_{lin}` [N/m], the elastic part fitted on top of the Maxwell model (with the folded
        never-slipping elements).
    maxwell : Maxwell or None
        The Maxwell model subtracted before the fit.
    slip_grid : ndarray
        Slip displacements tried [m].
    table : pandas.DataFrame
        Per record (sorted by amplitude): ``file, amplitude_mm``; ``cdyn_measured_n_per_mm``,
        ``cdyn_fitted_n_per_mm`` (the fitted force along the measured path, noise-free; both by
        :func:`~airspring.analysis.records.loop_model_cdyn`, which keeps the force noise from
        biasing eq. (18)), with ``cdyn_error_pct`` (fitted / measured - 1);
        ``wd_measured_j, wd_fitted_j, wd_error_pct`` and
        ``wd_noise_se_j`` (standard error of the measured mean W_d due to the force noise);
        ``residual_rms_n`` and ``force_noise_n`` [N].
    residual_rms : float
        RMS force residual over all samples [N].
    noise : float
        Force noise estimated from the records [N] (1 sigma).
    loops : list
        Per record: ``(name, compression [m], measured force [N], the fitted model)`` (for the plot).

    Examples
    --------
    >>> import airspring as asp
    >>> records = [asp.read_record(f"tests/data/pleat/a{a}mm_f0.5hz.csv") for a in ("0.5", "2")]   # synthetic
    >>> fit = asp.fit_masing(records)              # no Maxwell model subtracted: the spring takes its part
    >>> fit.maxwell is None, fit.table["amplitude_mm"].round(2).tolist()
    (True, [0.5, 2.0])
    >>> k = fit.quasi_static_cdyn([0.5e-3, 2e-3])                  # c_dyn of the fitted elements [N/m]
    >>> bool(k[0] > k[1] > fit.spring_stiffness)                   # softening with the amplitude, towards the spring
    True
    """

    masing: Masing | None
    spring_stiffness: float
    residual_stiffness: float
    maxwell: Maxwell | None
    slip_grid: np.ndarray
    table: pd.DataFrame
    residual_rms: float
    noise: float
    loops: list = field(default_factory=list, repr=False)

    def quasi_static_cdyn(self, amplitude) -> np.ndarray:
        """c_dyn [N/m] of the fitted spring + Masing model (Maxwell branches relaxed) at ``amplitude`` [m]."""
        return np.array([harmonic_loop(a, self.spring_stiffness, self.masing).cdyn for a in np.atleast_1d(amplitude)])

    def to_toml_fragment(self) -> dict:
        """``{"bellows": {"spring": ..., "masing": ..., "maxwell": ...}}`` (Maxwell branches only if one was given)."""
        out: dict[str, dict] = {"spring": {"stiffness": format_stiffness(self.spring_stiffness)}}
        if self.masing is not None:
            out["masing"] = {
                "stiffness": [format_stiffness(k) for k in self.masing.stiffness],
                "slip_force": [f"{f:.6g} N" for f in self.masing.slip_force],
            }
        if self.maxwell is not None:
            out["maxwell"] = {
                "stiffness": [format_stiffness(c) for c in self.maxwell.stiffness],
                "relaxation_time": [f"{t:.6g} s" for t in self.maxwell.relaxation_time],
            }
        return {"bellows": out}

    def plot(self, path=None, title: str = "pleat test: Masing fit"):
        """Measured vs fitted c_dyn and W_d over amplitude, and the loops; saved to ``path`` when given.
        Returns the Figure.

        ``title`` should say "synthetic" for synthetic data.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 4.5), constrained_layout=True)
        FigureCanvasAgg(fig)
        ax1, ax2, ax3 = fig.subplots(1, 3)
        tb = self.table
        a = tb["amplitude_mm"]
        ax1.plot(a, tb["cdyn_measured_n_per_mm"], "o", label="measured")
        ax1.plot(a, tb["cdyn_fitted_n_per_mm"], "x-", label="fit")
        ax2.plot(a, tb["wd_measured_j"], "o", label="measured")
        ax2.plot(a, tb["wd_fitted_j"], "x-", label="fit")
        for ax, lab in ((ax1, "c_dyn [N/mm]"), (ax2, "W_d [J]")):
            ax.set_xscale("log")
            ax.set_xlabel("amplitude [mm]")
            ax.set_ylabel(lab)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
        ax2.set_yscale("log")
        for _name, z, fm, ff in self.loops:
            (line,) = ax3.plot(z * 1e3, fm, ".", ms=1.5)
            ax3.plot(z * 1e3, ff, "-", lw=0.8, color=line.get_color())
        ax3.set_xlabel("compression z [mm]")
        ax3.set_ylabel("bellows force [N] (dots measured, lines fit)")
        ax3.grid(True, alpha=0.3)
        fig.suptitle(f"{title} — force residual RMS {self.residual_rms:.2f} N (noise {self.noise:.2f} N)")
        if path is not None:
            fig.savefig(Path(path), dpi=120)
        return fig


def _wd_standard_error(analysis, sigma, n_trials=32, seed=0):
    """Standard error [J] of the measured mean W_d due to force noise ``sigma`` [N] (Monte Carlo on the cycles)."""
    rng = np.random.default_rng(seed)
    wd = [
        loop_characteristics(z, f + sigma * rng.standard_normal(len(f)), amplitude=analysis.amplitude).wd
        for z, f in zip(analysis.cycle_z, analysis.cycle_force)
        for _ in range(n_trials)
    ]
    return float(np.std(wd)) / np.sqrt(len(analysis.cycle_z))


def _as_records(records):
    """Records from a directory, a list of paths, or Record objects."""
    if isinstance(records, (str, Path)):
        files = sorted(Path(records).glob("*.csv"))
        if not files:
            raise RecordError(f"{records}: no pleat records (*.csv)")
        return [read_record(f) for f in files]
    out = [r if isinstance(r, Record) else read_record(r) for r in records]
    if not out:
        raise ValueError("fit_masing: no records")
    return out


def fit_masing(
    records: str | os.PathLike[str] | Iterable[str | os.PathLike[str] | Record],
    maxwell: Maxwell | None = None,
    slip_grid: npt.ArrayLike | None = None,
    n_per_decade: float = 24,
    equal_weights: bool = False,
    **analysis_options: Any,
) -> MasingFit:
    r"""Fit spring + Masing elements to pleat-test records by non-negative least squares.

    Parameters
    ----------
    records : directory, iterable of paths or of :class:`~airspring.io.records.Record`
        Bellows force [N] along a sine compression [m], a few amplitudes.
    maxwell : Maxwell, optional
        Generalized Maxwell model (e.g. :attr:`MaxwellFit.maxwell` from the DMA, elastic part
        included), subtracted before the fit.
    slip_grid : array_like, optional
        Slip displacements :math:`u_j` [m]; default a log grid, ``n_per_decade`` per decade, from
        0.2 x the smallest to 2 x the largest amplitude.
    n_per_decade : float
        Slip displacements per decade of the default ``slip_grid``.
    equal_weights : bool
        Weight each record by the inverse of its RMS force so that every amplitude counts equally;
        default False: plain force residual (best for a noise equal on all records).
    **analysis_options
        Passed to :func:`~airspring.analysis.records.analyze_record`.

    Returns
    -------
    MasingFit

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.identification.dma import fit_maxwell_record
    >>> mx = fit_maxwell_record(asp.read_dma("tests/data/dma/bellows_dma.csv")).maxwell
    >>> pleats = [f"tests/data/pleat/a{a}mm_f0.5hz.csv" for a in ("0.2", "1", "3")]   # synthetic pleat tests
    >>> fit = asp.fit_masing(pleats, maxwell=mx)
    >>> round(sum(fit.masing.slip_force), 1), round(fit.noise, 2)   # total slip force [N] (truth 60), noise [N] (0.5)
    (59.9, 0.52)
    """
    recs = _as_records(records)
    analyses = [analyze_record(r, **analysis_options) for r in recs]
    amps = np.array([a.amplitude for a in analyses])
    if slip_grid is None:
        lo, hi = np.log10(0.2 * amps.min()), np.log10(2.0 * amps.max())
        slip_grid = np.logspace(lo, hi, int(np.ceil((hi - lo) * n_per_decade)) + 1)
    u = np.asarray(slip_grid, float)
    nr, nu = len(recs), len(u)
    blocks, targets, slipped, extra = [], [], np.zeros(nu, bool), []
    for i, (rec, an) in enumerate(zip(recs, analyses)):
        period = 1.0 / an.frequency
        phi, s = jenkins_unit_forces(rec.time, rec.displacement, u, period)
        slipped |= s
        fm = maxwell_path_force(rec.time, rec.displacement, maxwell, period) if maxwell is not None else 0.0
        extra.append(fm)
        y = rec.force - fm
        off = np.zeros((len(y), 2 * nr))
        off[:, 2 * i], off[:, 2 * i + 1] = 1.0, -1.0
        a = np.column_stack([rec.displacement, phi, off])
        w = 1.0 / np.sqrt(np.mean((y - y.mean()) ** 2) * len(y)) if equal_weights else 1.0
        blocks.append(a * w)
        targets.append(y * w)
    a, b = np.vstack(blocks), np.concatenate(targets)
    scale = np.abs(a).max(axis=0)
    scale[scale == 0] = 1.0
    x, _ = nnls(a / scale, b)
    x = x / scale
    k_lin, k_j = float(x[0]), x[1 : 1 + nu]
    k_lin += float(np.sum(k_j[~slipped]))  # never slipped: a spring as far as the data tell
    keep = (k_j > 1e-9 * np.sum(x[: 1 + nu])) & slipped  # below: NNLS round-off
    masing = Masing(tuple(k_j[keep]), tuple(k_j[keep] * u[keep])) if np.any(keep) else None
    rows, loops, res_all = [], [], []
    for rec, an, fm in zip(recs, analyses, extra):
        period = 1.0 / an.frequency
        model = bellows_force(rec.time, rec.displacement, period, k_lin, masing) + fm
        model = model + np.mean(rec.force - model)  # the record's offset, refitted
        res = rec.force - model
        res_all.append(res)
        an_fit = analyze_record(Record(rec.time, rec.displacement, model, rec.path, rec.header), **analysis_options)
        fit, meas = an_fit.summary(), an.summary()
        wd_se = _wd_standard_error(an_fit, an.force_noise)
        rows.append(
            {
                "file": rec.name,
                "amplitude_mm": meas["amplitude_mm"],
                "cdyn_measured_n_per_mm": meas["cdyn_n_per_mm"],
                "cdyn_fitted_n_per_mm": fit["cdyn_n_per_mm"],
                "wd_measured_j": meas["wd_j"],
                "wd_fitted_j": fit["wd_j"],
                "wd_noise_se_j": wd_se,
                "residual_rms_n": float(np.sqrt(np.mean(res**2))),
                "force_noise_n": meas["force_noise_n"],
            }
        )
        loops.append((rec.name, rec.displacement, rec.force, model))
    table = pd.DataFrame(rows)
    cdm = table["cdyn_measured_n_per_mm"]
    table.insert(5, "cdyn_error_pct", 100 * (table["cdyn_fitted_n_per_mm"] / cdm - 1))
    table.insert(8, "wd_error_pct", 100 * (table["wd_fitted_j"] / table["wd_measured_j"] - 1))
    table = table.sort_values("amplitude_mm").reset_index(drop=True)
    c_e = maxwell.elastic_stiffness if maxwell is not None else 0.0
    branches = Maxwell(maxwell.stiffness, maxwell.relaxation_time) if maxwell is not None else None
    residuals = np.concatenate(res_all)
    return MasingFit(
        masing=masing,
        spring_stiffness=c_e + k_lin,
        residual_stiffness=k_lin,
        maxwell=branches,
        slip_grid=u,
        table=table,
        residual_rms=float(np.sqrt(np.mean(residuals**2))),
        noise=float(np.mean([a.force_noise for a in analyses])),
        loops=loops,
    )
