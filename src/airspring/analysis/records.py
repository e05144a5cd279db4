r"""Characteristics of measured force-displacement records (paper eq. (18), Figure 6; docs/model.md, section 7).

A record (:class:`airspring.io.records.Record`) holds a few cycles of a sinusoidal excitation.
:func:`analyze_record`

1. finds the excitation: the strongest line of the displacement spectrum (Hann window,
   zero-padded FFT), refined by a least-squares sine fit
   :math:`z \approx z_0 + \hat z \sin(2\pi f t + \varphi)` (frequency by a bounded scalar search,
   amplitude, phase and offset linear);
2. cuts the whole cycles contained, starting at the first sample: the raw samples when the
   sampling is uniform with an integer number of samples per cycle (the grid of cycles drifting
   by less than half a sample over the record), otherwise a cubic-spline resampling of each
   cycle at ``ceil(samples per cycle)`` uniform instants;
3. evaluates each cycle with :func:`airspring.analysis.loops.loop_characteristics`:
   :math:`c_{dyn} = (F_{max}-F_{min})/(2\hat z)` with the fitted :math:`\hat z` (less sensitive to
   displacement noise than the sampled range), :math:`W_d = \oint F\,dz` by the closed
   trapezoid, and the loss angle from the first harmonics;
4. reports the mean and spread over the cycles and a ``drift`` flag, and estimates the force
   noise (the content of each cycle above its first ``N // 10`` harmonics).

Noise: :math:`W_d` is linear in the force and is not biased by force noise; :math:`c_{dyn}` by
eq. (18) takes the extremes of noisy samples and reads high, by about one noise sigma per peak
(a few % when the loop is only tens of sigmas tall). The record's :math:`c_{dyn}`
(:func:`loop_model_cdyn`) takes each extreme of the cycle average from a local fit about it, with
the noise lift removed by a parametric bootstrap.

These are the characteristics of the recorded cycles (for the synthetic rig data: the periodic
state; for a rig protocol "N cycles from rest", the cycles recorded), see docs/model.md, section 8.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 7.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize_scalar

from ..io.records import Record, RecordError, read_record
from .loops import LoopCharacteristics, loop_characteristics

__all__ = [
    "SineFit",
    "RecordAnalysis",
    "fit_sine",
    "analyze_record",
    "analyze_directory",
    "analyze_records",
    "analyze_directory_partial",
    "sanity_notes",
    "PLAUSIBLE_AMPLITUDE",
    "PLAUSIBLE_CDYN",
    "amplitude_classes",
    "nominal_from_name",
    "harmonic_count",
    "loop_model_cdyn",
    "smoothed_cdyn",
    "passivity_notes",
    "ONE_CYCLE_NOTE",
]


@dataclass(frozen=True)
class SineFit:
    r"""Least-squares sine :math:`z_0 + \hat z\sin(2\pi f t + \varphi)`.

    ``frequency`` [Hz], ``amplitude`` and ``offset`` [unit of the signal], ``phase`` [rad],
    ``line_fraction`` [-]: the share of the variance the sine explains; ``residual_rms``
    [unit of the signal]: RMS of what the sine leaves (the noise, for a clean excitation) and
    ``samples`` the number of samples fitted.
    """

    frequency: float
    amplitude: float
    phase: float
    offset: float
    line_fraction: float
    residual_rms: float = float("nan")
    samples: int = 0

    @property
    def amplitude_se(self) -> float:
        r"""Standard error of the amplitude, :math:`\sigma\sqrt{2/N}` [unit of the signal] (white noise)."""
        return float(self.residual_rms * np.sqrt(2.0 / self.samples)) if self.samples > 3 else float("nan")

    def __call__(self, t):
        """The fitted sine at times ``t`` [s]."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t, float) + self.phase)


def _linear_sine(t, z, f):
    """Linear least squares of ``z`` on sin, cos, 1 at frequency ``f`` -> (coefficients, residual sum of squares)."""
    w = 2 * np.pi * f * (t - t[0])
    a = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
    coef, *_ = np.linalg.lstsq(a, z, rcond=None)
    r = z - a @ coef
    return coef, float(r @ r)


def fit_sine(time, z, name="<record>", min_line_fraction=0.8) -> SineFit:
    """Find the dominant sinusoid of ``z`` [any unit] sampled at ``time`` [s].

    Raises
    ------
    RecordError
        Constant signal, or the strongest line explains less than ``min_line_fraction``
        of the variance (no periodic excitation), or less than one full cycle recorded.
    """
    t = np.asarray(time, float)
    z = np.asarray(z, float)
    n = len(t)
    dt = float((t[-1] - t[0]) / (n - 1))
    duration = t[-1] - t[0] + dt
    zc = z - z.mean()
    var = float(zc @ zc)
    if var <= 1e-24 * max(1.0, float(np.max(np.abs(z))) ** 2) * n:
        raise RecordError(f"{name}: no periodic excitation: the displacement is constant")
    # FFT on a uniform grid (interpolated if the sampling is not uniform)
    tu = t[0] + dt * np.arange(n)
    zu = zc if np.allclose(t, tu, rtol=0, atol=1e-2 * dt) else np.interp(tu, t, zc)
    pad = 16
    spec = np.abs(np.fft.rfft(zu * np.hanning(n), n=pad * n))
    freqs = np.fft.rfftfreq(pad * n, dt)
    valid = freqs >= 0.5 / duration
    if not np.any(valid):
        raise RecordError(f"{name}: no periodic excitation: too few samples for a spectrum")
    f_peak = float(freqs[valid][np.argmax(spec[valid])])
    lo, hi = max(f_peak - 0.5 / duration, 0.25 / duration), min(f_peak + 0.5 / duration, 0.5 / dt)
    res = minimize_scalar(
        lambda f: _linear_sine(t, z, f)[1], bounds=(lo, hi), method="bounded", options={"xatol": 1e-10 * f_peak}
    )
    f = float(res.x)
    (a, b, c), rss = _linear_sine(t, z, f)
    fraction = 1.0 - rss / var
    if f * duration < 1.0 - 1e-6:
        raise RecordError(
            f"{name}: no periodic excitation: less than one full cycle recorded "
            f"({f * duration:.2f} cycles of {f:.4g} Hz in {duration:.4g} s)"
        )
    if fraction < min_line_fraction:
        raise RecordError(
            f"{name}: no periodic excitation: the displacement spectrum has no dominant "
            f"line (the strongest, {f:.4g} Hz, explains {100 * fraction:.0f} % of the "
            f"variance; at least {100 * min_line_fraction:.0f} % needed)"
        )
    amplitude = float(np.hypot(a, b))
    phase = float(np.arctan2(b, a) - 2 * np.pi * f * t[0])
    return SineFit(
        frequency=f,
        amplitude=amplitude,
        phase=phase,
        offset=float(c),
        line_fraction=fraction,
        residual_rms=float(np.sqrt(rss / max(n - 4, 1))),
        samples=n,
    )


