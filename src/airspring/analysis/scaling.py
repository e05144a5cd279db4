r"""Dimensional-analysis laws of the paper (eqs. (19)-(23); docs/model.md, section 10).

The paper states the laws as proportionalities (the formulas were lost in the text extraction);
here each one gets its constant from the two-chamber linear theory of :mod:`.linear`, so the
laws are estimates that can be checked against the simulation, not only trends.

**Displacement volume.** Closing the valve and compressing by :math:`\hat z` leaves chamber
:math:`i` with the excess volume :math:`\hat z(A_i - A V_i/V)` over the common compression
:math:`\hat z A/V`; equalization has to pass half the sum of their magnitudes through the valves,

.. math:: \Delta V = \frac{\hat z}{2}\sum_i \left|A_i - \frac{A V_i}{V}\right|
          \;\overset{n=2}{=}\; \hat z\,\frac{|A_1 V_2 - A_2 V_1|}{V}.

With the reduced volume :math:`V' = V_1 V_2/V` the two-chamber Zener value of docs/model.md (section 10),
:math:`\frac{\pi}{2}\kappa p_0\hat z^2 (A_{T1}V_2 - A_{T2}V_1)(A_1V_2 - A_2V_1)/(V_1V_2V)`, is exactly

.. math:: W_{d,max} = \frac{\pi}{2}\,\kappa\,p_0\,\frac{\Delta V\,\Delta V_T}{V'} \quad (20),

:math:`\Delta V_T` the same with bearing areas (:math:`=\Delta V` when :math:`A_{T,i} = A_i`): the
paper's :math:`W_{d,max} \propto p_0 \Delta V^2/V`. For equal volumes :math:`V_1 = V_2` and
:math:`A_1 A_2 < 0` the paper's reading of (21), :math:`\Delta V = \hat z\sum_i|A_i|`, gives the
same value with :math:`V` in place of :math:`V'` (``kind="sum"``).

**Tuning frequency.** At :math:`\omega\tau = 1` the Zener model has the pressure-difference
amplitude :math:`\hat{\Delta p} = \kappa p_0 \Delta V/(\sqrt 2 V')`. A valve law
:math:`\dot m = k\,\mathrm{sgn}(\Delta p)|\Delta p|^n` has the describing-function conductance
:math:`G = N_n k \hat{\Delta p}^{n-1}` (:func:`describing_function_gain`) and
:math:`f_0 = \kappa R T_0 G/(2\pi V')`:

* turbulent orifice, :math:`k = \alpha A_b\sqrt{2\rho_0}`, :math:`n = 1/2`:
  :math:`f_0 = \frac{2^{3/4} N_{1/2}}{2\pi}\,\frac{\alpha A_b a_0}{\sqrt{\Delta V\,V'}}` (22),
  :math:`a_0 = \sqrt{\kappa R T_0}`, constant 0.2979;
* pressure-limiting valve opening from zero, :math:`A_b = s|\Delta p|`, :math:`n = 3/2`:
  :math:`f_0 = \frac{2^{1/4} N_{3/2}}{2\pi}\,\kappa\,\alpha\, s\, p_0\, a_0\sqrt{\Delta V/V'^3}` (23),
  constant 0.1732.

Both keep :math:`W_{d,max}` at the Zener value, since :math:`\omega\tau` rises monotonically with
:math:`\omega` along the describing-function fixed point. Assumptions (also of
:func:`airspring.analysis.linear.equivalent_conductances`): sinusoidal :math:`\Delta p`,
:math:`\hat{\Delta p} \ll p_0` (incompressible orifice law), well above the laminar range
:math:`\hat{\Delta p} \gg 2(1-\pi_{lam})p_0`, adiabatic chambers, condition (19) of small amplitudes.
:func:`equivalent_tuning_frequency` evaluates the same fixed point with the full valve law.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 10.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy import special

from ..physics.valves import KERNEL_LAWS, ORIFICE, PRESSURE_LIMITING
from .linear import _two_chamber, c0, c_inf, equivalent_tuning_frequency  # the last: named here too, with the laws

if TYPE_CHECKING:
    from ..model import LFD

__all__ = [
    "describing_function_gain",
    "displacement_volume",
    "reduced_volume",
    "wd_max_law",
    "equivalent_tuning_frequency",
    "tuning_frequency_law",
    "tuning_frequency_pressure_limiting",
    "ORIFICE_LAW_CONSTANT",
    "PRESSURE_LIMITING_LAW_CONSTANT",
    "fit_power_law",
]


def describing_function_gain(exponent: float) -> float:
    r"""First-harmonic gain of :math:`y = \mathrm{sgn}(x)|x|^n` for :math:`x = \hat x\sin\theta`.

    .. math:: \hat y_1 = N_n\,\hat x^n, \qquad
              N_n = \frac{2}{\pi}\int_0^\pi \sin^{n+1}\theta\,d\theta
                  = \frac{2}{\sqrt\pi}\frac{\Gamma(n/2 + 1)}{\Gamma(n/2 + 3/2)}

    :math:`N_{1/2} = 1.1128` (turbulent orifice), :math:`N_{3/2} = 0.9153`
    (pressure-limiting valve), :math:`N_1 = 1` [-].
    """
    return float(
        2.0 / math.sqrt(math.pi) * math.exp(special.gammaln(exponent / 2 + 1) - special.gammaln(exponent / 2 + 1.5))
    )


#: :math:`2^{3/4} N_{1/2}/(2\pi)` [-], constant of the orifice law (22).
ORIFICE_LAW_CONSTANT = 2**0.75 * describing_function_gain(0.5) / (2 * math.pi)
#: :math:`2^{1/4} N_{3/2}/(2\pi)` [-], constant of the pressure-limiting law (23).
PRESSURE_LIMITING_LAW_CONSTANT = 2**0.25 * describing_function_gain(1.5) / (2 * math.pi)


def _geometry(model):
    v = np.array([c.volume for c in model.chambers])
    a = np.array([float(c.displacement_area(0.0)) for c in model.chambers])
    at = np.array([float(c.bearing_area(0.0)) for c in model.chambers])
    return v, a, at


def displacement_volume(model: LFD, amplitude: float, kind: str = "valve", bearing: bool = False) -> float:
    r"""Displacement volume :math:`\Delta V` [m^3] swept by the amplitude (eq. (21)).

    Parameters
    ----------
    model : LFD
    amplitude : float
        :math:`\hat z` [m].
    kind : {"valve", "sum"}
        ``"valve"``: the volume equalization passes through the valves,
        :math:`\frac{\hat z}{2}\sum_i|A_i - A V_i/V|` (module docstring; two chambers:
        :math:`\hat z|A_1V_2 - A_2V_1|/V`), the one that makes (20) exact with :math:`V'`.
        ``"sum"``: :math:`\hat z\sum_i|A_i|`, the literal reading of (21).
    bearing : bool
        Use the bearing areas :math:`A_{T,i}` (:math:`\Delta V_T`).

    Returns
    -------
    float
        :math:`\Delta V` [m^3].

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> round(asp.displacement_volume(model, 1e-3) * 1e6, 6)               # a |A_1 V_2 - A_2 V_1| / V [cm^3]
    16.0
    >>> round(asp.displacement_volume(model, 1e-3, kind="sum") * 1e6, 6)   # a (|A_1| + |A_2|) [cm^3]
    32.0
    """
    v, a, at = _geometry(model)
    a = at if bearing else a
    if kind == "sum":
        return float(amplitude * np.sum(np.abs(a)))
    if kind != "valve":
        raise ValueError(f"kind = {kind!r}: expected 'valve' or 'sum'")
    return float(0.5 * amplitude * np.sum(np.abs(a - a.sum() * v / v.sum())))


def reduced_volume(model) -> float:
    r"""Reduced volume :math:`V' = V_1 V_2/(V_1 + V_2)` [m^3] of a two-chamber model."""
    _two_chamber(model)
    v1, v2 = (c.volume for c in model.chambers)
    return v1 * v2 / (v1 + v2)


def wd_max_law(model: LFD, amplitude: float) -> float:
    r"""Largest dissipated energy per cycle [J], eq. (20), at the tuning frequency.

    Two chambers: :math:`W_{d,max} = \frac{\pi}{2}\kappa p_0 \Delta V\Delta V_T/V'`, equal to the
    Zener value :math:`\frac{\pi}{2}(c_\infty - c_0)\hat z^2` (eq. (6)), independent of the valve
    area and kind (module docstring); the signed :math:`\Delta V`'s (both positive for a piston LFD).
    Other chamber counts: :math:`\frac{\pi}{2}(c_\infty - c_0)\hat z^2`, an upper bound of the
    network's :math:`\pi\hat z^2\max\mathrm{Im}K` when :math:`A_{T,i} = A_i` (a sum of relaxations).

    Parameters
    ----------
    model : LFD
        Any number of chambers (two: eq. (20); others: the Zener bound).
    amplitude : float
        Compression amplitude :math:`\hat z` [m].

    Returns
    -------
    float
        :math:`W_{d,max}` [J] of eq. (20).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> w1, w2 = asp.wd_max_law(model, 1e-3), asp.wd_max_law(model, 2e-3)    # [J]
    >>> round(w1, 4), round(w2 / w1, 9)                     # W_d,max ~ Delta V^2: twice the amplitude, four times
    (0.6756, 4.0)
    >>> round(asp.tuning_point(model, 1e-3).wd / w1, 2)     # the computed largest W_d against the law
    0.98
    """
    if model.n_chambers != 2:
        return float(0.5 * np.pi * (c_inf(model) - c0(model)) * amplitude**2)
    (v1, v2), (a1, a2), (t1, t2) = _geometry(model)
    dv, dvt = amplitude * (a1 * v2 - a2 * v1) / (v1 + v2), amplitude * (t1 * v2 - t2 * v1) / (v1 + v2)
    return float(0.5 * np.pi * model.gas.kappa * model.initial_pressure * dv * dvt / reduced_volume(model))


def _law_parameters(model, code):
    """Rest parameter vectors of the model's valves, which must all map onto the kernel law ``code``."""
    _two_chamber(model)
    if not all(v.code == code for v in model.valves):
        raise ValueError(
            f"model {model.name!r}: this law is for valves of the {KERNEL_LAWS[code]} law; valves are "
            f"{[f'{v.kind} ({KERNEL_LAWS[v.code]} law)' for v in model.valves]}"
        )
    return [v.rest_parameters() for v in model.valves]


