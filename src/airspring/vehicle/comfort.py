r"""Ride comfort: the ISO 2631-1 frequency weightings of whole-body vibration.

A person seated on the body of a car feels the body acceleration through a frequency
weighting: ``"Wk"`` for the vertical (z) direction at the seat, ``"Wd"`` for the horizontal
(x, y) directions, ``"We"`` for the rotations (roll, pitch, yaw; ISO 2631-1 Table A.2). Each weighting is the
product of four analog filters (ISO 2631-1 Annex A, the same parameters in ISO 8041 Table 4), in the Laplace
variable :math:`p = j 2\pi f`, :math:`\omega_i = 2\pi f_i`:

band limiting, a 2nd-order Butterworth high-pass at :math:`f_1` and low-pass at :math:`f_2`,

.. math::
    H_h = \frac{1}{1 + \sqrt2\,\omega_1/p + (\omega_1/p)^2}, \qquad
    H_l = \frac{1}{1 + \sqrt2\,p/\omega_2 + (p/\omega_2)^2},

the acceleration-velocity transition

.. math::
    H_t = \frac{1 + p/\omega_3}{1 + p/(Q_4\omega_4) + (p/\omega_4)^2},

and the upward step (Wk only)

.. math::
    H_s = \frac{1 + p/(Q_5\omega_5) + (p/\omega_5)^2}{1 + p/(Q_6\omega_6) + (p/\omega_6)^2}
          \left(\frac{\omega_5}{\omega_6}\right)^2 .

The weighted rms of an acceleration is the rms of the signal filtered by :math:`W = H_h H_l
H_t H_s`; here in the time domain by the bilinear transform of :math:`W` at the sampling
rate (second-order sections, :func:`weighting_filter`).

References
----------
.. [1] ISO 2631-1:1997, Mechanical vibration and shock -- Evaluation of human exposure to
   whole-body vibration -- Part 1: General requirements. Annex A (filter parameters, Table A.1)
   and Table 3 (the weighting factors at the one-third-octave frequencies).
.. [2] ISO 8041-1:2017, Human response to vibration -- Measuring instrumentation, Table 4
   (the same filter parameters) and Annex B (the design-goal weighting factors).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np

if TYPE_CHECKING:
    import numpy.typing as npt

__all__ = ["WEIGHTINGS", "Weighting", "weighting", "weighting_filter", "weighted_rms", "psd"]


@dataclass(frozen=True)
class Weighting:
    """The filter parameters of one frequency weighting (ISO 2631-1 Table A.1), frequencies [Hz].

    ``f5 = None`` means no upward step (:math:`H_s = 1`).
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None

    def factors(self) -> list[tuple[list, list, float]]:
        r"""The factors of :math:`W(p)`: ``(numerator, denominator, f_c)`` each, polynomials in
        descending powers of :math:`p`, and the frequency [Hz] that characterizes the factor
        (where the digital filter is prewarped)."""
        w1, w2, w3, w4 = (2 * np.pi * f for f in (self.f1, self.f2, self.f3, self.f4))
        out = [
            ([1.0, 0.0, 0.0], [1.0, np.sqrt(2) * w1, w1**2], self.f1),  # H_h
            ([w2**2], [1.0, np.sqrt(2) * w2, w2**2], self.f2),  # H_l
            # H_t = (w4^2 / w3) (p + w3) / (p^2 + w4/Q4 p + w4^2)
            ([w4**2 / w3, w4**2], [1.0, w4 / self.q4, w4**2], self.f4),
        ]
        if self.f5 is not None:
            # H_s (w5/w6)^2 = (p^2 + w5/Q5 p + w5^2) / (p^2 + w6/Q6 p + w6^2)
            f6, q5, q6 = cast(float, self.f6), cast(float, self.q5), cast(float, self.q6)  # given with f5
            w5, w6 = 2 * np.pi * self.f5, 2 * np.pi * f6
            out.append(([1.0, w5 / q5, w5**2], [1.0, w6 / q6, w6**2], float(np.sqrt(self.f5 * f6))))
        return out

    def analog(self) -> tuple[np.ndarray, np.ndarray]:
        r"""Numerator and denominator of :math:`W(p)` in descending powers of :math:`p` [s]."""
        num, den = np.ones(1), np.ones(1)
        for b, a, _ in self.factors():
            num, den = np.polymul(num, b), np.polymul(den, a)
        return num, den


#: the weightings by name (ISO 2631-1 Table A.1; ISO 8041-1 Table 4)
WEIGHTINGS: dict[str, Weighting] = {
    "Wk": Weighting("Wk", f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91),
    "Wd": Weighting("Wd", f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63),
    "We": Weighting("We", f1=0.4, f2=100.0, f3=1.0, f4=1.0, q4=0.63),
}


def _get(name: str) -> Weighting:
    try:
        return WEIGHTINGS[name]
    except (KeyError, TypeError):
        close = difflib.get_close_matches(str(name), WEIGHTINGS, n=1, cutoff=0.3)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(
            f"unknown frequency weighting {name!r}: expected one of {', '.join(map(repr, WEIGHTINGS))}{hint}"
        ) from None


