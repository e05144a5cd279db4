r"""Displacement histories that drive an LFD (docs/model.md, section 7).

Compression ``z`` [m], ``z > 0`` shortens the spring. Each excitation gives the compiled
kernels its arrays (:meth:`kernel_arrays`) and the times the integrator must step onto
(:meth:`stops`: turning points, sample instants), where the Jenkins histories are exact.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 7.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .numerics.kernels import HARMONIC, SAMPLED


@dataclass(frozen=True)
class Harmonic:
    r""":math:`z(t) = z_{off} + \hat z \sin(2\pi f t)`.

    Parameters
    ----------
    amplitude : float
        :math:`\hat z` [m], > 0.
    frequency : float
        :math:`f` [Hz], > 0.
    offset : float
        Static compression :math:`z_{off}` [m] about which it oscillates.
    """

    amplitude: float
    frequency: float
    offset: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.amplitude) and self.amplitude > 0):
            raise ValueError(f"amplitude = {self.amplitude} m: expected a positive amplitude")
        if not (np.isfinite(self.frequency) and self.frequency > 0):
            raise ValueError(f"frequency = {self.frequency} Hz: expected a positive frequency")

    @property
    def period(self) -> float:
        return 1.0 / self.frequency

    @property
    def range(self) -> tuple[float, float]:
        return self.offset - self.amplitude, self.offset + self.amplitude

    def kernel_arrays(self):
        return HARMONIC, np.array([self.amplitude, self.frequency, self.offset, 0.0]), np.zeros(1), np.zeros(1)

    def stops(self, t0: float, t1: float) -> np.ndarray:
        """Turning points :math:`t = T/4 + kT/2` in (t0, t1] [s]."""
        T = self.period
        k0 = int(np.floor((t0 - T / 4) / (T / 2))) + 1
        k1 = int(np.floor((t1 - T / 4) / (T / 2)))
        return T / 4 + np.arange(k0, k1 + 1) * T / 2

    def at(self, t):
        """Compression [m] at times ``t`` [s]."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t))


@dataclass(frozen=True)
class Sampled:
    """A sampled displacement history, interpolated by a cubic spline (continuous velocity).

    A measured rig signal is smooth; a cubic spline (not-a-knot) keeps its velocity and
    acceleration continuous, so the integrator needs no stop at every sample. The turning
    points of the spline (roots of its derivative) are stops, where Jenkins elements are exact.

    Parameters
    ----------
    time : ndarray
        Strictly increasing instants [s] (>= 4 samples).
    displacement : ndarray
        Compression [m] at those instants. Held constant outside the record.
    """

    time: np.ndarray
    displacement: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.time, float)
        z = np.asarray(self.displacement, float)
        if t.ndim != 1 or t.shape != z.shape or len(t) < 4:
            raise ValueError("a sampled excitation needs matching 1-D time and displacement arrays (>= 4 samples)")
        if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t) & np.isfinite(z)):
            raise ValueError("a sampled excitation needs finite values and strictly increasing time")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "displacement", z)

    @property
    def range(self) -> tuple[float, float]:
        v = self.at(np.concatenate((self.time, self._turning_points())))
        return float(v.min()), float(v.max())

    def _spline(self):
        from scipy.interpolate import CubicSpline
        return CubicSpline(self.time, self.displacement)

    def kernel_arrays(self):
        """Knots and the spline coefficients per segment, ``z = c0 + c1 s + c2 s^2 + c3 s^3`` with ``s = t - t_k``."""
        c = self._spline().c          # (4, n-1), highest power first
        coef = np.zeros((len(self.time), 4))
        coef[:-1] = c[::-1].T
        return SAMPLED, np.zeros(4), self.time, coef.ravel()

    def _turning_points(self) -> np.ndarray:
        sp = self._spline()
        r = sp.derivative().roots(extrapolate=False)
        return r[np.isfinite(r)]     # a segment with an identically zero derivative reports NaN

    def stops(self, t0: float, t1: float) -> np.ndarray:
        """Turning points of the spline in (t0, t1] [s]."""
        r = self._turning_points()
        return np.sort(r[(r > t0) & (r <= t1)])

    def at(self, t):
        """Compression [m] at times ``t`` [s] (the spline; held constant outside the record)."""
        tt = np.clip(np.asarray(t, float), self.time[0], self.time[-1])
        return self._spline()(tt)
