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

import math
from dataclasses import dataclass, field

import numpy as np

from .numerics.kernels import HARMONIC, SAMPLED

__all__ = ["Harmonic", "Sampled", "Hermite", "Tracks", "Excitation"]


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

    Examples
    --------
    >>> import airspring as asp
    >>> h = asp.Harmonic(1e-3, 2.0)                        # 1 mm at 2 Hz
    >>> h.period, round(float(h.at(0.125)), 9)             # [s], z at a quarter period [m]
    (0.5, 0.001)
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

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Instants in (t0, t1) where a derivative of the excitation jumps: none (smooth) [s]."""
        return np.zeros(0)

    def at(self, t):
        """Compression [m] at times ``t`` [s]."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency * np.asarray(t))


@dataclass(frozen=True)
class Sampled:
    """A sampled displacement history, interpolated by a cubic spline (continuous velocity).

    A measured rig signal is smooth; a cubic spline (not-a-knot) keeps its velocity and
    acceleration continuous, so the rig's integration needs no stop at every sample. The turning
    points of the spline (roots of its derivative) are stops, where Jenkins elements are exact.
    Its third derivative jumps at the knots (:meth:`breakpoints`): a ride over a rough road,
    whose tire force follows the spline directly, lands on them.

    Parameters
    ----------
    time : ndarray
        Strictly increasing instants [s] (>= 4 samples).
    displacement : ndarray
        Compression [m] at those instants. Held constant outside the record.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> s = asp.Sampled(t, 1e-3 * t ** 2)                  # a parabola: the spline reproduces it
    >>> round(float(s.at(0.55)), 9), round(float(s.at(2.0)), 9)   # [m], held beyond the record
    (0.0003025, 0.001)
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
        c = self._spline().c  # (4, n-1), highest power first
        coef = np.zeros((len(self.time), 4))
        coef[:-1] = c[::-1].T
        return SAMPLED, np.zeros(4), self.time, coef.ravel()

    def _turning_points(self) -> np.ndarray:
        sp = self._spline()
        r = sp.derivative().roots(extrapolate=False)
        return r[np.isfinite(r)]  # a segment with an identically zero derivative reports NaN

    def stops(self, t0: float, t1: float) -> np.ndarray:
        """Turning points of the spline in (t0, t1] [s]."""
        r = self._turning_points()
        return np.sort(r[(r > t0) & (r <= t1)])

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """The spline's interior knots in (t0, t1) [s]: its third derivative jumps there.

        An integrator step across a knot sees a lower order of smoothness; a ride that lands on
        them (:func:`airspring.vehicle.ride`) rejected 73 % fewer steps on an ISO 8608 road and was
        3x more accurate at the same tolerance (docs/vehicle.md).
        """
        k = self.time[1:-1]
        return k[(k > t0) & (k < t1)]

    def at(self, t):
        """Compression [m] at times ``t`` [s] (the spline; held constant outside the record)."""
        tt = np.clip(np.asarray(t, float), self.time[0], self.time[-1])
        return self._spline()(tt)


@dataclass(frozen=True)
class Hermite:
    r"""One cubic Hermite segment: the compression between two instants where it and its rate are known.

    .. math::
        z(t) = z_0 + \dot z_0 s + c_2 s^2 + c_3 s^3, \quad s = t - t_0, \quad h = t_1 - t_0,

        c_2 = \frac{3 (z_1 - z_0)/h - 2 \dot z_0 - \dot z_1}{h}, \qquad
        c_3 = \frac{\dot z_0 + \dot z_1 - 2 (z_1 - z_0)/h}{h^2}

    so that :math:`z(t_1) = z_1`, :math:`\dot z(t_1) = \dot z_1`. It is the input of one
    communication step of a co-simulation (:class:`~airspring.analysis.force_element.ForceElement`):
    the excitation is a two-knot ``SAMPLED`` one whose segment coefficients are set directly.
    Held at :math:`z_1` after :math:`t_1` and at :math:`z_0` before :math:`t_0`.

    Parameters
    ----------
    t0, t1 : float
        Start and end of the segment [s], ``t1 > t0``.
    z0, zdot0, z1, zdot1 : float
        Compression [m] and its rate [m/s] at both ends.

    Examples
    --------
    >>> seg = Hermite(0.0, 1e-3, 0.0, 1.0, 1e-3, 1.0)   # constant velocity 1 m/s
    >>> float(seg.at(0.5e-3))
    0.0005
    """

    t0: float
    t1: float
    z0: float
    zdot0: float
    z1: float
    zdot1: float

    def __post_init__(self):
        vals = (self.t0, self.t1, self.z0, self.zdot0, self.z1, self.zdot1)
        if not all(map(math.isfinite, vals)):
            raise ValueError(f"a Hermite segment needs finite times and values; got {vals}")
        if not self.t1 > self.t0:
            raise ValueError(f"a Hermite segment needs t1 > t0; got t0 = {self.t0} s, t1 = {self.t1} s")

    def coefficients(self) -> tuple:
        """``(c0, c1, c2, c3)`` with ``z = c0 + c1 s + c2 s^2 + c3 s^3``, ``s = t - t0`` [m, m/s, m/s^2, m/s^3]."""
        h = self.t1 - self.t0
        slope = (self.z1 - self.z0) / h
        return (
            self.z0,
            self.zdot0,
            (3.0 * slope - 2.0 * self.zdot0 - self.zdot1) / h,
            (self.zdot0 + self.zdot1 - 2.0 * slope) / (h * h),
        )

    def kernel_arrays(self):
        return SAMPLED, np.zeros(4), np.array([self.t0, self.t1]), np.array([*self.coefficients(), 0.0, 0.0, 0.0, 0.0])

    def _turning_points(self) -> np.ndarray:
        """Roots of :math:`\\dot z = c_1 + 2 c_2 s + 3 c_3 s^2` inside (t0, t1) [s]."""
        _, c1, c2, c3 = self.coefficients()
        a, b, c = 3.0 * c3, 2.0 * c2, c1
        h = self.t1 - self.t0
        if abs(a) * h <= 1e-12 * (abs(b) + abs(c) / h):  # (almost) a parabola: one root
            roots = [-c / b] if b != 0.0 else []
        else:
            disc = b * b - 4.0 * a * c
            if disc < 0.0:
                return np.zeros(0)
            q = -0.5 * (b + math.copysign(math.sqrt(disc), b))  # the stable pair of roots
            roots = [q / a] + ([c / q] if q != 0.0 else [])
        return np.array(sorted(self.t0 + s for s in roots if 1e-12 * h < s < h * (1.0 - 1e-12)))

    def stops(self, t0: float, t1: float) -> np.ndarray:
        """Turning points of the segment in (t0, t1] [s]."""
        r = self._turning_points()
        return r[(r > t0) & (r <= t1)]

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """Instants in (t0, t1) where a derivative jumps: none inside the one cubic segment [s]."""
        return np.zeros(0)

    @property
    def range(self) -> tuple[float, float]:
        v = self.at(np.concatenate(([self.t0, self.t1], self._turning_points())))
        return float(v.min()), float(v.max())

    def at(self, t):
        """Compression [m] at times ``t`` [s] (held constant outside the segment)."""
        s = np.clip(np.asarray(t, float), self.t0, self.t1) - self.t0
        c0, c1, c2, c3 = self.coefficients()
        return c0 + s * (c1 + s * (c2 + s * c3))


@dataclass(frozen=True)
class Tracks:
    """Several sampled histories over the same instants: the left and right tracks of a road under a vehicle.

    Each track is a :class:`Sampled` cubic spline; a mechanics reads track ``j`` through
    :func:`~airspring.numerics.header.track_excitation` (a multibody contact on its track, delayed).
    The first track is what a one-track mechanics sees.

    Parameters
    ----------
    time : ndarray
        Strictly increasing instants [s] (>= 4 samples).
    displacements : sequence of ndarray
        One history [m] per track at those instants.
    """

    time: np.ndarray
    displacements: tuple
    _tracks: tuple = field(init=False, repr=False, compare=False)  # the Sampled splines, made from the two above

    def __post_init__(self):
        tracks = tuple(Sampled(self.time, d) for d in self.displacements)
        if not tracks:
            raise ValueError("a road of tracks needs at least one track")
        object.__setattr__(self, "time", tracks[0].time)
        object.__setattr__(self, "displacements", tuple(t.displacement for t in tracks))
        object.__setattr__(self, "_tracks", tracks)

    @property
    def tracks(self) -> tuple:
        """The tracks as :class:`Sampled` histories."""
        return self._tracks

    @property
    def range(self) -> tuple[float, float]:
        """Lowest and highest height [m] of any track (samples and turning points of the splines)."""
        lo, hi = zip(*(t.range for t in self._tracks))
        return float(min(lo)), float(max(hi))

    def kernel_arrays(self):
        """The knots and every track's spline coefficients, track after track (4 per knot)."""
        coef = [t.kernel_arrays()[3] for t in self._tracks]
        return SAMPLED, np.zeros(4), self.time, np.concatenate(coef)

    def at(self, t, track: int = 0):
        """Height [m] of ``track`` at times ``t`` [s]."""
        return self._tracks[track].at(t)

    def breakpoints(self, t0: float, t1: float) -> np.ndarray:
        """The splines' interior knots in (t0, t1) [s] (the same for every track)."""
        return self._tracks[0].breakpoints(t0, t1)


#: a prescribed compression history of one strut (a vehicle's road of several tracks is a :class:`Tracks`)
Excitation = Harmonic | Sampled | Hermite