def weighting(name: str, frequency_hz: npt.ArrayLike) -> np.ndarray:
    r"""The weighting factor :math:`|W(j 2\pi f)|` [-] of an ISO 2631-1 frequency weighting.

    Parameters
    ----------
    name : str
        ``"Wk"`` (vertical, seated) or ``"Wd"`` (horizontal).
    frequency_hz : array_like
        :math:`f` [Hz], > 0.

    Returns
    -------
    ndarray
        :math:`|W|`, the product of band limiting, transition and upward step (module docstring).

    References
    ----------
    ISO 2631-1:1997 Annex A and Table 3; ISO 8041-1:2017 Table 4.

    Examples
    --------
    >>> round(float(weighting("Wk", 6.3)), 3)
    1.054
    """
    w = _get(name)
    f = np.asarray(frequency_hz, float)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency_hz: expected positive finite frequencies [Hz]")
    num, den = w.analog()
    p = 2j * np.pi * f
    return np.abs(np.polyval(num, p) / np.polyval(den, p))


def weighting_filter(name: str, fs: float) -> np.ndarray:
    r"""The digital weighting filter at sampling rate ``fs`` [Hz], as second-order sections.

    Each factor of :math:`W(p)` (band limits, transition, step) is mapped by the bilinear
    transform (``scipy.signal.bilinear_zpk``) prewarped at its own characteristic frequency
    (at most f_s/4), so every corner lies where the standard puts it. Measured (tested) for
    :math:`100 \le f_s \le 10^4` Hz: the digital gain differs from :math:`|W(f)|` by less than
    1 % relative below :math:`\min(f_s/20, 100\ \mathrm{Hz})` and by less than 0.015
    (1.5 % of the peak weighting) absolute below :math:`f_s/10`. Use ``scipy.signal.sosfilt``.

    Parameters
    ----------
    name : str
        ``"Wk"`` or ``"Wd"``.
    fs : float
        Sampling rate [Hz].

    Returns
    -------
    ndarray
        ``sos`` array of shape (n, 6).

    References
    ----------
    ISO 8041-1:2017, 5.6 (digital realisation of the weightings); ISO 2631-1:1997 Annex A.

    Examples
    --------
    >>> from scipy.signal import sosfreqz
    >>> sos = weighting_filter("Wk", 1000.0)
    >>> _, h = sosfreqz(sos, worN=[6.3], fs=1000.0)
    >>> round(float(abs(h[0])), 3)
    1.054
    """
    from scipy import signal

    w = _get(name)
    if not (np.isfinite(fs) and fs > 0):
        raise ValueError(f"fs = {fs}: expected a positive sampling rate [Hz]")
    sections = []
    for b, a, fc in w.factors():
        fc = min(fc, fs / 4)
        # the bilinear transform maps analog omega_a to digital omega with omega_a = 2 fs tan(omega / (2 fs));
        # scaling the analog axis by `warp` makes the digital response equal the analog one at fc
        warp = np.tan(np.pi * fc / fs) * fs / (np.pi * fc)
        z, p, k = signal.tf2zpk(b, a)
        k = k * warp ** (len(p) - len(z))
        sections.append(signal.zpk2sos(*signal.bilinear_zpk(z * warp, p * warp, k, fs)))
    return np.vstack(sections)


def weighted_rms(signal_values: npt.ArrayLike, fs: float, name: str = "Wk") -> float:
    r"""The frequency-weighted rms :math:`a_w = \sqrt{\overline{a_w(t)^2}}` of an acceleration.

    Parameters
    ----------
    signal_values : array_like
        Acceleration samples [m/s^2] at the constant rate ``fs``.
    fs : float
        Sampling rate [Hz].
    name : str
        ``"Wk"`` (default), ``"Wd"`` or ``"We"`` (rotational: the signal in rad/s^2).

    Returns
    -------
    float
        :math:`a_w` [m/s^2] (or [rad/s^2]), the rms of the signal filtered by :func:`weighting_filter`.

    Notes
    -----
    The filter starts at rest; its transient (the 0.4 Hz high-pass, a few seconds) is part of
    the record, as in a measuring instrument (ISO 8041). For a pure sine of frequency f well
    inside the record, :math:`a_w \approx |W(f)|\,a_{rms}`.

    References
    ----------
    ISO 2631-1:1997, 6.4.1 (basic evaluation method, weighted rms acceleration).

    Examples
    --------
    >>> fs = 500.0
    >>> t = np.arange(0, 60, 1 / fs)
    >>> a = np.sqrt(2) * np.sin(2 * np.pi * 6.3 * t)        # rms 1 m/s^2
    >>> round(weighted_rms(a, fs, "Wk"), 2)
    1.05
    """
    from scipy import signal

    a = np.asarray(signal_values, float)
    if a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)):
        raise ValueError("weighted_rms: expected a 1-D array of finite acceleration samples")
    y = signal.sosfilt(weighting_filter(name, fs), a)
    return float(np.sqrt(np.mean(y**2)))


def psd(signal_values, fs: float, *, segment_s: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""One-sided power spectral density by Welch's method (``scipy.signal.welch``, Hann, 50 % overlap).

    Parameters
    ----------
    signal_values : array_like
        Samples at the constant rate ``fs`` (any unit u).
    fs : float
        Sampling rate [Hz] (or [1/m] for a road profile against distance).
    segment_s : float, optional
        Segment length [s] (in the unit of 1/fs); default an eighth of the record.

    Returns
    -------
    frequency : ndarray
        [Hz] (or [cycles/m]).
    density : ndarray
        [u^2/Hz]; its integral over frequency is the variance.

    Examples
    --------
    >>> f, s = psd(np.random.default_rng(0).standard_normal(8000), 100.0)
    >>> round(float(np.trapezoid(s, f)), 1)
    1.0
    """
    from scipy import signal

    x = np.asarray(signal_values, float)
    n = x.size if segment_s is None else int(round(segment_s * fs))
    nperseg = max(8, min(x.size, n if segment_s is not None else x.size // 8))
    return signal.welch(
        x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", scaling="density"
    )