def _sound_speed(model):
    return model.gas.speed_of_sound(model.initial_temperature)


def tuning_frequency_law(model: LFD, amplitude: float) -> float:
    r"""Tuning frequency [Hz] of the turbulent orifice, eq. (22), with its derived constant.

    .. math:: f_0 = C_{22}\,\frac{\alpha A_b a_0}{\sqrt{\Delta V\,V'}}, \qquad
              C_{22} = \frac{2^{3/4} N_{1/2}}{2\pi} = 0.2979

    :math:`f_0 \propto \alpha A_b a_0 \hat z^{-1/2}`: small excitations move the damping to higher
    frequencies. :math:`\Delta V` from :func:`displacement_volume` (``kind="valve"``), :math:`V'` from
    :func:`reduced_volume`; orifices in parallel add :math:`\alpha A_b` (a continuously variable valve
    at its area at t = 0). An estimate under the module's assumptions, not only a proportionality;
    the laminar branch carries less flow than the square-root law, so the describing-function
    :math:`f_0` (:func:`equivalent_tuning_frequency`) lies below the law once
    :math:`\hat{\Delta p}` nears the laminar range and levels off at the laminar :math:`f_0` of
    :func:`~airspring.analysis.linear.zener` as :math:`\hat z \to 0`, where the law diverges.

    Parameters
    ----------
    model : LFD
        A two-chamber model with orifice valves.
    amplitude : float
        Compression amplitude :math:`\hat z` [m].

    Returns
    -------
    float
        :math:`f_0` [Hz] of eq. (22).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> f1, f2 = asp.tuning_frequency_law(model, 1e-3), asp.tuning_frequency_law(model, 2e-3)   # [Hz]
    >>> round(f1, 3), round(f2 / f1, 9)                     # f0 ~ 1/sqrt(Delta V): twice the amplitude, 1/sqrt(2)
    (3.733, 0.707106781)
    """
    alpha_area = sum(p[1] * p[0] for p in _law_parameters(model, ORIFICE))  # alpha A_b
    dv = displacement_volume(model, amplitude)
    return float(ORIFICE_LAW_CONSTANT * alpha_area * _sound_speed(model) / math.sqrt(dv * reduced_volume(model)))