@dataclass(frozen=True, eq=False)
class RecordAnalysis:
    """The characteristics of a record, per cycle and per record (SI units).

    Attributes
    ----------
    name : str
        The record's file name.
    sine : SineFit
        The excitation: frequency [Hz], amplitude [m], phase [rad], offset [m].
    samples_per_cycle : float
        Samples per excitation period in the record.
    resampled : bool
        Whether the cycles were resampled (non-integer samples per cycle or non-uniform time).
    loops : list of LoopCharacteristics
        One per whole cycle.
    cycle_z, cycle_force : list of ndarray
        The uniformly sampled cycles: compression [m] and force [N].
    drift : bool
        c_dyn or W_d changed between cycles by more than the tolerances (and than noise explains).
    force_noise : float
        Estimated force noise [N] (1 sigma).
    synthetic : bool
        The record's header says it is synthetic.
    cdyn_record : float
        The record's c_dyn [N/m] by :func:`loop_model_cdyn` (unbiased by the force noise).
    cdyn_se : float
        Its standard error [N/m] (force noise and amplitude error).
    harmonics : int
        Harmonics of the loop model (:func:`harmonic_count`).
    notes : tuple of str
        Sanity notes (not errors), e.g. a displacement or force that looks off by 1000
        (:func:`sanity_notes`).

    Examples
    --------
    >>> import airspring as asp
    >>> a = asp.analyze_record(asp.read_record("tests/data/rig/a1mm_f2hz.csv"))
    >>> round(a.force_noise, 1), round(a.samples_per_cycle, 1)      # [N] (the records' noise: 2 N), samples
    (2.0, 200.0)
    """

    name: str
    sine: SineFit
    samples_per_cycle: float
    resampled: bool
    loops: list
    cycle_z: list
    cycle_force: list
    drift: bool
    force_noise: float = float("nan")
    synthetic: bool = False
    cdyn_record: float = float("nan")
    cdyn_se: float = float("nan")
    harmonics: int = 0
    notes: tuple = ()

    @property
    def frequency(self) -> float:
        """Excitation frequency [Hz]."""
        return self.sine.frequency

    @property
    def amplitude(self) -> float:
        """Excitation amplitude [m]."""
        return self.sine.amplitude

    @property
    def offset(self) -> float:
        """Mean displacement [m]."""
        return self.sine.offset

    @property
    def wd_se(self) -> float:
        r"""Standard error of the mean W_d [J] due to the force noise.

        :math:`W_d = \oint F\,dz` by the closed trapezoid is linear in the force samples,
        :math:`W_d = \sum_k F_k\,(z_{k+1} - z_{k-1})/2`, so white noise :math:`\sigma` gives
        :math:`\sigma\sqrt{\sum_k ((z_{k+1}-z_{k-1})/2)^2}` per cycle, divided by :math:`\sqrt m`
        for the mean of :math:`m` cycles.
        """
        z = np.mean([c[: min(map(len, self.cycle_z))] for c in self.cycle_z], axis=0)
        w = 0.5 * (np.roll(z, -1) - np.roll(z, 1))
        return float(self.force_noise * np.sqrt(w @ w) / np.sqrt(len(self.cycle_z)))

    @property
    def cdyn(self) -> np.ndarray:
        """Per-cycle dynamic stiffness [N/m]."""
        return np.array([c.cdyn for c in self.loops])

    @property
    def wd(self) -> np.ndarray:
        """Per-cycle dissipated energy [J]."""
        return np.array([c.wd for c in self.loops])

    @property
    def loss_angle(self) -> np.ndarray:
        """Per-cycle loss angle [rad]."""
        return np.array([c.loss_angle for c in self.loops])

    def to_pandas(self) -> pd.DataFrame:
        """One row per cycle: ``cycle, cdyn_n_per_mm, wd_j, loss_angle_deg``."""
        return pd.DataFrame(
            {
                "cycle": np.arange(1, len(self.loops) + 1),
                "cdyn_n_per_mm": self.cdyn * 1e-3,
                "wd_j": self.wd,
                "loss_angle_deg": np.rad2deg(self.loss_angle),
            }
        )

    def summary(self) -> dict:
        """Per-record means (and spreads: sample standard deviation over the cycles, 0 for one cycle).

        ``cdyn_n_per_mm`` is :func:`loop_model_cdyn` (eq. (18) on local fits of the cycle average
        about its extremes, noise bias removed; ``harmonics``: the loop model's, by BIC) with its
        standard error ``cdyn_se_n_per_mm`` and 95 % interval ``cdyn_ci_low_n_per_mm,
        cdyn_ci_high_n_per_mm`` (value +- 1.96 se); ``cdyn_raw_n_per_mm`` the mean of the per-cycle
        values of eq. (18) on the raw samples, which the force noise biases upwards (the extremes
        of noisy samples overshoot by about one sigma each).

        Keys: ``amplitude_mm, frequency_hz, offset_mm, cdyn_n_per_mm, cdyn_se_n_per_mm,
        cdyn_ci_low_n_per_mm, cdyn_ci_high_n_per_mm, harmonics, cdyn_raw_n_per_mm, wd_j, wd_se_j,
        loss_angle_deg, cycles, drift, cdyn_std_n_per_mm, wd_std_j, loss_angle_std_deg,
        samples_per_cycle, force_noise_n, synthetic, notes`` (the sanity notes joined by "; ").
        """

        def std(x):
            return float(np.std(x, ddof=1)) if len(x) > 1 else 0.0

        return {
            "amplitude_mm": self.amplitude * 1e3,
            "frequency_hz": self.frequency,
            "offset_mm": self.offset * 1e3,
            "cdyn_n_per_mm": self.cdyn_record * 1e-3,
            "cdyn_se_n_per_mm": self.cdyn_se * 1e-3,
            "cdyn_ci_low_n_per_mm": (self.cdyn_record - 1.96 * self.cdyn_se) * 1e-3,
            "cdyn_ci_high_n_per_mm": (self.cdyn_record + 1.96 * self.cdyn_se) * 1e-3,
            "harmonics": self.harmonics,
            "cdyn_raw_n_per_mm": float(np.mean(self.cdyn)) * 1e-3,
            "wd_j": float(np.mean(self.wd)),
            "wd_se_j": self.wd_se,
            "loss_angle_deg": float(np.rad2deg(np.mean(self.loss_angle))),
            "cycles": len(self.loops),
            "drift": bool(self.drift),
            "cdyn_std_n_per_mm": std(self.cdyn) * 1e-3,
            "wd_std_j": std(self.wd),
            "loss_angle_std_deg": float(np.rad2deg(std(self.loss_angle))),
            "samples_per_cycle": self.samples_per_cycle,
            "force_noise_n": self.force_noise,
            "synthetic": self.synthetic,
            "notes": "; ".join(self.notes),
        }


