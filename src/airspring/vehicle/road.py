r"""Road profiles: the height of the road under the tire, against distance.

A road is a height profile :math:`h(x)` [m] over the distance :math:`x` [m] along the lane
(upward positive, zero mean for the random roads). Driven at the constant speed
:math:`v` [m/s], it becomes the vertical excitation of the tire contact point,
:math:`u(t) = h(v t)`, which the quarter car (:mod:`airspring.vehicle.dynamics`) is driven with:
:meth:`Road.excitation` returns it as an :mod:`airspring.excitation` history (``Sampled``,
or ``Harmonic`` for a sine road) whose "displacement" is the road height [m].

A road has one track (one height per distance) or two: the left and the right wheel path
at the lateral distance :math:`B` [m] (the vehicle's track width). The excitation of a
two-track road is an :class:`airspring.excitation.Tracks` (left, then right, over the same
instants); a one-track road's is as above.

Kinds:

* :func:`iso8608` -- a random road of an ISO 8608 class A..H, one-sided displacement PSD
  :math:`G_d(n) = G_d(n_0) (n/n_0)^{-2}`, :math:`n_0 = 0.1` cycles/m; with ``tracks=2`` a left
  and a right track with the coherence of an isotropic surface (:func:`isotropic_coherence`);
* :func:`sine` -- :math:`h = a \sin(2\pi x/\lambda)`;
* :func:`bump` -- one :math:`1-\cos` obstacle on a flat road;
* :func:`read_road` -- a measured profile (CSV ``distance_m, height_mm``, or
  ``distance_m, left_mm, right_mm`` for two tracks).

Files are CSV with the columns ``distance_m, height_mm`` (one track) or ``distance_m, left_mm,
right_mm`` (two tracks) (:meth:`Road.to_pandas`, :func:`write_road`); ``#`` comment lines are
allowed.

References
----------
.. [1] ISO 8608:2016, Mechanical vibration -- Road surface profiles -- Reporting of measured
   data. Table 3 (classes by the displacement PSD at n0 = 0.1 cycles/m, waviness w = 2) and
   Annex B (synthesis of a profile as a sum of harmonics of random phase).
.. [2] A. M. A. Kamash, J. D. Robson, "The application of isotropy in road surface modelling",
   Journal of Sound and Vibration 57(1), 1978 (the cross-spectrum of two parallel tracks
   of an isotropic surface from the spectrum of one track).
.. [3] K. Bogsjö, "Coherence of road roughness in left and right wheel-path", Vehicle System
   Dynamics 46(S1), 2008 (the coherence of isotropic surfaces with a PSD of waviness w, against
   measured roads).
.. [4] X. Liu, H. Wang, Y. Shan, T. He, "Construction of road roughness in left and right wheel
   paths based on PSD and coherence function", Mechanical Systems and Signal Processing 60-61,
   2015 (a common part in both tracks and an independent perturbation of each).
"""

from __future__ import annotations

import numbers
import os
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..io.arguments import shown
from ..io.errors import did_you_mean

if TYPE_CHECKING:
    from ..excitation import Harmonic, Sampled, Tracks

__all__ = [
    "ISO8608_CLASSES",
    "ISO8608_N0",
    "Road",
    "SampledRoad",
    "SineRoad",
    "iso8608_psd",
    "iso8608",
    "isotropic_coherence",
    "sine",
    "bump",
    "read_road",
    "write_road",
    "ROAD_COLUMNS",
    "TRACK_COLUMNS",
    "TRACK_NAMES",
    "DEFAULT_TRACK_WIDTH",
    "MAX_GAP_STEPS",
    "MAX_ROAD_SAMPLES",
    "require_road",
    "repeated",
]

#: reference spatial frequency of ISO 8608 [cycles/m]
ISO8608_N0 = 0.1
#: the geometric mean G_d(n0) [m^3] of each ISO 8608 class (x4 per class)
ISO8608_CLASSES: dict[str, float] = {c: 16e-6 * 4.0**k for k, c in enumerate("ABCDEFGH")}
#: the columns of a road file of one track
ROAD_COLUMNS = ("distance_m", "height_mm")
#: the tracks of a two-track road, in order (looking in the direction of travel)
TRACK_NAMES = ("left", "right")
#: the columns of a road file of two tracks
TRACK_COLUMNS = ("distance_m", "left_mm", "right_mm")
#: lateral distance [m] between the left and the right track of a two-track road unless given: the track
#: width of a mid-size car (1.5 .. 1.7 m)
DEFAULT_TRACK_WIDTH = 1.6
#: longest step of a road file's distance_m, in median steps: a measured profile samples the road at one
#: spacing (the roads written here too: iso8608, sine and bump are uniform); a step of a hundred spacings is
#: missing data, across which the cubic spline would invent the road
MAX_GAP_STEPS = 100.0