def tuning_frequency_pressure_limiting(model, amplitude: float) -> float:
    r"""Tuning frequency [Hz] of the pressure-limiting valve, eq. (23), with its derived constant.

    .. math:: f_0 = C_{23}\,\kappa\,\alpha\,s\,p_0\,a_0\sqrt{\frac{\Delta V}{V'^3}}, \qquad
              C_{23} = \frac{2^{1/4} N_{3/2}}{2\pi} = 0.1732

    :math:`f_0 \propto s p_0 a_0` as the paper states, and :math:`\propto \hat z^{+1/2}`. Valid for
    the ideal valve :math:`A_b = s|\Delta p|` (:math:`\Delta p_{open} = 0`, no leak, far from
    :math:`A_{max}`; these are ignored here, :func:`equivalent_tuning_frequency` includes them);
    valves in parallel add :math:`\alpha s`.
    """
    alpha_s = sum(p[1] * p[5] for p in _law_parameters(model, PRESSURE_LIMITING))  # alpha s
    dv, vr = displacement_volume(model, amplitude), reduced_volume(model)
    return float(
        PRESSURE_LIMITING_LAW_CONSTANT
        * model.gas.kappa
        * alpha_s
        * model.initial_pressure
        * _sound_speed(model)
        * math.sqrt(dv / vr**3)
    )


def fit_power_law(x, y) -> tuple[float, float]:
    r"""Least-squares fit of :math:`y = c\,x^n` in log-log: returns ``(n, c)``.

    Parameters
    ----------
    x, y : array_like
        Positive samples (at least two distinct ``x``).
    """
    x, y = np.asarray(x, float).ravel(), np.asarray(y, float).ravel()
    if x.shape != y.shape or x.size < 2 or np.any(x <= 0) or np.any(y <= 0):
        raise ValueError("fit_power_law: expected two arrays of equal length >= 2 with positive values")
    n, logc = np.polyfit(np.log(x), np.log(y), 1)
    return float(n), float(np.exp(logc))
