r"""Characteristics of one force-displacement loop (paper eq. (18), Figure 5; docs/model.md, section 7).

Works on uniformly sampled periods, simulated or measured. Conventions: ``z`` compression
[m] (``z > 0`` shortens the spring), ``F`` force [N] (positive pushes back).

* dynamic stiffness :math:`c_{dyn} = (F_{max} - F_{min}) / (2\hat z)` (18);
* dissipated energy per cycle :math:`W_d = \oint F\,dz` (positive for a damper);
* loss angle :math:`\delta`: phase by which the first harmonic of F leads that of z, so
  that :math:`W_d = \pi \hat z \hat F_1 \sin\delta` (exact for a harmonic ``z``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LoopCharacteristics", "first_harmonic", "loop_characteristics"]


@dataclass(frozen=True)
class LoopCharacteristics:
    """c_dyn [N/m], W_d [J], loss angle [rad], first-harmonic amplitudes of z [m] and F [N], mean force [N]."""

    cdyn: float
    wd: float
    loss_angle: float
    z_amplitude: float
    f_amplitude: float
    f_mean: float
    f_max: float
    f_min: float


def first_harmonic(x: np.ndarray) -> complex:
    r"""Complex first Fourier coefficient :math:`\hat x_1 = \frac{2}{N}\sum_k x_k e^{-2\pi i k/N}` of one uniformly
    sampled period."""
    n = len(x)
    k = np.arange(n)
    return complex(2.0 / n * np.sum(x * np.exp(-2j * np.pi * k / n)))


def _peak(values: np.ndarray, largest: bool) -> float:
    """Extreme of a periodic sampled signal, refined by a parabola through the extreme sample and its neighbours.

    Refined only at a strict local extreme whose parabola vertex lies within half a sample of
    it: a flat top (a slipping friction element) or a noisy neighbourhood keeps the sample value.
    """
    v = values if largest else -values
    k = int(np.argmax(v))
    n = len(v)
    a, b, c = v[(k - 1) % n], v[k], v[(k + 1) % n]
    den = a - 2 * b + c
    peak = b
    if a < b and c < b and den < 0:
        shift = 0.5 * (a - c) / den
        if abs(shift) <= 0.5:
            peak = b - 0.125 * (a - c) ** 2 / den
    return float(peak if largest else -peak)


def loop_characteristics(
    z: np.ndarray, force: np.ndarray, zdot_times_period: np.ndarray | None = None, amplitude: float | None = None
) -> LoopCharacteristics:
    r"""Characteristics of one period sampled uniformly (``N`` samples, the last sample one step before the period
    ends).

    Parameters
    ----------
    z : ndarray
        Compression [m] at :math:`t_k = kT/N`.
    force : ndarray
        Force [N] at the same instants.
    zdot_times_period : ndarray, optional
        :math:`T\,\dot z(t_k)` [m] where the velocity is known exactly (simulation). Then
        :math:`W_d = \int_0^T F \dot z\,dt` by the periodic trapezoid rule, spectrally accurate for a
        smooth loop. Without it (a measured loop) the closed trapezoid :math:`\oint F\,dz` is used.
    amplitude : float, optional
        The excitation amplitude :math:`\hat z` [m] for eq. (18); default: half the sampled z range
        (peaks refined by a parabola).
    """
    z = np.asarray(z, float)
    force = np.asarray(force, float)
    if z.shape != force.shape or z.ndim != 1 or len(z) < 8:
        raise ValueError(f"a loop needs matching 1-D arrays of at least 8 samples; got {z.shape} and {force.shape}")
    fmax, fmin = _peak(force, True), _peak(force, False)
    if amplitude is None:
        amplitude = 0.5 * (_peak(z, True) - _peak(z, False))
    if zdot_times_period is not None:
        wd = float(np.mean(force * np.asarray(zdot_times_period, float)))
    else:
        zc = np.append(z, z[0])
        fc = np.append(force, force[0])
        wd = float(np.sum(0.5 * (fc[1:] + fc[:-1]) * np.diff(zc)))
    z1 = first_harmonic(z)
    f1 = first_harmonic(force)
    delta = float(np.angle(f1 / z1)) if abs(z1) > 0 else float("nan")
    return LoopCharacteristics(
        cdyn=(fmax - fmin) / (2.0 * amplitude) if amplitude > 0 else float("nan"),
        wd=wd,
        loss_angle=delta,
        z_amplitude=abs(z1),
        f_amplitude=abs(f1),
        f_mean=float(np.mean(force)),
        f_max=fmax,
        f_min=fmin,
    )