def _mean_dt(t):
    """Mean sampling step [s] (robust to time stamps rounded to a few digits)."""
    return float((t[-1] - t[0]) / (len(t) - 1))


def _cycles(t, z, force, frequency):
    """Cut the whole cycles from the first sample -> (list of z, list of force, samples per cycle, resampled).

    Raw samples when the sampling is uniform and the grid of cycles drifts by less than half a
    sample over the record; otherwise a cubic spline resampled at ``ceil(samples per cycle)``
    instants per cycle (a cycle may end up to half a step after the last sample).
    """
    dt = _mean_dt(t)
    period = 1.0 / frequency
    spc = period / dt
    span = t[-1] - t[0]
    uniform = np.allclose(np.diff(t), dt, rtol=0, atol=1e-2 * dt)
    n_int = int(round(spc))
    m_int = len(t) // n_int if n_int > 0 else 0
    if uniform and m_int >= 1 and abs(spc - n_int) * m_int < 0.5:
        return (
            [z[k * n_int : (k + 1) * n_int] for k in range(m_int)],
            [force[k * n_int : (k + 1) * n_int] for k in range(m_int)],
            spc,
            False,
        )
    n = int(np.ceil(spc))
    m = max(int(np.floor((span + 0.5 * dt) / period - (n - 1) / n + 1e-9)) + 1, 0)
    zs, fs = CubicSpline(t, z), CubicSpline(t, force)
    tc = [t[0] + period * (k + np.arange(n) / n) for k in range(m)]
    return [zs(x) for x in tc], [fs(x) for x in tc], spc, True