#: most samples of a road profile (8 bytes each, several arrays of them while it is made: ~1 GB)
MAX_ROAD_SAMPLES = 20_000_000


def _check_samples(n: float, what: str) -> None:
    """A ValueError when a road of ``n`` samples would exceed :data:`MAX_ROAD_SAMPLES` (``what`` names the inputs)."""
    if not n <= MAX_ROAD_SAMPLES:
        raise ValueError(
            f"{what}: {n:.4g} samples, more than the bound {MAX_ROAD_SAMPLES:.3g} (MAX_ROAD_SAMPLES); "
            f"expected a shorter road or a longer step"
        )


class Road(ABC):
    """What every road profile offers (a thin base class; see the kinds in the module docstring).

    Subclasses define ``length`` [m], :meth:`height` and :meth:`excitation`; a road of several
    tracks also ``n_tracks`` and ``track_width`` [m].

    Examples
    --------
    >>> import airspring as asp
    >>> road = asp.iso8608("B", 100.0, seed=1)                            # ISO 8608 class B, 100 m
    >>> isinstance(road, asp.Road), road.length, road.n_tracks
    (True, 100.0, 1)
    >>> round(road.duration(20.0), 6)                                      # at 20 m/s [s]
    5.0
    """

    length: float
    #: number of tracks (wheel paths): 1, or 2 (left, right)
    n_tracks: int = 1
    #: lateral distance [m] between the tracks of a two-track road (None: one track, or not known)
    track_width: float | None = None

    @abstractmethod
    def height(self, x) -> np.ndarray:
        """Road height [m] at the distances ``x`` [m]."""

    @abstractmethod
    def excitation(self, speed_m_s: float):
        """The height under the tire over time ``t = x / v`` [m] at the speed ``speed_m_s`` [m/s]."""

    def duration(self, speed_m_s: float) -> float:
        """Time [s] to drive the road at ``speed_m_s`` [m/s]."""
        return self.length / _speed(speed_m_s)

    def samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Distances [m] and heights [m] at which the profile is tabulated (files, plots)."""
        n = np.ceil(self.length / self._step()) + 1
        _check_samples(n, f"{getattr(self, 'name', 'road')}: length = {self.length:g} m")
        x = np.linspace(0.0, self.length, int(n))
        return x, self.height(x)

    def _step(self) -> float:
        return self.length / 1000

    def to_pandas(self):
        """The profile as a DataFrame: ``distance_m, height_mm`` (one track) or ``distance_m, left_mm, right_mm``."""
        import pandas as pd

        x, h = self.samples()
        if np.ndim(h) == 1:
            return pd.DataFrame({"distance_m": x, "height_mm": h * 1e3})
        return pd.DataFrame({"distance_m": x, **{f"{name}_mm": row * 1e3 for name, row in zip(TRACK_NAMES, h)}})


def _speed(speed_m_s: float) -> float:
    if not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise ValueError(f"speed = {speed_m_s} m/s: expected a positive speed")
    return float(speed_m_s)


@dataclass(frozen=True, eq=False)
class SampledRoad(Road):
    """A road given by samples, interpolated by a cubic spline (the one the excitation uses).

    Parameters
    ----------
    distance : ndarray
        Strictly increasing distances [m], starting anywhere (>= 4 samples); shifted to start at 0.
    elevation : ndarray
        Heights [m] there: shape ``(N,)`` for one track, ``(2, N)`` for two (left, right).
    name : str
        What it is (a file name, ``"ISO 8608 class C, seed 1"``...).
    track_width : float, optional
        Lateral distance [m] between the two tracks, where known (a two-track road only).
    """

    distance: np.ndarray
    elevation: np.ndarray
    name: str = "sampled road"
    track_width: float | None = None
    _spline: Any = field(init=False, repr=False, compare=False)  # scipy's CubicSpline

    def __post_init__(self):
        x = np.asarray(self.distance, float)
        h = np.asarray(self.elevation, float)
        if h.ndim == 2 and h.shape[0] == 1:
            h = h[0]
        if x.ndim != 1 or h.ndim not in (1, 2) or h.shape[-1] != x.size or x.size < 4:
            raise ValueError(
                f"{self.name}: expected a 1-D distance array and heights of the same length, one row "
                "per track (>= 4 samples)"
            )
        if h.ndim == 2 and h.shape[0] != len(TRACK_NAMES):
            raise ValueError(f"{self.name}: {h.shape[0]} tracks: expected 1 or {len(TRACK_NAMES)} (left, right)")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(h))):
            raise ValueError(f"{self.name}: distances and heights must be finite")
        if np.any(np.diff(x) <= 0):
            raise ValueError(f"{self.name}: distance must be strictly increasing")
        if self.track_width is not None and not (
            h.ndim == 2 and np.isfinite(self.track_width) and self.track_width > 0
        ):
            raise ValueError(
                f"{self.name}: track_width = {self.track_width:g} m: expected a positive width, "
                "and only for a road of two tracks"
            )
        from scipy.interpolate import CubicSpline

        object.__setattr__(self, "distance", x - x[0])
        object.__setattr__(self, "elevation", h)
        object.__setattr__(self, "_spline", CubicSpline(x - x[0], h, axis=h.ndim - 1))

    @property
    def length(self) -> float:  # type: ignore[override]  # Road declares it; a sampled road derives it
        return float(self.distance[-1])

    @property
    def n_tracks(self) -> int:  # type: ignore[override]  # Road's default 1; derived from the samples here
        """Number of tracks: 1, or 2 (left, right)."""
        return 1 if self.elevation.ndim == 1 else self.elevation.shape[0]

    def height(self, x, track: int | None = None) -> np.ndarray:
        """Height [m] at ``x`` [m] (the cubic spline through the samples; held outside the record).

        ``track``: None, every track (a two-track road: one row per track); 0 (left), 1 (right).
        """
        h = self._spline(np.clip(np.asarray(x, float), 0.0, self.length))
        if track is None:
            return h
        if track not in range(self.n_tracks):
            raise ValueError(f"{self.name}: track = {track}: expected 0 .. {self.n_tracks - 1}")
        return h if self.n_tracks == 1 else h[track]

    def track(self, j: int) -> "SampledRoad":
        """Track ``j`` (0 left, 1 right) as a one-track road (its heights, the same spline)."""
        if j not in range(self.n_tracks):
            raise ValueError(f"{self.name}: track = {j}: expected 0 .. {self.n_tracks - 1}")
        if self.n_tracks == 1:
            return self
        return SampledRoad(self.distance, self.elevation[j], name=f"{self.name}, {TRACK_NAMES[j]} track")

    def samples(self):
        return self.distance, self.elevation

    def excitation(self, speed_m_s: float) -> "Sampled | Tracks":
        """The road over time ``t = distance / v`` [s] at the speed ``speed_m_s`` [m/s]: the same cubic splines.

        One track: ``Sampled(time, height)``; two: ``Tracks(time, [left, right])`` [s, m].
        """
        from ..excitation import Sampled, Tracks  # (on use: the road module loads without the compiled code)

        time = self.distance / _speed(speed_m_s)
        if self.n_tracks == 1:
            return Sampled(time, self.elevation)
        return Tracks(time, tuple(self.elevation))


@dataclass(frozen=True, eq=False)
class SineRoad(Road):
    r"""A sine road :math:`h(x) = a \sin(2\pi x / \lambda)`.

    Parameters
    ----------
    wavelength : float
        :math:`\lambda` [m], > 0.
    amplitude : float
        :math:`a` [m], > 0.
    length : float
        Length of the road [m], > 0.
    """

    wavelength: float
    amplitude: float
    length: float
    name: str = "sine road"

    def __post_init__(self):
        for key in ("wavelength", "amplitude", "length"):
            v = getattr(self, key)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"sine road: {key} = {v} m: expected a positive length")

    def height(self, x) -> np.ndarray:
        return self.amplitude * np.sin(2 * np.pi * np.asarray(x, float) / self.wavelength)

    def _step(self) -> float:
        return min(self.wavelength / 50, self.length / 20)

    def excitation(self, speed_m_s: float) -> "Harmonic":
        r""":math:`u(t) = a \sin(2\pi (v/\lambda) t)` [m]: a harmonic of frequency :math:`v/\lambda` [Hz]."""
        from ..excitation import Harmonic

        return Harmonic(self.amplitude, _speed(speed_m_s) / self.wavelength)


def iso8608_psd(road_class: str, n) -> np.ndarray:
    r"""The geometric mean displacement PSD of an ISO 8608 class, :math:`G_d(n) = G_d(n_0)(n/n_0)^{-2}`.

    Parameters
    ----------
    road_class : str
        ``"A"`` .. ``"H"``.
    n : array_like
        Spatial frequency [cycles/m], > 0.

    Returns
    -------
    ndarray
        One-sided :math:`G_d` [m^3] (m^2 per cycle/m).

    References
    ----------
    ISO 8608:2016, Table 3 (A: 16e-6 m^3 at n0 = 0.1 cycles/m, x4 per class).

    Examples
    --------
    >>> float(iso8608_psd("C", 0.1))
    0.000256
    """
    g0 = _class_value(road_class)
    return g0 * (np.asarray(n, float) / ISO8608_N0) ** -2


def _class_value(road_class) -> float:
    key = str(road_class).strip().upper()
    if key not in ISO8608_CLASSES:
        raise ValueError(
            f"road class {road_class!r}: expected one of {', '.join(ISO8608_CLASSES)}"
            f"{did_you_mean(str(road_class), ISO8608_CLASSES)}"
        )
    return ISO8608_CLASSES[key]


def isotropic_coherence(n, track_width: float = DEFAULT_TRACK_WIDTH) -> np.ndarray:
    r"""The left/right coherence of an isotropic road surface with the ISO 8608 PSD (waviness 2).

    An isotropic surface has a two-dimensional spectrum that depends on :math:`|\kappa|` only.
    Kamash and Robson [2]_ express the cross-spectrum of two parallel tracks :math:`B` apart
    through it; for the one-track PSD :math:`G_d(n) \propto n^{-w}` it is real (Bogsjö [3]_
    compares it with measured roads). For the ISO 8608 waviness :math:`w = 2` (two-dimensional
    spectrum :math:`\propto |\kappa|^{-3}`) the integral is the cosine transform
    :math:`\int_0^\infty (1+u^2)^{-3/2}\cos(\beta u)\,du = \beta K_1(\beta)`:

    .. math::
        \rho(n) = \frac{G_{lr}(n)}{G_d(n)}
                 = \frac{\int (n^2+m^2)^{-3/2} \cos(2\pi m B)\,dm}{\int (n^2+m^2)^{-3/2}\,dm}
                 = \beta K_1(\beta), \qquad \beta = 2\pi n B,

    with :math:`K_1` the modified Bessel function of the second kind. :math:`\rho` falls from 1
    (:math:`n \to 0`: long waves lift both tracks alike) to 0.60 at :math:`nB = 0.16`, 0.11 at
    :math:`nB = 0.5` and :math:`< 10^{-2}` beyond :math:`nB = 1`. The magnitude-squared coherence
    (what :func:`scipy.signal.coherence` estimates) is :math:`\rho^2`.

    This model is chosen over the empirical fits to measured roads (Ammon's, Sayers') because it
    has no fitted parameter: it follows from isotropy and the class's own PSD exponent, so it
    is consistent with the ISO 8608 spectrum each track keeps. A measured road departs from
    isotropy where it has crossfall, ruts or lane edges.

    Parameters
    ----------
    n : array_like
        Spatial frequency [cycles/m], >= 0.
    track_width : float
        :math:`B` [m], the lateral distance between the tracks, > 0.

    Returns
    -------
    ndarray
        :math:`\rho(n)` in (0, 1] (dimensionless).

    References
    ----------
    Kamash and Robson [2]_; Bogsjö [3]_ (module docstring).

    Examples
    --------
    >>> round(float(isotropic_coherence(0.1, 1.6)), 4)    # beta = 1.005
    0.5997
    """
    if not (np.isfinite(track_width) and track_width > 0):
        raise ValueError(f"track_width = {track_width:g} m: expected a positive width")
    from scipy.special import k1e

    beta = 2 * np.pi * np.abs(np.asarray(n, float)) * track_width
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        rho = beta * k1e(beta) * np.exp(-beta)  # k1e(b) = exp(b) K_1(b): no overflow of K_1 near 0
    return np.where(beta > 0, rho, 1.0)


def iso8608(
    road_class: str,
    length: float,
    step: float = 0.05,
    seed: int | None = None,
    band: tuple[float, float] = (0.01, 10.0),
    *,
    tracks: int = 1,
    track_width: float = DEFAULT_TRACK_WIDTH,
) -> SampledRoad:
    r"""A random road profile of an ISO 8608 class (one track, or a left and a right track).

    The profile is a sum of harmonics of random phase (ISO 8608 Annex B) on the frequency grid
    of a discrete Fourier transform, :math:`n_k = k/(N\Delta x)`:

    .. math::
        h(x) = \sum_k \sqrt{2\,G_d(n_k)\,\Delta n}\,\cos(2\pi n_k x + \varphi_k),
        \qquad \Delta n = \frac{1}{N \Delta x},

    with :math:`\varphi_k` uniform on :math:`[0, 2\pi)` and only the :math:`n_k` inside
    ``band``; its one-sided PSD is :math:`G_d(n)` there and zero outside. The lowest frequency
    present is :math:`\max(\text{band}_0, 1/\text{length})`: a road shorter than 50 m has no
    content below 1/length > 0.02 cycles/m.

    Two tracks (``tracks=2``): the left track is the one-track road of the same seed; the right
    track shares, per spectral line, the part :math:`\rho_k` of the left line and adds an
    independent line of random phase :math:`\psi_k` (drawn after the left phases):

    .. math::
        c^R_k = a_k \left(\rho_k e^{i\varphi_k} + \sqrt{1-\rho_k^2}\,e^{i\psi_k}\right),
        \qquad \rho_k = \rho(n_k) \;(:func:`isotropic_coherence`),

    so that over the random phases :math:`E|c^R_k|^2 = a_k^2` (the right track keeps the class
    PSD) and :math:`E[c^L_k \overline{c^R_k}] = \rho_k a_k^2`: the cross-spectrum of an
    isotropic surface, :math:`G_{lr} = \rho\,G_d`, magnitude-squared coherence :math:`\rho^2`
    (a common and an independent part, as Liu et al. construct the two wheel paths: reference [4] of
    the module).

    Parameters
    ----------
    road_class : str
        ``"A"`` .. ``"H"``.
    length : float
        Length [m], > 0.
    step : float
        Sample spacing :math:`\Delta x` [m]; the highest frequency is
        :math:`\min(\text{band}_1, 1/(2\Delta x))`. Default 0.05 m (up to 10 cycles/m).
    seed : int, optional
        Seed of the ``numpy.random.Generator``; the same seed gives the same road.
    band : (float, float)
        Spatial frequencies [cycles/m] that carry the spectrum. Default 0.01 .. 10.
    tracks : int
        1 (default) or 2 (left, right).
    track_width : float
        Lateral distance [m] between the two tracks (``tracks=2``), > 0. Default
        :data:`DEFAULT_TRACK_WIDTH`.

    Returns
    -------
    SampledRoad
        Heights of shape ``(N,)`` (one track) or ``(2, N)`` (left, right).

    References
    ----------
    ISO 8608:2016, Table 3 and Annex B.

    Examples
    --------
    >>> road = iso8608("C", 200.0, seed=1)
    >>> road.length, len(road.distance)
    (200.0, 4001)
    >>> two = iso8608("C", 200.0, seed=1, tracks=2)
    >>> two.n_tracks, bool((two.elevation[0] == road.elevation).all())
    (2, True)
    """
    _class_value(road_class)
    if tracks not in (1, 2):
        raise ValueError(f"ISO 8608 road: tracks = {tracks}: expected 1 or 2 (left, right)")
    if tracks == 2 and not (np.isfinite(track_width) and track_width > 0):
        raise ValueError(f"ISO 8608 road: track_width = {track_width:g} m: expected a positive width")
    for key, v in (("length", length), ("step", step)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"ISO 8608 road: {key} = {v} m: expected a positive length")
    if step > length / 4:
        raise ValueError(f"ISO 8608 road: step = {step} m: expected at most a quarter of the length {length} m")
    lo, hi = band
    if not (0 < lo < hi):
        raise ValueError(f"ISO 8608 road: band = {band} cycles/m: expected 0 < low < high")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0):
        raise ValueError(f"ISO 8608 road: seed = {seed!r}: expected a non-negative whole number (or None)")
    _check_samples(length / step + 1, f"ISO 8608 road: length = {length:g} m at step = {step:g} m")
    n_samples = int(round(length / step)) + 1
    dn = 1.0 / (n_samples * step)
    k = np.arange(n_samples // 2 + 1)
    n = k * dn
    inside = (n >= lo) & (n <= hi) & (k > 0)
    if n_samples % 2 == 0:
        inside[-1] = False  # the Nyquist bin carries no phase
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2 * np.pi, size=n.size)
    amplitude = np.zeros(n.size)
    amplitude[inside] = np.sqrt(2 * iso8608_psd(road_class, n[inside]) * dn)
    # irfft: x_j = (1/N) sum_k c_k e^{2 pi i k j / N} (Hermitian), so c_k = N a_k e^{i phi_k} / 2
    spectrum = n_samples * amplitude * np.exp(1j * phase) / 2
    h = np.fft.irfft(spectrum, n=n_samples)
    x = np.arange(n_samples) * step
    label = f"ISO 8608 class {str(road_class).strip().upper()}" + ("" if seed is None else f", seed {seed}")
    if tracks == 1:
        return SampledRoad(x, h, name=label)
    own = rng.uniform(0.0, 2 * np.pi, size=n.size)  # after the left phases: the left track is the 1-track road
    rho = isotropic_coherence(n, track_width)
    right = np.fft.irfft(spectrum * (rho + np.sqrt(1 - rho**2) * np.exp(1j * (own - phase))), n=n_samples)
    return SampledRoad(
        x,
        np.vstack((h, right)),
        name=f"{label}, two tracks {track_width:g} m apart (isotropic)",
        track_width=float(track_width),
    )


def sine(wavelength: float, amplitude: float, length: float) -> SineRoad:
    r"""A sine road :math:`h(x) = a \sin(2\pi x/\lambda)` (lengths [m]).

    Parameters
    ----------
    wavelength, amplitude, length : float
        :math:`\lambda`, :math:`a` and the road's length [m], each > 0 (:class:`SineRoad`).

    Returns
    -------
    SineRoad
        The road profile (heights [m] over distance [m]).

    Examples
    --------
    >>> road = sine(wavelength=2.0, amplitude=0.001, length=100.0)
    >>> road.excitation(20.0).frequency   # v / lambda [Hz]
    10.0
    """
    return SineRoad(float(wavelength), float(amplitude), float(length))


def bump(
    length: float, height: float, *, start: float = 5.0, run_out: float = 20.0, step: float | None = None
) -> SampledRoad:
    r"""A single :math:`1-\cos` obstacle on a flat road.

    .. math::
        h(x) = \frac{H}{2}\left(1 - \cos\frac{2\pi (x - x_0)}{\ell}\right)
        \quad (x_0 \le x \le x_0 + \ell), \qquad 0 \text{ elsewhere.}

    Parameters
    ----------
    length : float
        :math:`\ell` [m], the length of the obstacle, > 0.
    height : float
        :math:`H` [m], its height (negative: a pothole), nonzero.
    start : float
        :math:`x_0` [m], flat road before it (>= 0).
    run_out : float
        Flat road after it [m] (>= 0), for the car to settle.
    step : float, optional
        Sample spacing [m]; default :math:`\ell/40`. The cubic spline through the samples
        (what the car is driven by) differs from the closed form by < 5e-4 H: it rings
        slightly where the curvature of :math:`1-\cos` jumps, at the ends of the obstacle.

    Returns
    -------
    SampledRoad

    Examples
    --------
    >>> road = bump(0.5, 0.02, start=1.0, run_out=1.0)
    >>> round(float(road.height(1.25)), 6), road.length
    (0.02, 2.5)
    """
    for key, v in (("length", length), ("start", start + 1.0), ("run_out", run_out + 1.0)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(
                f"bump: {key} = {v if key == 'length' else v - 1.0} m: expected a "
                f"{'positive' if key == 'length' else 'non-negative'} length"
            )
    if not (np.isfinite(height) and height != 0):
        raise ValueError(f"bump: height = {height} m: expected a nonzero height")
    step = length / 40 if step is None else float(step)
    if not (np.isfinite(step) and 0 < step <= length / 4):
        raise ValueError(f"bump: step = {step} m: expected a positive step of at most length/4")
    _check_samples(
        (start + length + run_out) / step + 1,
        f"bump: start + length + run_out = {start + length + run_out:g} m at step = {step:g} m",
    )
    before = np.arange(0.0, start, step) if start > 0 else np.zeros(0)
    over = start + np.linspace(0.0, length, int(np.ceil(length / step)) + 1)
    n_after = int(np.ceil(run_out / step))
    after = start + length + np.linspace(0.0, run_out, n_after + 1)[1:] if n_after else np.zeros(0)
    x = np.concatenate((before[before < start], over, after))
    h = np.where(
        (x >= start) & (x <= start + length), 0.5 * height * (1 - np.cos(2 * np.pi * (x - start) / length)), 0.0
    )
    return SampledRoad(x, h, name=f"1-cos bump {length:g} m x {height * 1e3:g} mm")


def read_road(path: str | os.PathLike[str]) -> SampledRoad:
    """Read a measured road profile: CSV ``distance_m, height_mm`` (one track) or ``distance_m, left_mm, right_mm``.

    A file with a ``left_mm`` or a ``right_mm`` column is a road of two tracks (both needed; not
    together with ``height_mm``); the track width is not in the file (``track_width`` None).
    ``#`` comment lines and extra columns are allowed; distances strictly increasing (they
    are shifted to start at 0); at least 4 rows; no gap longer than :data:`MAX_GAP_STEPS`
    median steps.

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file.

    Returns
    -------
    SampledRoad
        The profile: distance [m] and height [m] per track, interpolated between the samples.

    Raises
    ------
    airspring.io.records.RecordError
        A ValueError naming the file: not a text file, missing columns, a NaN or non-numeric
        value (with its row), a distance that does not increase.

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "road.csv")
    >>> write_road(sine(2.0, 0.001, 4.0), p)
    >>> read_road(p).length
    4.0
    """
    from ..io.records import RecordError, _read_table

    path = Path(path)
    try:
        head = path.read_bytes()[:65536]
    except OSError as exc:
        raise RecordError(f"{path}: cannot be read ({exc.strerror or exc})") from exc
    try:
        if b"\x00" in head:
            raise UnicodeDecodeError("utf-8", head, 0, 1, "NUL byte")
        import codecs

        codecs.getincrementaldecoder("utf-8")().decode(head, final=len(head) < 65536)
    except UnicodeDecodeError:
        raise RecordError(
            f"{path}: not a text CSV file (binary content); expected the columns {', '.join(ROAD_COLUMNS)}"
        ) from None
    columns = _road_columns(path, head)
    cols, _ = _read_table(path, columns, min_rows=4)
    x = cols["distance_m"]
    bad = np.flatnonzero(np.diff(x) <= 0)
    if bad.size:
        r = int(bad[0]) + 2
        raise RecordError(
            f"{path}: distance_m not strictly increasing at row {r} ({x[r - 2]:.9g} m, then {x[r - 1]:.9g} m)"
        )
    _check_gaps(path, x)
    heights = np.vstack([cols[c] for c in columns[1:]]) * 1e-3
    return SampledRoad(x, heights, name=path.name)


def _road_columns(path, head: bytes) -> tuple:
    """:data:`ROAD_COLUMNS` or :data:`TRACK_COLUMNS`, by the header line of the file (its first 64 KiB)."""
    import csv

    from ..io.records import RecordError

    names = []
    for line in head.decode("utf-8-sig", errors="ignore").splitlines():
        if line.strip() and not line.strip().startswith("#"):
            names = [f.strip() for f in next(csv.reader([line.strip()]))]
            break
    two = [c for c in TRACK_COLUMNS[1:] if c in names]
    if two and ROAD_COLUMNS[1] in names:
        raise RecordError(
            f"{path}: both {ROAD_COLUMNS[1]} and {', '.join(two)}: expected the columns "
            f"{', '.join(ROAD_COLUMNS)} (one track) or {', '.join(TRACK_COLUMNS)} (two tracks)"
        )
    return TRACK_COLUMNS if two else ROAD_COLUMNS


def _check_gaps(path, x) -> None:
    """Refuse a step of ``distance_m`` longer than :data:`MAX_GAP_STEPS` median steps (a RecordError)."""
    from ..io.records import RecordError

    steps = np.diff(x)
    median = float(np.median(steps))
    k = int(np.argmax(steps))
    if steps[k] > MAX_GAP_STEPS * median:
        raise RecordError(
            f"{path}: a gap of {steps[k]:.6g} m between distance_m = {x[k]:.9g} m and "
            f"{x[k + 1]:.9g} m (rows {k + 1} and {k + 2}), {steps[k] / median:.3g} times the median "
            f"step of {median:.6g} m; expected no step longer than {MAX_GAP_STEPS:g} median steps: the "
            "spline would bridge the gap with a road no sample supports (resample the profile, or "
            "split it where data are missing)"
        )


def write_road(road: Road, path: str | os.PathLike[str], header: str | None = None) -> None:
    """Write ``road`` as CSV ``distance_m, height_mm``, or ``distance_m, left_mm, right_mm`` for two tracks.

    ``header``: ``#`` comment lines first (default: the road's name).

    Parameters
    ----------
    road : Road
        Any road profile (sampled at its own step).
    path : str or os.PathLike
        The CSV file written.
    header : str, optional
        Comment text (one ``#`` line per line; default the road's name).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import airspring as asp
    >>> p = Path(tempfile.mkdtemp()) / "bump.csv"
    >>> road = asp.bump(0.5, 0.02, start=1.0, run_out=1.0)             # 20 mm high, 0.5 m long [m]
    >>> asp.write_road(road, p)
    >>> Path(p).read_text().splitlines()[1]                               # the header, then the columns
    'distance_m,height_mm'
    >>> back = asp.read_road(p)
    >>> back.length, round(float(back.height(1.25)), 6)                   # [m], the crest [m]
    (2.5, 0.02)
    """
    frame = road.to_pandas()
    text = "".join(f"# {line}\n" for line in (header or getattr(road, "name", "") or "").splitlines())
    text += frame.to_csv(index=False, float_format="%.9g", lineterminator="\n")
    Path(path).write_text(text, encoding="utf-8")


def require_road(road, name: str = "road"):
    """``road`` if it has ``excitation(speed)`` and ``length``; else a TypeError naming ``name``."""
    if not (callable(getattr(road, "excitation", None)) and hasattr(road, "length")):
        hint = (
            "read a road file with airspring.read_road(path)"
            if isinstance(road, (str, bytes)) or hasattr(road, "__fspath__")
            else "the roads of airspring.vehicle.road: iso8608, sine, bump, read_road"
        )
        raise TypeError(
            f"{name} = {shown(road)}: expected a road (an object with .excitation(speed) and .length), "
            f"got {type(road).__name__} ({hint})"
        )
    return road


def repeated(road: Road, length: float) -> SampledRoad:
    """``road`` driven for ``length`` [m]: the profile, then the profile backwards, and so on (so the height stays
    continuous at every turn), cut at ``length``; its samples as the road's (:meth:`Road.samples`).

    Parameters
    ----------
    road : Road
    length : float
        [m], > 0.

    Returns
    -------
    SampledRoad

    Examples
    --------
    >>> r = repeated(sine(wavelength=2.0, amplitude=0.01, length=3.0), 10.0)
    >>> r.length, round(float(r.height(3.5)), 6) == round(float(r.height(2.5)), 6)       # mirrored at 3 m
    (10.0, True)
    """
    require_road(road)
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"length = {length!r} m: expected a positive length")
    x, h = road.samples()
    h = np.atleast_2d(h)
    span = float(x[-1] - x[0])
    turns = int(np.ceil(length / span))
    xs, hs = [x - x[0]], [h]
    for k in range(1, turns):
        xs.append(k * span + (x[1:] - x[0]))
        hs.append((h[:, ::-1] if k % 2 else h)[:, 1:])
    dist, elev = np.concatenate(xs), np.concatenate(hs, axis=1)
    keep = dist <= length + 1e-12 * length
    dist, elev = dist[keep], elev[:, keep]
    if dist[-1] < length:  # close exactly at the length asked for
        dist = np.append(dist, length)
        elev = np.concatenate(
            [elev, [[float(np.interp(length, np.concatenate(xs), row))] for row in np.concatenate(hs, axis=1)]], axis=1
        )
    name = f"{getattr(road, 'name', 'road')}, repeated to {length:g} m"
    if len(elev) == 1:
        return SampledRoad(dist, elev[0], name=name)
    return SampledRoad(dist, elev, name=name, track_width=road.track_width)
