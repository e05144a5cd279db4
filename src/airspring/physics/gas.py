r"""Ideal gas with constant heat capacities (docs/model.md, section 2; paper eqs. (12), (13)).

All functions take and return SI values: pressure [Pa], temperature [K], mass [kg],
internal energy [J], volume [m^3].

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 2.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from .._jit import compiled

__all__ = ["Gas", "KAPPA_MAX", "pressure_from_energy", "temperature_from_energy", "critical_pressure_ratio"]

#: largest ratio of heat capacities of an ideal gas, that of a monatomic one: c_v = 3/2 R, c_p = 5/2 R
#: (translation only; every further degree of freedom adds R/2 to both and moves kappa towards 1)
KAPPA_MAX = 5.0 / 3.0


@dataclass(frozen=True)
class Gas:
    r"""Calorically perfect gas.

    Parameters
    ----------
    kappa : float
        Ratio of heat capacities :math:`\kappa = c_p/c_v` [-], default 1.4 (air).
    gas_constant : float
        Specific gas constant :math:`R` [J/(kg K)], default 287.05 (dry air).

    Examples
    --------
    >>> import airspring as asp
    >>> air = asp.Gas()
    >>> round(air.speed_of_sound(293.15), 1), round(air.density(1e5, 293.15), 4)   # m/s, kg/m^3
    (343.2, 1.1884)
    """

    kappa: float = 1.4
    gas_constant: float = 287.05

    def __post_init__(self):
        if not 1.0 < self.kappa <= KAPPA_MAX:
            raise ValueError(
                f"gas.kappa = {self.kappa}: expected a ratio of heat capacities 1 < kappa <= 5/3 "
                "(an ideal gas: 5/3 monatomic, 7/5 diatomic like air, towards 1 for many atoms)"
            )
        if not 0.0 < self.gas_constant < math.inf:
            raise ValueError(f"gas.gas_constant = {self.gas_constant} J/(kg*K): expected a finite value > 0")

    @property
    def cv(self) -> float:
        r"""Isochoric heat capacity :math:`c_v = R/(\kappa-1)` [J/(kg K)]."""
        return self.gas_constant / (self.kappa - 1.0)

    @property
    def cp(self) -> float:
        r"""Isobaric heat capacity :math:`c_p = \kappa R/(\kappa-1)` [J/(kg K)]."""
        return self.kappa * self.gas_constant / (self.kappa - 1.0)

    def speed_of_sound(self, temperature: float) -> float:
        r"""Speed of sound :math:`a = \sqrt{\kappa R T}` [m/s]."""
        return math.sqrt(self.kappa * self.gas_constant * temperature)

    def density(self, pressure: float, temperature: float) -> float:
        r"""Density :math:`\rho = p/(R T)` [kg/m^3] (eqs. (12), (13))."""
        return pressure / (self.gas_constant * temperature)


@compiled(inline="always")
def pressure_from_energy(internal_energy, volume, kappa):
    r"""Pressure of an ideal gas from its internal energy.

    .. math:: p = (\kappa - 1)\, U / V

    which is :math:`pV = mRT` with :math:`U = m c_v T`, :math:`c_v = R/(\kappa-1)`.

    Parameters
    ----------
    internal_energy : float  [J]
    volume : float  [m^3]
    kappa : float  [-]

    Returns
    -------
    float  pressure [Pa]
    """
    return (kappa - 1.0) * internal_energy / volume


@compiled(inline="always")
def temperature_from_energy(internal_energy, mass, cv):
    r"""Temperature :math:`T = U/(m c_v)` [K] from internal energy [J], mass [kg], :math:`c_v` [J/(kg K)]."""
    return internal_energy / (mass * cv)


@compiled(inline="always")
def critical_pressure_ratio(kappa):
    r"""Critical (choking) pressure ratio of an isentropic nozzle (paper, section 3.1.4).

    .. math:: \pi^* = \left(\frac{2}{\kappa+1}\right)^{\kappa/(\kappa-1)}

    0.5283 for :math:`\kappa = 1.4`.
    """
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
