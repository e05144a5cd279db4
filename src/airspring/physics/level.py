r"""Level control: a controller that feeds air into a chamber or bleeds it out to hold the ride height.

A heated LFD lifts the body: at a fixed load the pressure stays, so the gas's volume grows with its
temperature, by :math:`V_0 (T/T_0 - 1)`. A level controller holds the ride height by the air mass. It
senses the LFD's extension :math:`h = -z` [m] from its design position :math:`z = 0` (for a car
levelled on its body, the configurations without an initial pressure, that is the static equilibrium),
filtered by a first-order lag of time constant :math:`\tau` (the controller's ``delay``: the sensor's
and the valves' reaction time, and what keeps the wheel's vibration out of the command),

.. math:: \dot h_f = (h - h_f)/\tau,

and switches a constant mass flow into or out of one chamber where the filtered height leaves the
target band :math:`h_t \pm b`:

.. math::
    \dot m_{fill} = \begin{cases} \dot m_f & h_f < h_t - b \\ 0 & \text{else} \end{cases}, \qquad
    \dot m_{bleed} = \begin{cases} \dot m_b & h_f > h_t + b \\ 0 & \text{else} \end{cases}

(a compressor and a bleed valve of fixed capacity: the flows do not depend on the pressure). Air is fed
at the ambient temperature :math:`T_a` (the supply's) and bleeds at the chamber's temperature
:math:`T_i`, so the chamber's balances gain

.. math:: \dot m_i \mathrel{+}= \dot m_{fill} - \dot m_{bleed}, \qquad
          \dot U_i \mathrel{+}= c_p (\dot m_{fill} T_a - \dot m_{bleed} T_i),

and two states integrate what crossed the boundary, the air mass :math:`m_{fed}` [kg] and its enthalpy
:math:`H_{fed}` [J], so that :math:`\sum m_i - m_{fed}` stays the initial air mass and
:math:`\sum U_i = U_0 + W_{pV} + Q_{in} + H_{fed}` (both exact: linear invariants of the equations). The
integrator lands its steps on the two switches (:math:`h_t - b - h_f` and :math:`h_f - h_t - b`).

With the controller holding :math:`h_f` in the band, a steady state carries the load at the pressure
:math:`p_s` of the cold static state, so its air mass is :math:`\sum_i p_s V_i(-h)/(R T_i)`: the mass
a heated LFD had to give off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LevelControl", "LEVEL_UNITS"]

#: the units of a ``[level_control]`` table's quantities (its ``chamber`` is a name)
LEVEL_UNITS = {"height": "m", "dead_band": "m", "fill_rate": "kg/s", "bleed_rate": "kg/s", "delay": "s"}


@dataclass(frozen=True)
class LevelControl:
    r"""A level controller (module docstring): fill and bleed one chamber to hold the filtered ride height.

    Parameters
    ----------
    fill_rate : float
        :math:`\dot m_f` [kg/s], > 0: air fed while the filtered height is below the band.
    bleed_rate : float
        :math:`\dot m_b` [kg/s], > 0: air bled while it is above the band.
    delay : float
        :math:`\tau` [s], > 0: the time constant of the height signal's first-order lag.
    height : float
        :math:`h_t` [m], the target extension :math:`-z` (0: the LFD's design position).
    dead_band : float
        :math:`b` [m], >= 0: the band's half-width.
    chamber : int
        Index of the chamber it feeds and bleeds.

    Examples
    --------
    >>> lc = LevelControl(fill_rate=5e-4, bleed_rate=1e-3, delay=3.0, height=0.0, dead_band=0.005)
    >>> lc.flows(-0.006), lc.flows(0.0), lc.flows(0.006)   # [kg/s]: below, inside and above the +-5 mm band
    ((0.0005, 0.0), (0.0, 0.0), (0.0, 0.001))
    """

    fill_rate: float
    bleed_rate: float
    delay: float
    height: float = 0.0
    dead_band: float = 0.0
    chamber: int = 0

    def __post_init__(self):
        for key in ("fill_rate", "bleed_rate", "delay"):
            value = float(getattr(self, key))
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"level_control {key} = {value}: expected a positive finite value (SI)")
            object.__setattr__(self, key, value)
        if not math.isfinite(float(self.height)):
            raise ValueError(f"level_control height = {self.height}: expected a finite value [m]")
        if not (math.isfinite(float(self.dead_band)) and float(self.dead_band) >= 0.0):
            raise ValueError(f"level_control dead_band = {self.dead_band}: expected a finite value >= 0 [m]")
        if isinstance(self.chamber, bool) or not isinstance(self.chamber, int) or self.chamber < 0:
            raise ValueError(f"level_control chamber = {self.chamber!r}: expected a chamber's index (an integer >= 0)")
        object.__setattr__(self, "height", float(self.height))
        object.__setattr__(self, "dead_band", float(self.dead_band))

    def flows(self, filtered_height: float) -> tuple[float, float]:
        """The commanded fill and bleed mass flows [kg/s] at the filtered height [m].

        Parameters
        ----------
        filtered_height : float
            :math:`h_f` [m].
        """
        fill = self.fill_rate if (self.height - self.dead_band) - filtered_height > 0.0 else 0.0
        bleed = self.bleed_rate if filtered_height - (self.height + self.dead_band) > 0.0 else 0.0
        return fill, bleed
