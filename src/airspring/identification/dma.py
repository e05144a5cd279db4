r"""Generalized Maxwell model (Prony series) from a DMA of the bellows rubber (docs/model.md, section 6; paper
section 5).

The storage and loss stiffness of a generalized Maxwell model,

.. math::
    K'(\omega) = c_e + \sum_k c_k \frac{\omega^2\tau_k^2}{1+\omega^2\tau_k^2}, \qquad
    K''(\omega) = \sum_k c_k \frac{\omega\tau_k}{1+\omega^2\tau_k^2},

are linear in the stiffnesses :math:`c_e, c_k` once the relaxation times :math:`\tau_k` are fixed.
:func:`fit_maxwell` finds both the relaxation times and the stiffnesses so that the fit reaches
the measurement noise, and no further:

1. non-negative least squares (:func:`scipy.optimize.nnls`) for :math:`c_e \ge 0, c_k \ge 0` on
   a dense logarithmic grid of :math:`\tau_k` (ten per decade, spanning :math:`1/(2\pi f_{max})`
   to :math:`1/(2\pi f_{min})` widened by ``extend_decades`` on both sides): the grid is fine
   enough to follow any smooth spectrum; NNLS leaves a few active grid points;
2. the active times become free (variable projection: :math:`\log\tau_k` by
   :func:`scipy.optimize.least_squares`, the stiffnesses by NNLS for each trial), then the
   branch whose removal costs least is dropped and the rest refitted, down to one branch;
3. of these nested models the one with the least corrected Akaike criterion (:func:`aicc`) is
   kept -- at most :math:`\lfloor (n-1)/2 \rfloor` branches for :math:`n` frequencies.

The measured :math:`K'` and :math:`K'' = K'\tan\delta` are fitted jointly; each equation is
divided by its expected error (relative for :math:`K'`; for :math:`K''` the loss angle error propagated,
:math:`\sigma_{K''}/K'' = \sqrt{s^2 + (\sigma_\delta/\sin\delta\cos\delta)^2}`), so that the
weighted residual sum :math:`\chi^2` compares the fit with the stated noise:
:attr:`MaxwellFit.noise_ratio` :math:`=\sqrt{\chi^2/\nu}` is about 1 for a fit that reaches it.

Branches of zero stiffness (below 1e-9 of the total: round-off) are dropped. The individual
:math:`c_k, \tau_k` are not unique (the Prony problem is ill-conditioned); :math:`K'(f)` and :math:`K''(f)` inside
the measured window are.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 6.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import least_squares, nnls

from ..physics.elements import Maxwell, Spring

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = [
    "MaxwellFit",
    "fit_maxwell",
    "fit_maxwell_record",
    "relaxation_time_grid",
    "aicc",
    "format_stiffness",
    "format_time",
]


def format_stiffness(k: float) -> str:
    """``k`` [N/m] as a configuration quantity in N/mm."""
    return f"{k * 1e-3:.6g} N/mm"


def format_time(tau: float) -> str:
    """``tau`` [s] as a configuration quantity."""
    return f"{tau:.6g} s"


def relaxation_time_grid(frequency_hz, n_per_decade: float = 10, extend_decades: float = 1) -> np.ndarray:
    r"""Logarithmic grid of relaxation times [s] covering the window of ``frequency_hz`` [Hz].

    From :math:`10^{-e}/(2\pi f_{max})` to :math:`10^{e}/(2\pi f_{min})` (``e = extend_decades``),
    ``n_per_decade`` times per decade, ends included.
    """
    f = np.asarray(frequency_hz, float)
    lo = np.log10(1.0 / (2 * np.pi * f.max())) - extend_decades
    hi = np.log10(1.0 / (2 * np.pi * f.min())) + extend_decades
    n = int(np.ceil((hi - lo) * n_per_decade - 1e-9)) + 1
    return np.logspace(lo, hi, max(n, 1))


@dataclass(frozen=True, eq=False)
class MaxwellFit:
    """Result of :func:`fit_maxwell` (SI units).

    Attributes
    ----------
    maxwell : Maxwell
        The fitted model: non-zero branches and the elastic stiffness ``elastic_stiffness`` [N/m].
    frequency : ndarray
        Measured frequencies [Hz].
    storage_measured, loss_angle_measured : ndarray
        Measured K' [N/m] and loss angle [rad].
    relaxation_times : ndarray
        The grid of relaxation times tried [s].
    chi2 : float
        Sum of the squared weighted residuals (each divided by its stated 1-sigma error) [-].
    storage_noise, loss_angle_noise_deg : float
        The stated noise: relative 1-sigma of K' [-], 1-sigma of the loss angle [deg].
    notes : tuple of str
        What the fit had to decide that the user should know (e.g. branches limited by the data).
    candidates : tuple of (branches, chi2, AICc)
        The models of the backward elimination (empty for an explicit grid).

    Examples
    --------
    >>> import airspring as asp
    >>> from airspring.identification.dma import fit_maxwell_record
    >>> fit = fit_maxwell_record(asp.read_dma("tests/data/dma/bellows_dma.csv"))   # synthetic DMA
    >>> fit.n_branches, round(fit.elastic_stiffness * 1e-3, 1), round(fit.noise_ratio, 1)   # -, N/mm (truth 8), -
    (4, 8.0, 1.0)
    """

    maxwell: Maxwell
    frequency: np.ndarray
    storage_measured: np.ndarray
    loss_angle_measured: np.ndarray
    relaxation_times: np.ndarray
    chi2: float = float("nan")
    storage_noise: float = 0.003
    loss_angle_noise_deg: float = 0.05
    notes: tuple = ()
    candidates: tuple = ()

    @property
    def n_branches(self) -> int:
        """Number of Maxwell branches with non-zero stiffness."""
        return int(np.count_nonzero(np.array(self.maxwell.stiffness) > 0))

    @property
    def dof(self) -> int:
        """Degrees of freedom of the residual: 2 x frequencies - (2 x branches + 1)."""
        return 2 * self.frequency.size - (2 * self.n_branches + 1)

    @property
    def noise_ratio(self) -> float:
        r"""The residual against the stated noise, :math:`\sqrt{\chi^2/\nu}` [-] (1 when the fit reaches the noise).

        Above about 1.3 the model does not follow the data (or the noise is larger than stated);
        well below 1 it follows the noise. ``nan`` without degrees of freedom.
        """
        return float(np.sqrt(self.chi2 / self.dof)) if self.dof > 0 else float("nan")

    @property
    def storage_noise_ratio(self) -> float:
        """RMS relative K' residual over the stated K' noise [-]."""
        return self.storage_rms_error / self.storage_noise

    @property
    def loss_angle_noise_ratio(self) -> float:
        """RMS loss-angle residual over the stated loss-angle noise [-]."""
        return self.loss_angle_rms_error_deg / self.loss_angle_noise_deg

    def summary(self) -> dict:
        """Scalars: branches, elastic stiffness [N/mm], RMS errors and their ratios to the noise, notes."""
        return {
            "branches": self.n_branches,
            "elastic_stiffness_n_per_mm": self.elastic_stiffness * 1e-3,
            "storage_rms_error_pct": 100 * self.storage_rms_error,
            "loss_angle_rms_error_deg": self.loss_angle_rms_error_deg,
            "noise_ratio": self.noise_ratio,
            "storage_noise_ratio": self.storage_noise_ratio,
            "loss_angle_noise_ratio": self.loss_angle_noise_ratio,
            "chi2": self.chi2,
            "dof": self.dof,
            "notes": list(self.notes),
        }

    def to_pandas(self):
        """Branches: ``stiffness_n_per_mm, relaxation_time_s``."""
        import pandas as pd

        return pd.DataFrame(
            {
                "stiffness_n_per_mm": np.array(self.maxwell.stiffness) * 1e-3,
                "relaxation_time_s": np.array(self.maxwell.relaxation_time),
            }
        )

    @property
    def elastic_stiffness(self) -> float:
        """Elastic stiffness :math:`c_e` [N/m] (the static limit of K')."""
        return float(self.maxwell.elastic_stiffness)

    @property
    def spring(self) -> Spring:
        """The elastic part as a spring element."""
        return Spring(self.elastic_stiffness)

    @property
    def branches(self) -> Maxwell:
        """The Maxwell branches alone (elastic part 0), to pair with :attr:`spring` in a bellows."""
        return Maxwell(self.maxwell.stiffness, self.maxwell.relaxation_time)

    def storage_stiffness(self, frequency=None) -> np.ndarray:
        """Fitted K' [N/m] at ``frequency`` [Hz] (default: the measured ones)."""
        return self.maxwell.storage_stiffness(self.frequency if frequency is None else frequency)

    def loss_stiffness(self, frequency=None) -> np.ndarray:
        """Fitted K'' [N/m] at ``frequency`` [Hz] (default: the measured ones)."""
        return self.maxwell.loss_stiffness(self.frequency if frequency is None else frequency)

    def loss_angle(self, frequency=None) -> np.ndarray:
        """Fitted loss angle [rad] at ``frequency`` [Hz] (default: the measured ones)."""
        return np.arctan2(self.loss_stiffness(frequency), self.storage_stiffness(frequency))

    @property
    def storage_rms_error(self) -> float:
        """RMS relative error of the fitted K' at the measured frequencies [-]."""
        return float(np.sqrt(np.mean((self.storage_stiffness() / self.storage_measured - 1) ** 2)))

    @property
    def loss_angle_rms_error_deg(self) -> float:
        """RMS error of the fitted loss angle at the measured frequencies [deg]."""
        return float(np.sqrt(np.mean(np.rad2deg(self.loss_angle() - self.loss_angle_measured) ** 2)))

    def to_toml_fragment(self) -> dict:
        """The bellows configuration ``{"bellows": {"maxwell": {...}, "spring": {...}}}``.

        Stiffnesses as ``"6 N/mm"``, times as ``"0.002 s"``; the elastic part is the spring.
        """
        return {
            "bellows": {
                "maxwell": {
                    "stiffness": [format_stiffness(c) for c in self.maxwell.stiffness],
                    "relaxation_time": [format_time(t) for t in self.maxwell.relaxation_time],
                },
                "spring": {"stiffness": format_stiffness(self.elastic_stiffness)},
            }
        }

    def plot(self, path=None, title: str = "DMA: generalized Maxwell fit", reference: Maxwell | None = None):
        """Measured vs fitted K' [N/mm] and loss angle [deg] over log frequency; saved to ``path`` when given.

        ``title`` should say "synthetic" for synthetic data; ``reference`` (e.g. the truth) is
        drawn dashed. Returns the matplotlib Figure.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        f = self.frequency
        ff = np.logspace(np.log10(f.min()) - 0.3, np.log10(f.max()) + 0.3, 300)
        fig = Figure(figsize=(7, 6), constrained_layout=True)
        FigureCanvasAgg(fig)
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        ax1.plot(f, self.storage_measured * 1e-3, "o", ms=4, label="measured")
        ax1.plot(ff, self.storage_stiffness(ff) * 1e-3, "-", label="fit")
        ax2.plot(f, np.rad2deg(self.loss_angle_measured), "o", ms=4, label="measured")
        ax2.plot(ff, np.rad2deg(self.loss_angle(ff)), "-", label="fit")
        if reference is not None:
            ax1.plot(ff, reference.storage_stiffness(ff) * 1e-3, "--", label="reference")
            ax2.plot(
                ff,
                np.rad2deg(np.arctan2(reference.loss_stiffness(ff), reference.storage_stiffness(ff))),
                "--",
                label="reference",
            )
        ax1.set_xscale("log")
        ax1.set_ylabel("storage stiffness K' [N/mm]")
        ax2.set_ylabel("loss angle [deg]")
        ax2.set_xlabel("frequency [Hz]")
        ax1.set_title(
            f"{title}\n{self.n_branches} branches; K' RMS error {100 * self.storage_rms_error:.2f} %, "
            f"loss angle RMS error {self.loss_angle_rms_error_deg:.3f} deg; residual/noise "
            f"{self.noise_ratio:.2f}",
            fontsize=10,
        )
        for ax in (ax1, ax2):
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
        if path is not None:
            fig.savefig(Path(path), dpi=120)
        return fig


def _weighted_problem(f, k1, delta, storage_noise, loss_angle_noise):
    """1-sigma errors of K' and K'' and the weighted right-hand side of the linear problem."""
    k2 = k1 * np.tan(delta)
    # K' relative; K'' = K' tan(delta) from both, d tan / tan = d delta / (sin cos)
    sd_storage = storage_noise * k1
    sd_loss = np.hypot(storage_noise * k2, loss_angle_noise * k1 / np.cos(delta) ** 2)
    return sd_storage, sd_loss, np.concatenate([k1 / sd_storage, k2 / sd_loss])


def _design(f, tau, sd_storage, sd_loss):
    """Weighted design matrix: columns c_e, c_k; rows K' then K''."""
    wt = 2 * np.pi * f[:, None] * np.asarray(tau, float)[None, :]
    storage_rows = np.column_stack([np.ones_like(f), wt**2 / (1 + wt**2)]) / sd_storage[:, None]
    loss_rows = np.column_stack([np.zeros_like(f), wt / (1 + wt**2)]) / sd_loss[:, None]
    return np.vstack([storage_rows, loss_rows])


def _nnls(a, b, scale):
    """NNLS in units of ``scale`` (well scaled) -> (x, weighted residual vector)."""
    x, _ = nnls(a * scale, b)
    x = x * scale
    return x, a @ x - b


def _refit_times(f, log_tau, bounds, problem, scale):
    r"""Variable projection: :math:`\log_{10}\tau_k` free within ``bounds``, stiffnesses by NNLS at each step."""
    sd_storage, sd_loss, b = problem

    def residual(lt):
        return _nnls(_design(f, 10.0**lt, sd_storage, sd_loss), b, scale)[1]

    lt = least_squares(residual, np.clip(log_tau, *bounds), bounds=bounds, x_scale=0.3, diff_step=1e-4).x
    x, r = _nnls(_design(f, 10.0**lt, sd_storage, sd_loss), b, scale)
    keep = x[1:] > 1e-6 * np.sum(x)  # a branch NNLS set to (nearly) zero is gone
    return lt[keep], np.concatenate([x[:1], x[1:][keep]]), float(r @ r)


def aicc(chi2: float, parameters: int, equations: int) -> float:
    r"""Corrected Akaike criterion with known noise, :math:`\chi^2 + 2p + 2p(p+1)/(N-p-1)` [-].

    References
    ----------
    Hurvich, C. M. and Tsai, C.-L. (1989): Regression and time series model selection in small
    samples. Biometrika 76(2), 297-307.
    """
    return chi2 + 2 * parameters + 2 * parameters * (parameters + 1) / max(equations - parameters - 1, 1)


def _backward_elimination(f, grid, problem, scale):
    """Dense-grid NNLS, then drop branches one at a time (times refitted) -> list of (n, chi2, log tau, x)."""
    sd_storage, sd_loss, b = problem
    x, r = _nnls(_design(f, grid, sd_storage, sd_loss), b, scale)
    active = x[1:] > 1e-9 * np.sum(x)
    lt = np.log10(grid[active])
    bounds = (np.log10(grid[0]), np.log10(grid[-1]))
    candidates = [] if lt.size else [(0, float(r @ r), lt, x[:1])]  # elastic only: nothing to eliminate
    while lt.size:
        lt, x, chi2 = _refit_times(f, lt, bounds, problem, scale)
        candidates.append((lt.size, chi2, lt, x))
        if lt.size <= 1:
            break
        cost = [_nnls(_design(f, 10.0 ** np.delete(lt, j), sd_storage, sd_loss), b, scale)[1] for j in range(lt.size)]
        lt = np.delete(lt, int(np.argmin([r @ r for r in cost])))
    return candidates


def fit_maxwell(
    frequency_hz: npt.ArrayLike,
    storage_n_per_m: npt.ArrayLike,
    loss_angle_rad: npt.ArrayLike,
    n_per_decade: float = 10,
    extend_decades: float = 1,
    relaxation_times: npt.ArrayLike | None = None,
    storage_noise: float = 0.003,
    loss_angle_noise_deg: float = 0.05,
    max_branches: int | None = None,
) -> MaxwellFit:
    r"""Fit a generalized Maxwell model to a DMA: storage stiffness and loss angle over frequency.

    With the default (``relaxation_times`` not given): NNLS on a dense grid of relaxation times
    (``n_per_decade`` per decade), then backward elimination -- the branch whose removal costs
    least is dropped and the remaining times are refitted (variable projection: times free,
    stiffnesses by NNLS) -- and the number of branches with the least corrected Akaike criterion
    :func:`aicc` is kept. At most :math:`\lfloor(n-1)/2\rfloor` branches for :math:`n` frequencies
    (the :math:`2b+1` parameters at most half the :math:`2n` numbers); a fit cut down by this
    limit says so in :attr:`MaxwellFit.notes`.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies [Hz] (positive).
    storage_n_per_m : array_like
        Storage stiffness :math:`K'` [N/m].
    loss_angle_rad : array_like
        Loss angle :math:`\delta` [rad], :math:`K'' = K'\tan\delta`.
    n_per_decade : float
        Relaxation times per decade of the starting grid.
    extend_decades : float
        Decades the relaxation times may lie beyond the measured window on each side.
    relaxation_times : array_like, optional
        An explicit grid [s] instead: plain NNLS on it, no elimination.
    storage_noise : float
        Relative 1-sigma error of :math:`K'` [-] (default 0.3 %, a typical DMA repeatability).
    loss_angle_noise_deg : float
        1-sigma error of :math:`\delta` [deg] (default 0.05 deg). With the previous one it sets
        the weights: each equation is divided by its error, :math:`\sigma_{K'} = s K'` and
        :math:`\sigma_{K''} = \sqrt{(s K'')^2 + (K'\sigma_\delta/\cos^2\delta)^2}`, and the
        residual is compared with them (:attr:`MaxwellFit.noise_ratio`).
    max_branches : int, optional
        Fewer branches than the data limit.

    Returns
    -------
    MaxwellFit

    References
    ----------
    docs/model.md, section 6 (the generalized Maxwell element); docs/bellows.md (the method and
    its numbers); Hurvich and Tsai (1989), see :func:`aicc`.

    Examples
    --------
    >>> import numpy as np
    >>> from airspring.physics.elements import Maxwell
    >>> true = Maxwell((5e3, 3e3), (0.01, 0.3), elastic_stiffness=8e3)
    >>> f = np.logspace(-1, 1.7, 25)
    >>> k1 = true.storage_stiffness(f)
    >>> fit = fit_maxwell(f, k1, np.arctan2(true.loss_stiffness(f), k1))
    >>> fit.n_branches, round(fit.elastic_stiffness)
    (2, 8000)
    """
    f, k1, delta = _checked_table(frequency_hz, storage_n_per_m, loss_angle_rad, storage_noise, loss_angle_noise_deg)
    problem = _weighted_problem(f, k1, delta, storage_noise, np.deg2rad(loss_angle_noise_deg))
    scale = float(np.max(k1))  # unknowns in units of the largest stiffness: a well scaled NNLS
    notes = []
    if relaxation_times is not None:
        tau = np.asarray(relaxation_times, float)
        x, r = _nnls(_design(f, tau, *problem[:2]), problem[2], scale)
        keep = x[1:] > 1e-9 * np.sum(x)  # NNLS leaves round-off where a branch is not wanted
        lt, x, chi2, candidates = np.log10(tau[keep]), np.concatenate([x[:1], x[1:][keep]]), float(r @ r), []
    else:
        tau = relaxation_time_grid(f, n_per_decade, extend_decades)
        if max_branches is not None and int(max_branches) < 1:
            raise ValueError(f"fit_maxwell: max_branches = {max_branches}; expected at least 1")
        limit = max(1, (f.size - 1) // 2) if max_branches is None else int(max_branches)
        candidates = _backward_elimination(f, tau, problem, scale)
        n_eq = 2 * f.size
        best = min(candidates, key=lambda c: aicc(c[1], 2 * c[0] + 1, n_eq))
        allowed = [c for c in candidates if c[0] <= limit]
        _, chi2, lt, x = min(allowed, key=lambda c: aicc(c[1], 2 * c[0] + 1, n_eq))
        if candidates[0][0] > limit:
            why = (
                "max_branches"
                if max_branches is not None
                else (
                    f"{f.size} frequencies ({n_eq} numbers) allow at most {limit} "
                    f"(2 per branch + 1 at most half the numbers)"
                )
            )
            notes.append(
                f"branches limited by the data: {why}; the dense-grid fit had {candidates[0][0]}, "
                f"{lt.size} kept" + (f" ({best[0]} would fit best)" if best[0] > limit else "")
            )
        candidates = [(n, c2, aicc(c2, 2 * n + 1, n_eq)) for n, c2, _, _ in candidates]
    maxwell = Maxwell(tuple(x[1:]) or (0.0,), tuple(10.0**lt) or (float(tau[0]),), elastic_stiffness=float(x[0]))
    return MaxwellFit(
        maxwell=maxwell,
        frequency=f,
        storage_measured=k1,
        loss_angle_measured=delta,
        relaxation_times=tau,
        chi2=chi2,
        storage_noise=storage_noise,
        loss_angle_noise_deg=loss_angle_noise_deg,
        notes=tuple(notes),
        candidates=tuple(candidates),
    )


def _checked_table(frequency_hz, storage_n_per_m, loss_angle_rad, storage_noise, loss_angle_noise_deg):
    f = np.asarray(frequency_hz, float)
    k1 = np.asarray(storage_n_per_m, float)
    delta = np.asarray(loss_angle_rad, float)
    if not (f.shape == k1.shape == delta.shape and f.ndim == 1 and f.size >= 2):
        raise ValueError(
            f"fit_maxwell: need matching 1-D arrays of at least 2 points; got shapes "
            f"{f.shape}, {k1.shape}, {delta.shape}"
        )
    if np.any(f <= 0) or np.any(k1 <= 0) or np.any(delta < 0) or np.any(delta >= np.pi / 2):
        raise ValueError("fit_maxwell: frequencies and storage stiffness must be positive, loss angles in [0, pi/2)")
    if storage_noise <= 0 or loss_angle_noise_deg <= 0:
        raise ValueError("fit_maxwell: storage_noise and loss_angle_noise_deg must be positive")
    return f, k1, delta


def fit_maxwell_record(dma, **options) -> MaxwellFit:
    """:func:`fit_maxwell` on a :class:`~airspring.io.records.DmaRecord` (:func:`~airspring.io.records.read_dma`)."""
    return fit_maxwell(dma.frequency, dma.storage_stiffness, dma.loss_angle, **options)
