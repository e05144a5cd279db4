r"""Displacement histories that drive an LFD (MODEL.md, "Characteristics under harmonic excitation").

Compression ``z`` [m], ``z > 0`` shortens the spring. Each excitation gives the compiled
kernels its arrays (:meth:`kernel_arrays`) and the times the integrator must step onto
(:meth:`stops`: turning points, sample instants), where the Jenkins histories are exact.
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

    def displacement(self, t):
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t))


@dataclass(frozen=True)
class Sampled:
    """A sampled displacement history, interpolated linearly (piecewise-constant velocity).

    Parameters
    ----------
    time : ndarray
        Strictly increasing instants [s].
    displacement : ndarray
        Compression [m] at those instants. Held constant outside the record.
    """

    time: np.ndarray
    displacement: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.time, float)
        z = np.asarray(self.displacement, float)
        if t.ndim != 1 or t.shape != z.shape or len(t) < 2:
            raise ValueError("a sampled excitation needs matching 1-D time and displacement arrays (>= 2 samples)")
        if np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t) & np.isfinite(z)):
            raise ValueError("a sampled excitation needs finite values and strictly increasing time")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "displacement", z)

    @property
    def range(self) -> tuple[float, float]:
        return float(self.displacement.min()), float(self.displacement.max())

    def kernel_arrays(self):
        return SAMPLED, np.zeros(4), self.time, self.displacement

    def stops(self, t0: float, t1: float) -> np.ndarray:
        t = self.time
        return t[(t > t0) & (t <= t1)]

    def displacement_at(self, t):
        return np.interp(t, self.time, self.displacement)