def _force_noise(cycle_force):
    """Force noise [N] (1 sigma): residual of each cycle beyond its first ``N // 10`` harmonics."""
    ss, dof = 0.0, 0
    for f in cycle_force:
        n = len(f)
        h = max(n // 10, 3)
        spec = np.fft.rfft(f)
        spec[: h + 1] = 0.0
        r = np.fft.irfft(spec, n)
        ss += float(r @ r)
        dof += max(n - 2 * h - 1, 1)
    return np.sqrt(ss / dof)


#: harmonics kept by :func:`smoothed_cdyn`
SMOOTHING_HARMONICS = 20


def smoothed_cdyn(cycle_force, amplitude, harmonics=SMOOTHING_HARMONICS) -> float:
    r"""Eq. (18) on the cycle-averaged force, low-pass filtered to its first ``harmonics`` harmonics [N/m].

    The estimator of earlier versions, kept for comparison: with a fixed 20 harmonics the noise
    left on the curve still lifts its extremes (+0.4 to +0.7 % at 0.3 mm with 2 N of noise);
    :func:`loop_model_cdyn` fits each extreme locally instead.
    """
    n = min(len(c) for c in cycle_force)
    f = np.mean([np.asarray(c[:n], float) for c in cycle_force], axis=0)
    spec = np.fft.rfft(f)
    spec[min(harmonics, n // 8) + 1 :] = 0.0
    fine = np.fft.irfft(spec * 20, 20 * n)
    return float((fine.max() - fine.min()) / (2.0 * amplitude))


def harmonic_count(cycle_force, max_harmonics: int | None = None) -> int:
    r"""Harmonics :math:`H` of the loop model by the Bayesian information criterion.

    The force of :math:`m` cycles of :math:`n` samples (:math:`N = mn`) is modelled as a
    trigonometric polynomial of the excitation frequency, :math:`F(t) = a_0 + \sum_{h=1}^{H}
    (a_h\cos h\omega t + b_h\sin h\omega t)`, fitted by least squares (the cycle average's first
    :math:`H` Fourier coefficients). :math:`H` minimizes
    :math:`\mathrm{BIC}(H) = N\ln(\mathrm{RSS}_H/N) + (2H+1)\ln N`, ``max_harmonics``
    (default :math:`n/8`, at most 60) at most.

    References
    ----------
    Schwarz, G. (1978): Estimating the dimension of a model. Annals of Statistics 6(2), 461-464.
    """
    n = min(len(c) for c in cycle_force)
    f = np.array([np.asarray(c[:n], float) for c in cycle_force])
    m, big_n = f.shape[0], f.size
    spec = np.fft.rfft(f.mean(axis=0))
    # sum of squares over all samples explained by harmonic h (h < n/2): 2 m |c_h|^2 / n
    explained = 2.0 * m * np.abs(spec[1:]) ** 2 / n
    total = float(np.sum((f - f.mean()) ** 2))
    h_max = min(max(n // 8, 1), 60) if max_harmonics is None else int(max_harmonics)
    rss = np.maximum(total - np.cumsum(explained[:h_max]), 1e-300)
    h = np.arange(1, h_max + 1)
    bic = big_n * np.log(rss / big_n) + (2 * h + 1) * np.log(big_n)
    return int(h[np.argmin(bic)])


#: harmonics of the curve that locates the force extremes for :func:`loop_model_cdyn` (at most n/8; its
#: ``method="fourier"`` takes the extremes there: the truncation (Gibbs) error of a friction loop's kinks
#: below ~0.05 %)
CDYN_HARMONICS = 25
#: parametric bootstrap draws of the noise bias and standard error of c_dyn
CDYN_DRAWS = 100
#: level of the test whether the harmonics beyond the loop model's carry content (a friction corner)
CUT_CONTENT_LEVEL = 0.95


def _cut_content(spec, h_model, h, sd) -> bool:
    r"""Whether harmonics ``h_model+1 .. h`` of ``spec`` carry more than noise of ``sd`` per real part.

    Under noise alone :math:`\sum_k |c_k|^2/\mathrm{sd}^2` is :math:`\chi^2` with :math:`2(h - h_{model})`
    degrees of freedom; content is declared above its :data:`CUT_CONTENT_LEVEL` quantile.
    """
    if h <= h_model:
        return False
    from scipy.stats import chi2

    stat = float(np.sum(np.abs(spec[h_model + 1 : h + 1]) ** 2)) / sd**2
    return bool(stat > chi2.ppf(CUT_CONTENT_LEVEL, 2 * (h - h_model)))


def _trig_ptp(spec, n, fine=10):
    """Peak-to-peak [N] of the trigonometric polynomials ``spec`` (rfft rows), evaluated ``fine`` times finer."""
    return np.ptp(np.fft.irfft(spec * fine, fine * n, axis=-1), axis=-1)


#: half-width of the local fit about each force extreme, as a fraction of the cycle (22.5 deg of phase:
#: inside the first stick of the stiffest friction corner tried, 14 samples of 200 after the turning point)
CDYN_WINDOW = 1.0 / 16.0


def _extreme_basis(x, knot):
    """Columns of the local model: 1, x, x^2 and, with a ``knot`` (at x = 0), the one-sided (x_+)^2."""
    cols = [np.ones_like(x), x, x * x]
    if knot:
        cols.append(np.maximum(x, 0.0) ** 2)
    return np.column_stack(cols)


def _local_extreme(g, centre, turning, half_width, sd, draws, rng):
    r"""Largest value of the periodic curve ``g`` (one cycle, ``n`` samples) by a local fit about ``centre``.

    The samples within ``half_width`` of ``centre`` [samples] are fitted by least squares by a
    quadratic in time, with a second one-sided quadratic :math:`(t - t_r)_+^2` where a turning
    point ``t_r`` of the stroke (one of ``turning``) lies inside: a curve continuous with its
    slope there whose curvature may jump (a friction element that slips up to the turning point
    and sticks after it). The extreme is the fitted curve's largest value on a grid 16 times finer
    than the samples. ``draws`` copies of the fitted curve with white noise ``sd`` [N] on the
    samples, refitted, give its noise lift (bias) and spread -> (value, bias, copies).
    """
    n = len(g)
    lo, hi = int(np.floor(centre - half_width)), int(np.ceil(centre + half_width))
    tr = [t + n * np.round((centre - t) / n) for t in turning]
    inside = [t for t in tr if lo < t < hi]
    knot = bool(inside)
    t0 = inside[0] if knot else centre
    if knot and min(t0 - lo, hi - t0) < 3:  # a knot at the window's edge: fit one side only
        lo, hi = (int(np.ceil(t0)), hi) if t0 - lo < 3 else (lo, int(np.floor(t0)))
        knot = False
    idx = np.arange(lo, hi + 1)
    x = (idx - t0) / half_width
    pinv = np.linalg.pinv(_extreme_basis(x, knot))
    fine = _extreme_basis(np.linspace(x[0], x[-1], 16 * len(x)), knot)
    coef = pinv @ g[idx % n]
    value = float(np.max(fine @ coef))
    noise = sd * rng.standard_normal((len(idx), draws))
    copies = np.max(fine @ (coef[:, None] + pinv @ noise), axis=0)
    return value, float(np.mean(copies) - value), copies


def _local_cdyn(mean_force, estimate, turning, amplitude, sd, draws, rng):
    """Eq. (18) by :func:`_local_extreme` about the extremes of the trigonometric polynomial ``estimate``.

    Returns the bias-corrected value and the bootstrap copies [N/m].
    """
    n = len(mean_force)
    curve = np.fft.irfft(estimate * 10, 10 * n)
    half = max(CDYN_WINDOW * n, 3.0)
    turns = () if turning is None else (float(turning) % n, (float(turning) + 0.5 * n) % n)
    hi, b_hi, c_hi = _local_extreme(mean_force, np.argmax(curve) / 10.0, turns, half, sd, draws, rng)
    lo, b_lo, c_lo = _local_extreme(-mean_force, np.argmin(curve) / 10.0, turns, half, sd, draws, rng)
    return (hi + lo - b_hi - b_lo) / (2.0 * amplitude), (c_hi + c_lo) / (2.0 * amplitude)


def loop_model_cdyn(
    cycle_force,
    amplitude,
    sigma,
    harmonics=CDYN_HARMONICS,
    amplitude_se=0.0,
    draws=CDYN_DRAWS,
    seed=0,
    taper=True,
    turning=None,
    method="local",
):
    r"""Eq. (18) without the bias of noisy extremes: c_dyn [N/m], its standard error [N/m] and the loop model's
    harmonics.

    .. math:: c_{dyn} = \frac{\hat F_{max} - \hat F_{min} - b}{2\hat z}

    :math:`\hat z` is the amplitude of the displacement's fitted first harmonic. ``method="local"``
    (default): each extreme :math:`\hat F_{max}, \hat F_{min}` of the cycle-averaged force is the
    largest (smallest) value of a least-squares fit of the samples within :data:`CDYN_WINDOW` of a
    cycle (22.5 deg of phase) about it, located on the cycle average's first ``harmonics``
    harmonics (at most :math:`n/8`). The local model is a quadratic in time,

    .. math:: F(t) \approx a_0 + a_1 (t - t_r) + a_2 (t - t_r)^2 + a_3 (t - t_r)_+^2,

    the last term only where a turning point :math:`t_r` of the stroke lies in the window
    (``turning``: the sample position of the displacement's maximum in a cycle, the minimum half a
    cycle later; ``None``: no knot): continuous with its slope at the turning point (the stroke's
    velocity vanishes there), with a curvature that may jump -- the friction corner of a Jenkins or
    Masing element that slips up to the turning point and sticks after it. A truncated Fourier
    series cannot represent that corner without ringing; the local fit does, and it averages the
    noise over the window's 25 samples per cycle: its value at the centre carries the noise of a
    mean of about 11 samples (a quadratic's 9/4 variance factor), a 25-harmonic series' that of
    about 4 (:math:`n/(2H+1)`). The noise lift :math:`b` that remains (the fitted curve's maximum still
    rises with the noise, most on a flat top) and the standard error come from a parametric
    bootstrap on the fitted local curves: ``draws`` copies with white noise of
    :math:`\sigma/\sqrt m` [N] on the cycle average of :math:`m` cycles, refitted; :math:`b` is
    their mean extreme less the fitted one, the standard error their spread, combined with the
    relative error ``amplitude_se``/:math:`\hat z` of the amplitude. Fixed ``seed``: the same
    record gives the same numbers. The window lies within the first stick of the stiffest corner
    tried (a Jenkins element of 1e6 N/m slipping at 15 N along 0.3 mm sticks over 14 samples of
    200); a corner that sticks over less than the window (smaller amplitudes, stiffer friction)
    bends the fit.

    ``method="fourier"``: the estimator of earlier versions, for comparison: the extremes of the
    cycle average's first ``harmonics`` harmonics, :math:`b` by the same bootstrap on the loop
    model with :func:`harmonic_count` harmonics (BIC) -- where a :math:`\chi^2` test of the
    harmonics beyond finds content (:func:`_cut_content`, a friction corner the truncation rings
    about) on its Fejér mean :math:`c_k (1 - k/(H+1))` (``taper=False``: without that step).

    Monte Carlo on records of the model (``tests/test_records.py``; 3 cycles of 200 samples at
    0.3 mm with 2 N of force and 2 um of displacement noise, 1000 records at each of 0.1, 1 and
    5 Hz, Monte Carlo errors 0.006-0.032 %): bias -0.08, -0.01, -0.03 % on smooth loops (Masing +
    Maxwell bellows), +0.03, -0.07, -0.02 % with a stiff Jenkins element, +0.04, -0.02, -0.02 % with
    a stiff Masing element (friction corners), with a standard error 15-35 % below the Fourier
    estimator's. The -0.08 % of the smooth loop at 0.1 Hz (a flat top) is real: the window is
    centred on the noisy curve's extreme, which the bootstrap of the fitted curve does not repeat.
    The Fourier estimator read +0.18 to +0.21 % high on the corner loops at 0.1 and 1 Hz (+0.5 to
    +1.3 % without the Fejér mean), the fixed 20-harmonic low-pass of :func:`smoothed_cdyn` 0.4-0.7 %,
    the raw samples' extremes several %. The 95 % interval covers the truth in 93-96 % of the
    records of each loop.

    Returns
    -------
    (cdyn, se, harmonics) : (float, float, int)
        ``harmonics``: those of the loop model by :func:`harmonic_count` (either method).

    References
    ----------
    docs/model.md, section 7 (eq. (18)); Efron, B. and Tibshirani, R. J. (1993): An Introduction
    to the Bootstrap, ch. 6 and 10 (parametric bootstrap, bias estimation); Fan, J. and Gijbels, I.
    (1996): Local Polynomial Modelling and Its Applications, ch. 3.

    Examples
    --------
    A spring of 50 N/mm along 0.3 mm, three cycles of 200 samples with 2 N of noise:

    >>> import numpy as np
    >>> z = 0.3e-3 * np.sin(2 * np.pi * np.arange(200) / 200)
    >>> rng = np.random.default_rng(1)
    >>> cycles = [50e3 * z + 2.0 * rng.standard_normal(200) for _ in range(3)]
    >>> cdyn, se, h = loop_model_cdyn(cycles, 0.3e-3, sigma=2.0, turning=50)
    >>> abs(cdyn / 50e3 - 1) < 3 * se / 50e3, h
    (True, 1)
    """
    if method not in ("local", "fourier"):
        raise ValueError(f"loop_model_cdyn: method {method!r}: expected 'local' or 'fourier'")
    n = min(len(c) for c in cycle_force)
    m = len(cycle_force)
    mean_force = np.mean([np.asarray(c[:n], float) for c in cycle_force], axis=0)
    spec = np.fft.rfft(mean_force)
    h = max(1, min(int(harmonics), n // 8))
    h_model = harmonic_count(cycle_force, max_harmonics=h)
    estimate = spec.copy()
    estimate[h + 1 :] = 0.0
    rng = np.random.default_rng(seed)
    if method == "local":
        value, copies = _local_cdyn(mean_force, estimate, turning, amplitude, sigma / np.sqrt(m), draws, rng)
        cdyn = float(value)
    else:
        cdyn, copies = _fourier_cdyn(
            spec, estimate, n, (h, h_model), amplitude, sigma * np.sqrt(n / (2.0 * m)), (draws, rng, taper)
        )
    se_rel = np.hypot(np.std(copies, ddof=1) / abs(cdyn) if cdyn else np.inf, amplitude_se / amplitude)
    return float(cdyn), float(abs(cdyn) * se_rel), h_model


def _fourier_cdyn(spec, estimate, n, harmonics, amplitude, sd, bootstrap):
    """Eq. (18) on the truncated Fourier series ``estimate`` (of ``n`` samples), bootstrap on the loop model.

    ``harmonics = (h, h_model)``, ``bootstrap = (draws, rng, taper)`` -> (value, copies) [N/m].
    """
    h, h_model = harmonics
    draws, rng, taper = bootstrap
    model = spec.copy()
    model[h_model + 1 :] = 0.0
    if taper and sd > 0 and _cut_content(spec, h_model, h, sd):  # a corner the loop model cuts: no ringing
        model = model * np.clip(1.0 - np.arange(model.size) / (h_model + 1.0), 0.0, 1.0)
    noise = np.zeros((draws, spec.size), complex)
    noise[:, 1 : h + 1] = sd * (rng.standard_normal((draws, h)) + 1j * rng.standard_normal((draws, h)))
    copies = _trig_ptp(model + noise, n)
    bias = float(np.mean(copies) - _trig_ptp(model, n))
    return (float(_trig_ptp(estimate, n)) - bias) / (2.0 * amplitude), copies / (2.0 * amplitude)


def _noise_scatter(cycle_z, cycle_force, amplitude, sigma, n_trials=64):
    r"""Std of per-cycle c_dyn [N/m] and W_d [J] due to force noise ``sigma`` [N] (Monte Carlo on the mean loop).

    Vectorized over the trials: eq. (18) on the sampled extremes and the closed trapezoid
    :math:`\oint F\,dz`, as :func:`~airspring.analysis.loops.loop_characteristics` takes them on
    a measured loop (without its parabolic refinement of the peaks: a spread, not a value).
    """
    n = min(len(c) for c in cycle_force)
    z = np.mean([c[:n] for c in cycle_z], axis=0)
    f = np.mean([c[:n] for c in cycle_force], axis=0)
    rng = np.random.default_rng(12345)
    trials = f + sigma * rng.standard_normal((n_trials, n))
    cdyn = np.ptp(trials, axis=1) / (2.0 * amplitude)
    closed = np.concatenate([trials, trials[:, :1]], axis=1)
    dz = np.diff(np.append(z, z[0]))
    wd = 0.5 * (closed[:, 1:] + closed[:, :-1]) @ dz
    return float(np.std(cdyn)), float(np.std(wd))


#: plausible ranges of a rig or pleat record: amplitude [m], c_dyn [N/m]; outside, a note
PLAUSIBLE_AMPLITUDE = (5e-6, 0.2)
PLAUSIBLE_CDYN = (1e3, 1e8)


def sanity_notes(amplitude: float, cdyn: float, mean_abs_force: float) -> tuple:
    """Notes (not errors) on a record whose numbers look off by 1000: mm against m or um, N against kN.

    ``amplitude`` [m] outside :data:`PLAUSIBLE_AMPLITUDE` (5 um to 200 mm) or ``cdyn`` [N/m]
    outside :data:`PLAUSIBLE_CDYN` (1 N/mm to 100 kN/mm; air springs and bellows lie within).

    Examples
    --------
    >>> sanity_notes(1e-3, 200e3, 6400.0)
    ()
    >>> sanity_notes(1e-6, 200e6, 6400.0)[0][:44]
    'displacement amplitude 0.001 mm is tiny: is '
    """
    notes = []
    lo, hi = PLAUSIBLE_AMPLITUDE
    if amplitude < lo:
        notes.append(
            f"displacement amplitude {amplitude * 1e3:.3g} mm is tiny: is displacement_mm given in metres? "
            f"(x 1000 would be {amplitude * 1e6:.3g} mm)"
        )
    elif amplitude > hi:
        notes.append(
            f"displacement amplitude {amplitude * 1e3:.4g} mm is huge: is displacement_mm given in "
            f"micrometres? (/ 1000 would be {amplitude:.3g} mm)"
        )
    lo, hi = PLAUSIBLE_CDYN
    if 0 < abs(cdyn) < lo:
        notes.append(
            f"c_dyn {cdyn * 1e-3:.3g} N/mm is very low (mean |force| {mean_abs_force:.3g} N): is force_n given in kN?"
        )
    elif abs(cdyn) > hi:
        notes.append(
            f"c_dyn {cdyn * 1e-3:.3g} N/mm is very high: is force_n given in mN, or displacement_mm in metres?"
        )
    return tuple(notes)


def analyze_record(
    record: Record,
    min_samples_per_cycle: int = 20,
    cdyn_tolerance: float = 0.01,
    wd_tolerance: float = 0.02,
    drift_sigma: float = 4.0,
    min_line_fraction: float = 0.8,
) -> RecordAnalysis:
    r"""Excitation and per-cycle characteristics of a measured record.

    Parameters
    ----------
    record : Record
        Time [s], compression [m], force [N].
    min_samples_per_cycle : int
        Fewest samples per excitation period accepted.
    cdyn_tolerance, wd_tolerance : float
        ``drift`` is set when the range (max - min) over the cycles of c_dyn exceeds
        ``cdyn_tolerance`` times its mean, or that of W_d exceeds ``wd_tolerance`` times
        :math:`\max(|\bar W_d|, 0.01\,\pi\hat z\hat F_1)` (the floor keeps an almost elastic
        loop, W_d near 0, from flagging noise) -- in either case only if that range also
        exceeds ``drift_sigma`` standard deviations of the per-cycle value.
    drift_sigma : float
        Significance of a drift: the per-cycle scatter the force noise alone causes is found
        by a Monte Carlo on the mean loop (64 trials, fixed seed) with the estimated noise, so
        that noise is not taken for drift (the range of 3 normal values exceeds 4 sigma with a
        probability of about 1 %). 0 applies the tolerances alone.
    min_line_fraction : float
        Share of the displacement variance the excitation sine must explain.

    Returns
    -------
    RecordAnalysis
        The excitation's sine fit, the per-cycle loops (c_dyn [N/m], W_d [J]) and the record's c_dyn with its
        standard error (SI).

    Raises
    ------
    RecordError
        Naming the file: no periodic excitation (no dominant spectral line, or less than one
        full cycle), fewer than ``min_samples_per_cycle`` samples per cycle.

    Examples
    --------
    >>> import airspring as asp
    >>> a = asp.analyze_record(asp.read_record("tests/data/rig/a1mm_f2hz.csv"))   # synthetic record
    >>> round(a.frequency, 4), round(a.amplitude * 1e3, 3), len(a.loops), a.synthetic, a.drift   # Hz, mm
    (2.0, 1.0, 3, True, False)
    >>> round(a.cdyn_record * 1e-3, 1), round(a.cdyn_se * 1e-3, 2)     # c_dyn and its standard error [N/mm]
    (274.9, 0.23)
    """
    name = str(record.path) if record.path is not None else record.name
    t, z, force = (np.asarray(a, float) for a in (record.time, record.displacement, record.force))
    sine = fit_sine(t, z, name, min_line_fraction)
    spc = 1.0 / (sine.frequency * _mean_dt(t))
    if spc < min_samples_per_cycle:
        raise RecordError(
            f"{name}: too few samples per cycle: {spc:.1f} at {sine.frequency:.4g} Hz "
            f"(at least {min_samples_per_cycle} needed)"
        )
    zc, fc, spc, resampled = _cycles(t, z, force, sine.frequency)
    if not zc:
        raise RecordError(f"{name}: no periodic excitation: less than one full cycle recorded")
    loops: list[LoopCharacteristics] = [loop_characteristics(a, b, amplitude=sine.amplitude) for a, b in zip(zc, fc)]
    cd = np.array([c.cdyn for c in loops])
    wd = np.array([c.wd for c in loops])
    sigma = _force_noise(fc)
    wd_scale = max(
        abs(float(wd.mean())), 0.01 * np.pi * sine.amplitude * float(np.mean([c.f_amplitude for c in loops]))
    )
    drift = False
    if len(loops) > 1:
        s_cd, s_wd = _noise_scatter(zc, fc, sine.amplitude, sigma)
        drift = bool(
            np.ptp(cd) > max(cdyn_tolerance * abs(cd.mean()), drift_sigma * s_cd)
            or np.ptp(wd) > max(wd_tolerance * wd_scale, drift_sigma * s_wd)
        )
    # the stroke's maximum in a cycle cut from t[0]: phase 2 pi f t[0] + phase = pi/2
    turning = ((0.5 * np.pi - 2 * np.pi * sine.frequency * t[0] - sine.phase) / (2 * np.pi)) % 1.0 * len(fc[0])
    cdyn, cdyn_se, harmonics = loop_model_cdyn(
        fc, sine.amplitude, sigma, amplitude_se=sine.amplitude_se, turning=turning
    )
    notes = sanity_notes(sine.amplitude, cdyn, float(np.mean(np.abs(force))))
    if len(loops) == 1:
        notes += (ONE_CYCLE_NOTE,)
    an = RecordAnalysis(
        name=record.name,
        sine=sine,
        samples_per_cycle=float(spc),
        resampled=resampled,
        loops=loops,
        cycle_z=list(zc),
        cycle_force=list(fc),
        drift=drift,
        force_noise=float(sigma),
        synthetic=record.synthetic,
        cdyn_record=cdyn,
        cdyn_se=cdyn_se,
        harmonics=harmonics,
        notes=notes,
    )
    extra = passivity_notes(an)
    return replace(an, notes=notes + extra) if extra else an


#: the note of a record with one whole cycle: ``drift`` is False there because it cannot be judged
ONE_CYCLE_NOTE = "one whole cycle recorded: drift between cycles cannot be judged (record at least 2 cycles)"


def passivity_notes(an: RecordAnalysis, n_se: float = 4.0) -> tuple:
    r"""Notes on a loop no passive element gives: :math:`W_d < 0`, or a force leading by more than 90 deg.

    A passive spring-damper has a loss angle :math:`0 \le \delta \le 90^\circ` (:math:`W_d \ge 0`
    and a positive storage stiffness). With the mean loss angle :math:`\bar\delta` (circular mean
    over the cycles) and :math:`W_d` significant when beyond ``n_se`` standard errors
    (:attr:`RecordAnalysis.wd_se`) and 0.1 % of :math:`\pi\hat z\hat F_1`:

    * :math:`\bar\delta < -90^\circ`: the loop of a spring with its force sign reversed -- a
      tension-positive force channel (compression-positive expected);
    * :math:`-90^\circ \le \bar\delta < 0` with :math:`W_d < 0`: the force lags the displacement --
      a delay of the force channel against the displacement channel;
    * :math:`\bar\delta > 90^\circ` (by more than ``n_se`` standard errors and 1 deg): the force
      leads by more than any passive element gives -- a delay of the displacement channel, or an
      inertia force not compensated.
    """
    delta = float(np.degrees(np.angle(np.mean(np.exp(1j * an.loss_angle)))))
    wd = float(np.mean(an.wd))
    scale = np.pi * an.amplitude * float(np.mean([c.f_amplitude for c in an.loops]))
    negative = wd < -max(n_se * an.wd_se, 1e-3 * scale)
    if delta < -90.0:
        return (
            f"W_d = {wd:.4g} J < 0 and loss angle {delta:.4g} deg: the loop of a spring whose force sign is "
            f"reversed; is force_n tension-positive? (compression-positive expected: flip its sign)",
        )
    if negative:
        return (
            f"W_d = {wd:.4g} J < 0 (loss angle {delta:.4g} deg: the force lags the displacement), which no "
            f"passive element gives: a delay of the force channel against the displacement channel?",
        )
    spread = float(np.degrees(np.std(an.loss_angle, ddof=1) / np.sqrt(len(an.loops)))) if len(an.loops) > 1 else 0.0
    if delta > 90.0 + max(n_se * spread, 1.0):  # a pure damper sits at 90 deg: noise may carry it a little over
        return (
            f"loss angle {delta:.4g} deg: the force leads the displacement by more than the 90 deg any "
            f"passive element gives (negative storage stiffness): a delay of the displacement channel, "
            f"or an inertia force not compensated?",
        )
    return ()


def amplitude_classes(amplitude, rtol: float = 0.02) -> np.ndarray:
    """Group nearly equal amplitudes: each value -> the median of its group.

    Groups split where consecutive sorted values differ by more than ``rtol`` (relative).
    """
    a = np.asarray(amplitude, float)
    order = np.argsort(a)
    groups = np.zeros(len(a), int)
    g = 0
    for i in range(1, len(a)):
        if a[order[i]] > a[order[i - 1]] * (1 + rtol):
            g += 1
        groups[order[i]] = g
    out = np.empty(len(a))
    for k in range(g + 1 if len(a) else 0):
        out[groups == k] = np.median(a[groups == k])
    return out


def analyze_records(records, **options) -> pd.DataFrame:
    """Analyze records in memory (:class:`~airspring.io.records.Record`): the table of :func:`analyze_directory`.

    ``file`` is each record's name (its file name, or ``record<k>`` for one built in memory).
    """
    rows = [
        {"file": r.name if r.path is not None else f"record{k}", **analyze_record(r, **options).summary()}
        for k, r in enumerate(records)
    ]
    return _records_table(rows)


def _records_table(rows) -> pd.DataFrame:
    df = pd.DataFrame(rows)
    if df.empty:
        return df
    df.insert(1, "amplitude_class_mm", amplitude_classes(df["amplitude_mm"].to_numpy()))
    return df.sort_values(["amplitude_class_mm", "frequency_hz", "amplitude_mm"]).reset_index(drop=True)


def analyze_directory(path: str | os.PathLike[str], pattern: str = "*.csv", **options: Any) -> pd.DataFrame:
    """Analyze every record in a directory.

    Parameters
    ----------
    path : str or os.PathLike
        Directory of record CSV files.
    pattern : str
        Glob pattern of the files.
    **options
        Passed to :func:`analyze_record`.

    Returns
    -------
    pandas.DataFrame
        One row per record: ``file`` and the keys of :meth:`RecordAnalysis.summary`, plus
        ``amplitude_class_mm`` (nearly equal amplitudes grouped), sorted by amplitude class,
        then frequency.

    Raises
    ------
    RecordError
        No matching file, or a record that cannot be read or analyzed (the first one; see
        :func:`analyze_directory_partial` to analyze the good ones and collect the bad ones).

    Examples
    --------
    >>> import airspring as asp
    >>> t = asp.analyze_directory("tests/data/rig", pattern="a1mm_*.csv")   # 7 synthetic records
    >>> print(t[["frequency_hz", "amplitude_mm", "cdyn_n_per_mm", "wd_j"]].round(2).to_string(index=False))
     frequency_hz  amplitude_mm  cdyn_n_per_mm  wd_j
              0.1           1.0          91.44  0.13
              0.3           1.0          93.33  0.15
              1.0           1.0         135.18  0.31
              2.0           1.0         274.91  0.64
              5.0           1.0         466.08  0.70
             10.0           1.0         514.06  0.47
             15.0           1.0         524.13  0.36
    """
    path = Path(path)
    files = sorted(path.glob(pattern))
    if not files:
        raise RecordError(f"{path}: no files matching {pattern!r}")
    return _records_table([{"file": f.name, **analyze_record(read_record(f), **options).summary()} for f in files])


def analyze_directory_partial(path, pattern: str = "*.csv", **options):
    """Analyze every record of a directory that can be analyzed; collect the others with their problem.

    Returns
    -------
    (table, problems) : (pandas.DataFrame, list of str)
        The table of :func:`analyze_directory` for the good records (empty when none is good)
        and one message per bad record (each naming the file).

    Raises
    ------
    RecordError
        No matching file.
    """
    path = Path(path)
    files = sorted(path.glob(pattern))
    if not files:
        raise RecordError(f"{path}: no files matching {pattern!r}")
    rows, problems = [], []
    for f in files:
        try:
            rows.append({"file": f.name, **analyze_record(read_record(f), **options).summary()})
        except RecordError as exc:
            problems.append(str(exc))
    return _records_table(rows), problems


_NAME = re.compile(r"a(?P<a>[0-9.]+)mm_f(?P<f>[0-9.]+)hz", re.IGNORECASE)


def nominal_from_name(name: str):
    """Nominal amplitude [m] and frequency [Hz] from a file name like ``a1mm_f2hz.csv``, or None."""
    m = _NAME.search(str(name))
    return (float(m["a"]) * 1e-3, float(m["f"].rstrip("."))) if m else None
