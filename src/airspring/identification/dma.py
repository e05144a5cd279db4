r"""Generalized Maxwell model (Prony series) from a DMA of the bellows rubber (MODEL.md, section 5).

The storage and loss stiffness of a generalized Maxwell model,

.. math::
    K'(\omega) = c_e + \sum_k c_k \frac{\omega^2\tau_k^2}{1+\omega^2\tau_k^2}, \qquad
    K''(\omega) = \sum_k c_k \frac{\omega\tau_k}{1+\omega^2\tau_k^2},

are linear in the stiffnesses :math:`c_e, c_k` once the relaxation times :math:`\tau_k` are fixed.
:func:`fit_maxwell` puts the :math:`\tau_k` on a logarithmic grid, ``n_per_decade`` per decade,
spanning :math:`1/(2\pi f_{max})` to :math:`1/(2\pi f_{min})` widened by ``extend_decades`` on both
sides (branches just outside the window still shape its edges), and solves a non-negative least
squares problem (:func:`scipy.optimize.nnls`) for :math:`c_e \ge 0, c_k \ge 0` on the measured
:math:`K'` and :math:`K'' = K'\tan\delta` jointly. Each equation is divided by its expected error
(relative for :math:`K'`; for :math:`K''` the loss angle error propagated,
:math:`\sigma_{K''}/K'' = \sqrt{s^2 + (\sigma_\delta/\sin\delta\cos\delta)^2}`), so both are fitted
in relative terms and weighted by how well they are measured: with 0.3 % and 0.05 deg at
:math:`\delta \approx 10^\circ`, a :math:`K''` equation counts about half a :math:`K'` one.

Branches of zero stiffness (below 1e-9 of the total: round-off) are dropped. The individual
:math:`c_k, \tau_k` are not unique (the Prony problem is ill-conditioned); :math:`K'(f)` and :math:`K''(f)` inside the measured window are.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import nnls

from ..physics.elements import Maxwell, Spring

__all__ = ["MaxwellFit", "fit_maxwell", "fit_maxwell_record", "relaxation_time_grid", "format_stiffness",
           "format_time"]


def format_stiffness(k: float) -> str:
    """``k`` [N/m] as a configuration quantity in N/mm."""
    return f"{k * 1e-3:.6g} N/mm"


def format_time(tau: float) -> str:
    """``tau`` [s] as a configuration quantity."""
    return f"{tau:.6g} s"


def relaxation_time_grid(frequency_hz, n_per_decade: float = 2, extend_decades: float = 1) -> np.ndarray:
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
    """

    maxwell: Maxwell
    frequency: np.ndarray
    storage_measured: np.ndarray
    loss_angle_measured: np.ndarray
    relaxation_times: np.ndarray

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
        return {"bellows": {
            "maxwell": {"stiffness": [format_stiffness(c) for c in self.maxwell.stiffness],
                        "relaxation_time": [format_time(t) for t in self.maxwell.relaxation_time]},
            "spring": {"stiffness": format_stiffness(self.elastic_stiffness)}}}

    def plot(self, path, title: str = "DMA: generalized Maxwell fit", reference: Maxwell | None = None):
        """Measured vs fitted K' [N/mm] and loss angle [deg] over log frequency; saved to ``path``.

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
            ax2.plot(ff, np.rad2deg(np.arctan2(reference.loss_stiffness(ff), reference.storage_stiffness(ff))),
                     "--", label="reference")
        ax1.set_xscale("log")
        ax1.set_ylabel("storage stiffness K' [N/mm]")
        ax2.set_ylabel("loss angle [deg]")
        ax2.set_xlabel("frequency [Hz]")
        ax1.set_title(f"{title}\nK' RMS error {100 * self.storage_rms_error:.2f} %, loss angle RMS error "
                      f"{self.loss_angle_rms_error_deg:.3f} deg", fontsize=10)
        for ax in (ax1, ax2):
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
        fig.savefig(Path(path), dpi=120)
        return fig


def fit_maxwell(frequency_hz, storage_n_per_m, loss_angle_rad, n_per_decade: float = 2,
                extend_decades: float = 1, relaxation_times=None, storage_noise: float = 0.003,
                loss_angle_noise_deg: float = 0.05) -> MaxwellFit:
    r"""Fit a generalized Maxwell model to a DMA: storage stiffness and loss angle over frequency.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies [Hz] (positive).
    storage_n_per_m : array_like
        Storage stiffness :math:`K'` [N/m].
    loss_angle_rad : array_like
        Loss angle :math:`\delta` [rad], :math:`K'' = K'\tan\delta`.
    n_per_decade : float
        Relaxation times per decade.
    extend_decades : float
        Decades the grid of relaxation times extends beyond the measured window on each side.
    relaxation_times : array_like, optional
        An explicit grid [s] instead.
    storage_noise : float
        Relative 1-sigma error of :math:`K'` [-] (default 0.3 %, a typical DMA repeatability).
    loss_angle_noise_deg : float
        1-sigma error of :math:`\delta` [deg] (default 0.05 deg). With the previous one it sets
        the weights: each equation is divided by its error, :math:`\sigma_{K'} = s K'` and
        :math:`\sigma_{K''} = \sqrt{(s K'')^2 + (K'\sigma_\delta/\cos^2\delta)^2}`; only their
        ratio matters.

    Returns
    -------
    MaxwellFit
    """
    f = np.asarray(frequency_hz, float)
    k1 = np.asarray(storage_n_per_m, float)
    delta = np.asarray(loss_angle_rad, float)
    if not (f.shape == k1.shape == delta.shape and f.ndim == 1 and f.size >= 2):
        raise ValueError(f"fit_maxwell: need matching 1-D arrays of at least 2 points; got shapes "
                         f"{f.shape}, {k1.shape}, {delta.shape}")
    if np.any(f <= 0) or np.any(k1 <= 0) or np.any(delta < 0) or np.any(delta >= np.pi / 2):
        raise ValueError("fit_maxwell: frequencies and storage stiffness must be positive, "
                         "loss angles in [0, pi/2)")
    if storage_noise <= 0 or loss_angle_noise_deg <= 0:
        raise ValueError("fit_maxwell: storage_noise and loss_angle_noise_deg must be positive")
    loss_angle_noise = np.deg2rad(loss_angle_noise_deg)
    tau = (relaxation_time_grid(f, n_per_decade, extend_decades) if relaxation_times is None
           else np.asarray(relaxation_times, float))
    k2 = k1 * np.tan(delta)
    # 1-sigma errors: K' relative; K'' = K' tan(delta) from both, d tan / tan = d delta / (sin cos)
    sd_storage = storage_noise * k1
    sd_loss = np.hypot(storage_noise * k2, loss_angle_noise * k1 / np.cos(delta) ** 2)
    wt = 2 * np.pi * f[:, None] * tau[None, :]
    storage_rows = np.column_stack([np.ones_like(f), wt ** 2 / (1 + wt ** 2)]) / sd_storage[:, None]
    loss_rows = np.column_stack([np.zeros_like(f), wt / (1 + wt ** 2)]) / sd_loss[:, None]
    a = np.vstack([storage_rows, loss_rows])
    b = np.concatenate([k1 / sd_storage, k2 / sd_loss])
    scale = np.max(k1)  # unknowns in units of the largest stiffness: a well scaled NNLS
    x, _ = nnls(a * scale, b)
    x = x * scale
    keep = x[1:] > 1e-9 * np.sum(x)  # NNLS leaves round-off where a branch is not wanted
    maxwell = Maxwell(tuple(x[1:][keep]) or (0.0,), tuple(tau[keep]) or (float(tau[0]),),
                      elastic_stiffness=float(x[0]))
    return MaxwellFit(maxwell=maxwell, frequency=f, storage_measured=k1, loss_angle_measured=delta,
                      relaxation_times=tau)


def fit_maxwell_record(dma, **options) -> MaxwellFit:
    """:func:`fit_maxwell` on a :class:`~airspring.io.records.DmaRecord` (:func:`~airspring.io.records.read_dma`)."""
    return fit_maxwell(dma.frequency, dma.storage_stiffness, dma.loss_angle, **options)

