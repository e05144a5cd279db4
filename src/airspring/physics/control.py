r"""Semi-active control of a valve: a controller drives an orifice valve's area from measured velocities.

A controller (a frozen dataclass subclass of :class:`Controller`, registered in :data:`CONTROL_KINDS` with
:func:`register_control_kind`) drives the area :math:`A` [m^2] of one orifice valve of an LFD through a
first-order actuator lag,

.. math:: \dot A = (A_{cmd} - A)/\tau, \qquad A_{cmd} = \begin{cases} A_{on} & s > 0 \\ A_{off} & s \le 0 \end{cases}

switched by a signal :math:`s` of the body and wheel velocities :math:`v_b`, :math:`v_w` [m/s] (upward
positive) that the mechanics measures. Compiled code cannot dispatch on a class registered from outside,
so a kind maps itself onto the one signal the kernels know, a quadratic form

.. math:: s = w_{bb} v_b^2 + w_{bw} v_b v_w + w_{ww} v_w^2

(:meth:`Controller.weights`): on/off skyhook :math:`s = v_b (v_b - v_w)` (on while the body moves
away from the relative motion's damping force: Karnopp's switching law), on/off groundhook
:math:`s = -v_w (v_b - v_w)` (on while :math:`v_w (v_b - v_w) < 0`), and the hybrid
:math:`s = \alpha s_{sky} + (1 - \alpha) s_{ground}`. A kind may add a band-pass of the stroke rate
:math:`\dot z` (:meth:`Controller.filter`, :class:`BandPass`): the frequency-selective kind's signal is
:math:`s = 2e - A_{th}^2`, with :math:`e` the mean square of the band-passed stroke rate through a lag
(its states are the strut's). Between two sign changes of :math:`s` the area
relaxes exactly as :math:`A(t) = A_{cmd} + (A_0 - A_{cmd}) e^{-t/\tau}`; the integrator lands its steps
on the sign changes (the controller's switching functions).

References
----------
.. [1] D. Karnopp, M. J. Crosby, R. A. Harwood, "Vibration control using semi-active force generators",
   J. Eng. Ind. 96 (1974), pp. 619-626.
.. [2] M. Valasek et al., "Extended ground-hook -- new concept of semi-active control of truck's
   suspension", Vehicle System Dynamics 27 (1997), pp. 289-303.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

from .kinds import add_kind, check_kind

__all__ = [
    "Controller",
    "Skyhook",
    "Groundhook",
    "Hybrid",
    "FrequencySelective",
    "BandPass",
    "band_pass",
    "CONTROL_KINDS",
    "register_control_kind",
    "unregister_control_kind",
    "switching_signal",
]


def _positive(key: str, value) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"control {key} = {value}: expected a positive finite value (SI)")
    return value


@dataclass(frozen=True)
class Controller(ABC):
    """Base of the controller kinds: drives the area of valve ``valve`` (its index in the LFD).

    Parameters
    ----------
    valve : int
        Index of the orifice valve it drives (0-based, in the LFD's valve order).
    on_area : float
        :math:`A_{on}` [m^2], the command while the signal is positive.
    off_area : float
        :math:`A_{off}` [m^2], the command otherwise (and the area at static equilibrium).
    time_constant : float
        :math:`\\tau` [s] of the actuator's first-order lag.

    Examples
    --------
    >>> import airspring as asp
    >>> sky = asp.Skyhook(valve=0, on_area=8e-6, off_area=1e-6)
    >>> isinstance(sky, asp.Controller), sky.command(0.2, -0.1), sky.command(0.2, 0.3)   # m^2 at v_b, v_w [m/s]
    (True, 8e-06, 1e-06)
    """

    valve: int = 0
    on_area: float = 0.0
    off_area: float = 0.0
    time_constant: float = 0.01
    kind: ClassVar[str] = ""
    units: ClassVar[dict] = {"valve": "", "on_area": "m^2", "off_area": "m^2", "time_constant": "s"}
    optional: ClassVar[tuple] = ()

    def __post_init__(self):
        if isinstance(self.valve, bool) or not isinstance(self.valve, int) or self.valve < 0:
            raise ValueError(
                f"control valve = {self.valve!r}: expected the index of an orifice valve (an integer >= 0)"
            )
        for key in ("on_area", "off_area", "time_constant"):
            object.__setattr__(self, key, _positive(key, getattr(self, key)))

    @abstractmethod
    def weights(self) -> tuple:
        """:math:`(w_{bb}, w_{bw}, w_{ww})` of the switching signal (module docstring)."""

    def filter(self) -> BandPass | None:
        """The band-pass of the stroke rate whose envelope the signal adds (:class:`FrequencySelective`); None
        for a kind whose signal is the quadratic form of the velocities alone."""
        return None

    def command(self, v_body: float, v_wheel: float) -> float:
        """The commanded area [m^2] at the body and wheel velocities.

        Parameters
        ----------
        v_body, v_wheel : float
            [m/s], upward positive.
        """
        return self.on_area if switching_signal(self.weights(), v_body, v_wheel) > 0.0 else self.off_area


def switching_signal(weights, v_body: float, v_wheel: float) -> float:
    r""":math:`s = w_{bb} v_b^2 + w_{bw} v_b v_w + w_{ww} v_w^2` [m^2/s^2].

    Parameters
    ----------
    weights : tuple of float
        :math:`(w_{bb}, w_{bw}, w_{ww})` [-].
    v_body, v_wheel : float
        [m/s], upward positive.
    """
    wbb, wbw, www = weights
    return wbb * v_body * v_body + wbw * v_body * v_wheel + www * v_wheel * v_wheel


@dataclass(frozen=True)
class Skyhook(Controller):
    r"""On/off skyhook: on while :math:`v_b (v_b - v_w) > 0`.

    Examples
    --------
    >>> import airspring as asp
    >>> sky = asp.Skyhook(on_area=8e-6, off_area=1e-6)
    >>> sky.weights()                                      # s = v_b^2 - v_b v_w = v_b (v_b - v_w)
    (1.0, -1.0, 0.0)
    >>> sky.command(0.2, 0.1), sky.command(0.2, 0.3)      # v_b (v_b - v_w) > 0: on, < 0: off [m^2]
    (8e-06, 1e-06)
    """

    kind: ClassVar[str] = "skyhook"

    def weights(self):
        return (1.0, -1.0, 0.0)


@dataclass(frozen=True)
class Groundhook(Controller):
    r"""On/off groundhook: on while :math:`v_w (v_b - v_w) < 0`.

    Examples
    --------
    >>> import airspring as asp
    >>> gh = asp.Groundhook(on_area=8e-6, off_area=1e-6)
    >>> gh.weights()                                       # s = -v_b v_w + v_w^2 = -v_w (v_b - v_w)
    (0.0, -1.0, 1.0)
    >>> gh.command(0.0, 0.3), gh.command(0.5, 0.3)        # [m^2] at v_b, v_w [m/s]
    (8e-06, 1e-06)
    """

    kind: ClassVar[str] = "groundhook"

    def weights(self):
        return (0.0, -1.0, 1.0)


@dataclass(frozen=True)
class Hybrid(Controller):
    r"""Hybrid: on while :math:`\alpha\,v_b (v_b - v_w) - (1 - \alpha)\,v_w (v_b - v_w) > 0`.

    Parameters
    ----------
    weight : float
        :math:`\alpha` in [0, 1]: 1 is the skyhook, 0 the groundhook (default 0.5).

    Examples
    --------
    >>> import airspring as asp
    >>> hy = asp.Hybrid(on_area=8e-6, off_area=1e-6, weight=1.0)   # alpha = 1: the skyhook
    >>> hy.weights() == asp.Skyhook(on_area=8e-6, off_area=1e-6).weights()
    True
    >>> gh = asp.Hybrid(on_area=8e-6, off_area=1e-6, weight=0.0)                # alpha = 0: the groundhook
    >>> gh.weights() == asp.Groundhook(on_area=8e-6, off_area=1e-6).weights()
    True
    """

    weight: float = 0.5
    kind: ClassVar[str] = "hybrid"
    units: ClassVar[dict] = {**Controller.units, "weight": ""}
    optional: ClassVar[tuple] = ("weight",)

    def __post_init__(self):
        super().__post_init__()
        if not (math.isfinite(float(self.weight)) and 0.0 <= float(self.weight) <= 1.0):
            raise ValueError(f"control weight = {self.weight}: expected a number in [0, 1] (1: skyhook, 0: groundhook)")
        object.__setattr__(self, "weight", float(self.weight))

    def weights(self):
        a = self.weight
        return (a, -1.0, 1.0 - a)


@dataclass(frozen=True)
class BandPass:
    r"""A band-pass realized as a cascade of second-order sections, and the envelope of its output.

    .. math:: H(s) = \prod_{j=1}^{N} \frac{g\,s}{s^2 + a_j s + b_j}, \qquad
              \dot e = (y^2 - e)/\tau_e

    Each section's states are :math:`(w_1, w_2)` with :math:`\dot w_1 = w_2`,
    :math:`\dot w_2 = g u - a_j w_2 - b_j w_1`, output :math:`w_2` (the input of the next section);
    :math:`e` [m^2/s^2] is the mean square of the last output through a first-order lag.

    Parameters
    ----------
    gain : float
        :math:`g` [rad/s], every section's gain (the band's width for a Butterworth band-pass).
    sections : tuple of (float, float)
        :math:`(a_j, b_j)` [rad/s, rad^2/s^2] per section.
    threshold : float
        :math:`A_{th}` [m/s], the amplitude of the band-passed stroke rate at which the signal
        :math:`2e - A_{th}^2` changes sign (a sine of amplitude :math:`A` has the mean square :math:`A^2/2`).
    envelope_time : float
        :math:`\tau_e` [s].
    """

    gain: float
    sections: tuple
    threshold: float
    envelope_time: float

    @property
    def states(self) -> int:
        """Its number of states: two per section and the envelope."""
        return 2 * len(self.sections) + 1

    def scales(self) -> list:
        r"""Typical magnitude of each state: the threshold [m/s] for a section's output, that over
        :math:`\sqrt{b_j}` [m] for its first state, the threshold squared for the envelope."""
        out = []
        for _, b in self.sections:
            out += [self.threshold / math.sqrt(b), self.threshold]
        return out + [self.threshold**2]

    def response(self, omega):
        r""":math:`H(i\omega)` [-] of the cascade at the angular frequencies ``omega`` [rad/s].

        Parameters
        ----------
        omega : array_like
            [rad/s].
        """
        import numpy as np

        s = 1j * np.asarray(omega, float)
        h = np.ones_like(s)
        for a, b in self.sections:
            h = h * self.gain * s / (s * s + a * s + b)
        return h


def band_pass(low: float, high: float, order: int) -> tuple:
    r"""The analog Butterworth band-pass of ``order`` from ``low`` to ``high`` [Hz] as second-order sections.

    :func:`scipy.signal.butter` (``analog=True``, zeros-poles-gain) gives ``order`` zeros at the origin
    and :math:`2N` poles; each section takes a conjugate pair (or two real poles) and one zero, the gain
    :math:`k = (\omega_h - \omega_l)^N` is split evenly.

    Parameters
    ----------
    low, high : float
        The band's edges [Hz] (-3 dB), ``0 < low < high``.
    order : int
        :math:`N` of the low-pass prototype (the band-pass has order :math:`2N`).

    Returns
    -------
    gain : float
        Each section's gain [rad/s].
    sections : tuple of (float, float)
        :math:`(a_j, b_j)` per section.
    """
    import numpy as np
    from scipy.signal import butter

    _, p, k = butter(order, [2 * math.pi * low, 2 * math.pi * high], btype="bandpass", analog=True, output="zpk")
    upper = sorted((q for q in p if q.imag > 1e-12 * abs(q)), key=lambda q: q.imag)
    real = sorted(q.real for q in p if abs(q.imag) <= 1e-12 * abs(q))
    sections = [(float(-2.0 * q.real), float(abs(q) ** 2)) for q in upper]
    sections += [(float(-(r1 + r2)), float(r1 * r2)) for r1, r2 in zip(real[0::2], real[1::2])]
    return float(np.real(k)) ** (1.0 / order), tuple(sections)


@dataclass(frozen=True)
class FrequencySelective(Controller):
    r"""Frequency-selective: on while the stroke rate carries more than ``threshold`` in ``band``.

    The stroke rate :math:`\dot z` passes an analog Butterworth band-pass of ``order`` over ``band``
    (:func:`band_pass`); the mean square :math:`e` of its output through a lag of ``envelope_time``
    (:class:`BandPass`) gives the signal :math:`s = 2e - A_{th}^2` [m^2/s^2]: on while the band's
    amplitude estimate :math:`\sqrt{2e}` exceeds :math:`A_{th}`. Against a judder (a sustained
    excitation in the wheel's band) it switches to the on area; below the band (the body's motion)
    and above it the valve stays at the off area. The envelope's ripple at twice the input's
    frequency is :math:`1/\sqrt{1 + (2\omega\tau_e)^2}` of its mean (8 % at the band's lower edge
    with the default :math:`\tau_e` of one period there): near the threshold the command can switch
    twice a period.

    Parameters
    ----------
    band : tuple of float
        (low, high) [Hz], the band's -3 dB edges.
    threshold : float
        :math:`A_{th}` [m/s], the band-passed stroke rate's amplitude above which it is on.
    order : int
        The Butterworth prototype's order :math:`N` (1 to 4; default 2: 40 dB per decade outside the band).
    envelope_time : float
        :math:`\tau_e` [s] (default 0: one period of the band's lower edge, 1/low).
    """

    band: tuple = ()
    threshold: float = 0.0
    order: int = 2
    envelope_time: float = 0.0
    kind: ClassVar[str] = "frequency_selective"
    units: ClassVar[dict] = {**Controller.units, "band": "Hz", "threshold": "m/s", "order": "", "envelope_time": "s"}
    optional: ClassVar[tuple] = ("order", "envelope_time")

    def __post_init__(self):
        super().__post_init__()
        band = tuple(float(b) for b in self.band)
        if len(band) != 2 or not all(math.isfinite(b) and b > 0.0 for b in band) or not band[0] < band[1]:
            raise ValueError(
                f"control.band = {list(self.band)}: expected two frequencies [Hz], 0 < low < high (the band's edges)"
            )
        object.__setattr__(self, "band", band)
        th = float(self.threshold)
        if not (math.isfinite(th) and th > 0.0):
            raise ValueError(f"control.threshold = {th}: expected a positive stroke-rate amplitude [m/s]")
        object.__setattr__(self, "threshold", th)
        order = self.order
        if isinstance(order, bool) or not float(order).is_integer() or not 1 <= int(order) <= 4:
            raise ValueError(f"control.order = {order!r}: expected an integer from 1 to 4 (the Butterworth order)")
        object.__setattr__(self, "order", int(order))
        tau = float(self.envelope_time)
        if not (math.isfinite(tau) and tau >= 0.0):
            raise ValueError(f"control.envelope_time = {tau}: expected a time >= 0 s (0: one period of the band's low)")
        object.__setattr__(self, "envelope_time", tau)

    def weights(self):
        return (0.0, 0.0, 0.0)

    def filter(self) -> BandPass:
        gain, sections = band_pass(self.band[0], self.band[1], self.order)
        tau = self.envelope_time if self.envelope_time > 0.0 else 1.0 / self.band[0]
        return BandPass(gain, sections, self.threshold, tau)

    def command(self, v_body: float, v_wheel: float) -> float:
        """Not defined by the velocities: the command follows the envelope state of the engine's filter."""
        raise TypeError("frequency_selective: the command follows the band-passed stroke rate's envelope (a state)")


#: Registry: configuration ``kind`` -> controller class (:func:`register_control_kind`).
CONTROL_KINDS: dict[str, type[Controller]] = {}


def register_control_kind(cls: type[Controller], replace: bool = False) -> type[Controller]:
    """Register a controller kind under ``cls.kind`` (usable as a class decorator); returns ``cls``.

    A kind is a dataclass subclass of :class:`Controller` with a ``kind`` name, a unit in ``units`` for
    every field and :meth:`Controller.weights`; a name another class holds is refused unless ``replace``.

    Parameters
    ----------
    replace : bool
        Whether ``cls`` may take a controller kind name that another class holds in :data:`CONTROL_KINDS`
        (default False: a ValueError naming the holder).

    Returns
    -------
    type of Controller
        ``cls`` itself, now in :data:`CONTROL_KINDS` (a configuration's ``[[control]] kind`` can name it), so that
        the function works as a class decorator.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> from typing import ClassVar
    >>> import airspring as asp
    >>> from airspring.physics.control import unregister_control_kind
    >>> @dataclass(frozen=True)
    ... class BodyOnly(asp.Controller):                   # on while the body moves up
    ...     kind: ClassVar[str] = "body_only_doc"
    ...     def weights(self):
    ...         return (1.0, 0.0, 0.0)
    >>> asp.register_control_kind(BodyOnly) is BodyOnly
    True
    >>> BodyOnly(on_area=8e-6, off_area=1e-6).command(0.1, 5.0)   # [m^2]
    8e-06
    >>> unregister_control_kind("body_only_doc")
    """
    check_kind(cls, Controller, "control")
    if cls.weights is Controller.weights:
        raise TypeError(f"control kind {cls.kind!r}: expected a weights() method (the switching signal's weights)")
    add_kind(CONTROL_KINDS, cls, "control", replace)
    return cls


def unregister_control_kind(kind: str) -> None:
    """Remove a kind registered with :func:`register_control_kind`.

    Parameters
    ----------
    kind : str
        Its configuration name.
    """
    CONTROL_KINDS.pop(kind, None)


for _cls in (Skyhook, Groundhook, Hybrid, FrequencySelective):
    register_control_kind(_cls)
