r"""Heat transfer between the gas of a chamber and its wall, and the wall itself (docs/model.md, section 3).

Two kinds of heat-transfer law are built in, registered in :data:`HEAT_KINDS` under their
configuration names, like the valve and bellows-element kinds (:func:`register_heat_kind`):

* ``constant`` (:class:`ConstantHeatTransfer`, paper eqs. (9), (10)): Newton's law with one coefficient
  over the wall area, :math:`\dot Q_i = h A_{W,i} (T_{W,i} - T_i)`; one relaxation time.
* ``conduction`` (:class:`ConductionHeatTransfer`): unsteady conduction through the gas to the wall
  (an oscillating thermal boundary layer, as measured on air springs by Pelz and Buttenbender). For
  a chamber of volume :math:`V` and wall area :math:`A_W` with an effective conductivity
  :math:`\lambda` and a geometry whose length is :math:`\ell = c_g V/A_W` (slab half-width
  :math:`c_g = 1`, cylinder radius :math:`c_g = 2`, sphere radius :math:`c_g = 3`), the mean gas
  temperature answers a pressure oscillation at a fixed wall with

  .. math::
      \frac{\bar T'}{T_0} = \frac{p'}{p_0}\frac{\kappa-1}{\kappa}(1 - G), \qquad
      G = \frac{\tanh \beta\ell}{\beta\ell},\;
      \frac{2 I_1(\beta\ell)}{\beta\ell\, I_0(\beta\ell)},\;
      \frac{3(\beta\ell\coth\beta\ell - 1)}{(\beta\ell)^2}, \qquad \beta = \sqrt{i\omega/a},

  :math:`a = \lambda/(\rho c_p)`; as a heat flow into the gas,
  :math:`\dot Q = H(\omega)(T_W - \bar T)` with :math:`H = i\omega\, m c_p\, G/(1-G)`
  (:func:`conduction_admittance`), a property of the chamber. Its steady value is Newton's law with
  :math:`h = \hat h_0 \lambda/\ell` (:math:`\hat h_0 = 3, 8, 15`); at high frequency
  :math:`H \propto \sqrt{\omega}`, so the loss angle falls as :math:`\omega^{-1/2}`, not :math:`\omega^{-1}`.

  In the time domain :math:`H` is realized (:func:`conduction_realization`) in the dimensionless
  frequency :math:`\sigma = s\ell^2/a` as :math:`\hat h(\sigma) = \hat h_0 + \sum_j k_j\,\sigma/(\sigma+\nu_j)`
  with positive residues (a passive RC network) fitted once per geometry, so that
  :math:`\dot Q = g\,[\hat h_0 e + \sum_j k_j (e - \xi_j)]`, :math:`\dot\xi_j = r\,\nu_j (e - \xi_j)`,
  :math:`e = T_W - \bar T`, with the chamber's current state in :math:`g = \lambda A_W^2/(c_g^2 V)` [W/K]
  and :math:`r = g/(m c_p)` [1/s]. The states :math:`\xi_j` [K] stay bounded under a steady heat
  flow, and the steady law is exact.

A chamber's wall may store heat (:class:`Wall`): its temperature is then a state,
:math:`C_W \dot T_W = -\dot Q - h_o A_o (T_W - T_a)`; without one it is held at :math:`T_a`.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] P. F. Pelz, J. Buttenbender, "The dynamic stiffness of an air-spring", ISMA 2004.
.. [3] docs/model.md of this repository, section 3.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._jit import compiled
from .kinds import add_kind, check_kind

__all__ = [
    "wall_heat_flow",
    "CONSTANT",
    "CONDUCTION",
    "HEAT_LAWS",
    "GEOMETRIES",
    "HeatTransfer",
    "ConstantHeatTransfer",
    "ConductionHeatTransfer",
    "Wall",
    "HEAT_KINDS",
    "register_heat_kind",
    "unregister_heat_kind",
    "mean_temperature_response",
    "conduction_admittance",
    "conduction_realization",
    "REALIZATION_RANGE",
]

#: kernel heat laws (:func:`airspring.numerics.kernels.gas_rhs` dispatches on them)
CONSTANT, CONDUCTION = 0, 1
HEAT_LAWS = {CONSTANT: "constant coefficient", CONDUCTION: "unsteady conduction through the gas"}

#: per geometry of the conduction law: the length factor :math:`c_g` (:math:`\ell = c_g V/A_W`) and the
#: steady Nusselt number :math:`\hat h_0` (:math:`H(0) = \hat h_0 \lambda V/\ell^2`)
GEOMETRIES = {"slab": (1.0, 3.0), "cylinder": (2.0, 8.0), "sphere": (3.0, 15.0)}

#: dimensionless frequency range :math:`0 \le \sigma = \omega\ell^2/a \le` this over which
#: :func:`conduction_realization` is fitted (and held accurate, see its docstring)
REALIZATION_RANGE = 1e6


@compiled(inline="always")
def wall_heat_flow(h, wall_area, t_wall, t_gas):
    r"""Heat flow into the gas through the wall by Newton's law.

    .. math:: \dot Q_i = h\, A_{W,i}\, (T_{W,i} - T_i)

    Parameters
    ----------
    h : float
        Heat transfer coefficient [W/(m^2 K)].
    wall_area : float
        Wall area :math:`A_{W,i}` [m^2].
    t_wall, t_gas : float
        Wall (the ambient, for a wall without heat capacity) and gas temperature [K].

    Returns
    -------
    float
        :math:`\dot Q_i` [W], positive into the gas.
    """
    return h * wall_area * (t_wall - t_gas)


def mean_temperature_response(sigma, geometry: str):
    r""":math:`G(\sigma)`: the mean temperature's share of the adiabatic one that the wall takes away (module docstring).

    Parameters
    ----------
    sigma : complex or array
        :math:`\sigma = s\ell^2/a = (\beta\ell)^2` [-] (:math:`s = i\omega`).
    geometry : {"slab", "cylinder", "sphere"}

    Returns
    -------
    complex or array
        :math:`G` [-]: 1 at :math:`\sigma = 0` (isothermal), :math:`\to 0` as :math:`|\sigma| \to \infty` (adiabatic).
    """
    from scipy.special import ive

    s = np.asarray(sigma, complex)
    x = np.sqrt(np.where(s == 0, 1.0, s))
    if geometry == "slab":
        g = np.tanh(x) / x
    elif geometry == "cylinder":
        g = 2.0 * ive(1, x) / (x * ive(0, x))
    elif geometry == "sphere":
        g = 3.0 * (x / np.tanh(x) - 1.0) / (x * x)
    else:
        raise ValueError(f"geometry = {geometry!r}: expected one of {', '.join(GEOMETRIES)}")
    return np.where(s == 0, 1.0, g)


def _nusselt(sigma, geometry):
    r""":math:`\hat h(\sigma) = \sigma G/(1-G)` [-], by its Taylor line below :math:`|\sigma| = 10^{-3}` (no cancellation)."""
    s = np.asarray(sigma, complex)
    small = np.abs(s) < 1e-3
    safe = np.where(small, 1.0, s)
    g = mean_temperature_response(safe, geometry)
    h = safe * g / (1.0 - g)
    h0 = GEOMETRIES[geometry][1]
    slope = (complex(np.real(_nusselt_at(1e-3, geometry))) - h0) / 1e-3 if small.any() else 0.0
    return np.where(small, h0 + slope * s, h)


def _nusselt_at(sigma, geometry):
    g = mean_temperature_response(np.asarray(sigma, complex), geometry)
    return sigma * g / (1.0 - g)


def conduction_admittance(
    s, conductivity: float, geometry: str, volume: float, wall_area: float, mass: float, cp: float
):
    r"""Exact :math:`H(s) = s\, m c_p\, G/(1-G)` [W/K] of the conduction law (module docstring).

    Parameters
    ----------
    s : complex or array
        Laplace variable [1/s], :math:`i\omega` on the frequency axis.
    conductivity : float
        Effective conductivity :math:`\lambda` [W/(m K)].
    geometry : {"slab", "cylinder", "sphere"}
    volume, wall_area : float
        :math:`V` [m^3], :math:`A_W` [m^2].
    mass : float
        Gas mass [kg].
    cp : float
        Specific heat at constant pressure [J/(kg K)].

    Returns
    -------
    complex or array
        :math:`H` [W/K]; :math:`H(0) = \hat h_0 \lambda A_W^2/(c_g^2 V)`.
    """
    cg, _ = GEOMETRIES[geometry]
    ell = cg * volume / wall_area
    rate = conductivity * volume / (mass * cp * ell * ell)  # a / l^2 [1/s]
    g = conductivity * volume / (ell * ell)  # [W/K]
    return g * _nusselt(np.asarray(s, complex) / rate, geometry)


@functools.lru_cache(maxsize=None)
def conduction_realization(geometry: str) -> tuple:
    r"""The passive rational realization :math:`\hat h(\sigma) \approx \hat h_0 + \sum_j k_j\,\sigma/(\sigma+\nu_j)`.

    Poles :math:`\nu_j` two per decade from 0.3 to :math:`30\,\sigma_{max}`
    (:data:`REALIZATION_RANGE`), residues :math:`k_j \ge 0` by non-negative least squares on the
    relative error of :math:`\hat h(i y)`, :math:`10^{-3} \le y \le 30\,\sigma_{max}`; the zero
    residues are dropped. The steady value :math:`\hat h_0` is exact. Accuracy (``tests/test_heat.py``):
    :math:`|\hat h_N/\hat h - 1| \le 1.2\,\%` for :math:`\sigma \le \sigma_{max}`, and so the mean
    temperature response :math:`G` and the complex stiffness :math:`1/(1 + (\kappa-1)G)` it gives within 0.1 %.

    Returns
    -------
    tuple of (float, ndarray, ndarray)
        :math:`\hat h_0`, the poles :math:`\nu_j` and the residues :math:`k_j` [-].
    """
    from scipy.optimize import nnls

    h0 = GEOMETRIES[geometry][1]
    top = 30.0 * REALIZATION_RANGE
    y = np.logspace(-3.0, np.log10(top), 600)
    s = 1j * y
    target = _nusselt(s, geometry)
    poles = np.logspace(np.log10(0.3), np.log10(top), int(np.ceil(2 * np.log10(top / 0.3))) + 1)
    basis = (s[:, None] / (s[:, None] + poles[None, :])) / np.abs(target)[:, None]
    rhs = (target - h0) / np.abs(target)
    k, _ = nnls(np.vstack([basis.real, basis.imag]), np.r_[rhs.real, rhs.imag])
    keep = k > 0.0
    return h0, poles[keep].copy(), k[keep].copy()


# -- the kinds ------------------------------------------------------------------------------------------------


class HeatTransfer(ABC):
    """Base of the heat-transfer kinds: the law of the heat flow from a chamber's wall into its gas.

    A kind carries its own behaviour: ``kind`` (its configuration name), ``units`` (the SI unit of
    each configuration key), ``optional``, ``code`` (the kernel law of :data:`HEAT_LAWS`),
    :meth:`kernel_parameters` (what the kernel reads), :meth:`admittance` (the exact small-signal
    :math:`H(s)`, for the linear theory) and :meth:`steady_conductance`. A kind's parameters are its
    dataclass fields (see each kind).

    Examples
    --------
    >>> import airspring as asp
    >>> [issubclass(k, asp.HeatTransfer) for k in (asp.ConstantHeatTransfer, asp.ConductionHeatTransfer)]
    [True, True]
    >>> round(asp.ConstantHeatTransfer(20.0).steady_conductance(1e-3, 0.05), 6)   # H(0) = h A_W [W/K]
    1.0
    """

    code: ClassVar[int]
    kind: ClassVar[str]
    units: ClassVar[dict] = {}
    optional: ClassVar[tuple | None] = None

    @abstractmethod
    def admittance(self, s, volume: float, wall_area: float, mass: float, cp: float):
        r"""Small-signal :math:`H(s)` [W/K] of a chamber (volume [m^3], wall area [m^2], gas mass [kg], :math:`c_p` [J/(kg K)])."""

    def steady_conductance(self, volume: float, wall_area: float) -> float:
        """:math:`H(0)` [W/K]: the steady heat flow per kelvin between wall and gas."""
        return float(np.real(self.admittance(0.0, volume, wall_area, 1.0, 1.0)))

    @abstractmethod
    def kernel_parameters(self) -> dict:
        """The kernel's floats of the law (keys of :data:`airspring.numerics.blocks.HEAT`)."""

    def modes(self) -> tuple:
        """``(poles, residues)`` of the law's states (dimensionless, :func:`conduction_realization`); none by default."""
        return np.zeros(0), np.zeros(0)

    def replace(self, **changes):
        return dataclasses.replace(self, **changes)


def _positive(owner, key, value, allow_zero=False):
    """Check a number (messages begin with ``key =``, so the configuration can name where it stands)."""
    if not isinstance(value, (int, float, np.integer, np.floating)) or isinstance(value, bool):
        raise TypeError(f"{key} = {value!r}: expected a number ({owner})")
    ok = 0 <= value < np.inf if allow_zero else 0 < value < np.inf
    if not ok:
        raise ValueError(f"{key} = {value}: expected a finite value {'>= 0' if allow_zero else '> 0'} ({owner})")


@dataclass(frozen=True)
class ConstantHeatTransfer(HeatTransfer):
    r"""Newton's law with one coefficient: :math:`\dot Q = h A_W (T_W - T)`.

    Parameters
    ----------
    coefficient : float
        :math:`h` [W/(m^2 K)], >= 0.

    Examples
    --------
    >>> import airspring as asp
    >>> h = asp.ConstantHeatTransfer(20.0)
    >>> round(h.steady_conductance(1.5e-3, 0.08), 6)      # h A_W [W/K]
    1.6
    """

    coefficient: float = 0.0
    code: ClassVar[int] = CONSTANT
    kind: ClassVar[str] = "constant"
    units: ClassVar[dict] = {"coefficient": "W/(m^2*K)"}

    def __post_init__(self):
        _positive("constant heat transfer", "coefficient", self.coefficient, allow_zero=True)

    def admittance(self, s, volume, wall_area, mass, cp):
        return (
            np.full(np.shape(s), self.coefficient * wall_area, complex)
            if np.ndim(s)
            else complex(self.coefficient * wall_area)
        )

    def kernel_parameters(self) -> dict:
        return {"coefficient": self.coefficient}


@dataclass(frozen=True)
class ConductionHeatTransfer(HeatTransfer):
    r"""Unsteady conduction through the gas to the wall (:mod:`airspring.physics.heat`, docs/model.md section 3).

    Parameters
    ----------
    conductivity : float
        Effective conductivity :math:`\lambda` [W/(m K)], > 0: molecular for still air (0.026 at
        20 °C), larger where valve jets stir the gas.
    geometry : {"slab", "cylinder", "sphere"}
        Shape whose length follows from the chamber: slab half-width :math:`V/A_W`, cylinder radius
        :math:`2V/A_W`, sphere radius :math:`3V/A_W`.

    Examples
    --------
    >>> import airspring as asp
    >>> law = asp.ConductionHeatTransfer(0.026)            # still air [W/(m K)]
    >>> h0 = law.steady_conductance(1.5e-3, 0.08)           # H(0) [W/K] of 1.5 L with 800 cm^2 of wall
    >>> round(h0, 3), round(h0 / (0.026 * 0.08 ** 2 / 1.5e-3), 6)   # slab of half-width V/A_W: 3 lambda A_W^2 / V
    (0.333, 3.0)
    """

    conductivity: float
    geometry: str = "slab"
    code: ClassVar[int] = CONDUCTION
    kind: ClassVar[str] = "conduction"
    units: ClassVar[dict] = {"conductivity": "W/(m*K)", "geometry": ""}

    def __post_init__(self):
        _positive("heat transfer by conduction", "conductivity", self.conductivity)
        if self.geometry not in GEOMETRIES:
            close = difflib.get_close_matches(str(self.geometry), GEOMETRIES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValueError(
                f"geometry = {self.geometry!r}: expected one of {', '.join(GEOMETRIES)}{hint} "
                "(heat transfer by conduction)"
            )

    def admittance(self, s, volume, wall_area, mass, cp):
        if wall_area == 0.0:
            return np.zeros(np.shape(s), complex) if np.ndim(s) else 0j
        h = conduction_admittance(s, self.conductivity, self.geometry, volume, wall_area, mass, cp)
        return h if np.ndim(s) else complex(h)

    def kernel_parameters(self) -> dict:
        cg, h0 = GEOMETRIES[self.geometry]
        return {"conductivity": self.conductivity, "length_factor": cg, "steady_nusselt": h0}

    def modes(self) -> tuple:
        _, poles, residues = conduction_realization(self.geometry)
        return poles, residues


@dataclass(frozen=True)
class Wall:
    r"""A chamber wall that stores heat: :math:`C_W \dot T_W = -\dot Q - h_o A_o (T_W - T_a)`.

    Parameters
    ----------
    heat_capacity : float
        :math:`C_W` [J/K], > 0.
    outer_coefficient : float
        :math:`h_o` [W/(m^2 K)], > 0: from the wall to the ambient.
    outer_area : float, optional
        :math:`A_o` [m^2]; the chamber's wall area by default (None).
    outer_speeds, outer_coefficients : tuple of float, optional
        A table of :math:`h_o` [W/(m^2 K)] over the driving speed [m/s] (speeds >= 0, strictly increasing; one
        coefficient > 0 each): the air stream of a drive cools the wall the better the faster it drives. A drive
        at constant speed takes the table's linear interpolation at its speed (:meth:`at_speed`; beyond the
        table its end values); ``outer_coefficient`` is then the value at rest (0 m/s), the one used where there
        is no speed (the rig, the periodic response).

    Examples
    --------
    >>> import airspring as asp
    >>> wall = asp.Wall(heat_capacity=500.0, outer_coefficient=10.0)
    >>> wall.outer_conductance(0.08)                       # h_o A_o [W/K], A_o: the chamber's wall area
    0.8
    >>> round(wall.in_series(1.6, 0.08), 6)                # steady: 1.6 W/K and 0.8 W/K in series [W/K]
    0.533333
    """

    heat_capacity: float
    outer_coefficient: float
    outer_area: float | None = None
    outer_speeds: tuple = ()
    outer_coefficients: tuple = ()

    def __post_init__(self):
        _positive("wall", "wall_heat_capacity", self.heat_capacity)
        if self.outer_speeds or self.outer_coefficients:
            self._check_table()
            object.__setattr__(self, "outer_coefficient", self.coefficient_at(0.0))
        _positive("wall", "outer_coefficient", self.outer_coefficient)
        if self.outer_area is not None:
            _positive("wall", "outer_area", self.outer_area)

    def _check_table(self):
        v = tuple(float(x) for x in self.outer_speeds)
        h = tuple(float(x) for x in self.outer_coefficients)
        if len(v) != len(h) or not v:
            raise ValueError(
                f"outer_coefficient = {{speed = {list(v)}, coefficient = {list(h)}}}: expected as many coefficients "
                "as speeds, at least one (wall)"
            )
        if not (np.all(np.isfinite(v)) and v[0] >= 0.0 and np.all(np.diff(v) > 0.0)):
            raise ValueError(f"outer_coefficient = {{speed = {list(v)}}}: expected speeds >= 0, strictly increasing")
        if not all(0.0 < x < np.inf for x in h):
            raise ValueError(f"outer_coefficient = {{coefficient = {list(h)}}}: expected finite coefficients > 0")
        object.__setattr__(self, "outer_speeds", v)
        object.__setattr__(self, "outer_coefficients", h)

    def coefficient_at(self, speed: float) -> float:
        """:math:`h_o` [W/(m^2 K)] at the driving speed ``speed`` [m/s] (the table's linear interpolation, its end
        values beyond it; ``outer_coefficient`` without a table).

        Parameters
        ----------
        speed : float
            [m/s].
        """
        if not self.outer_speeds:
            return float(self.outer_coefficient)
        return float(np.interp(speed, self.outer_speeds, self.outer_coefficients))

    def at_speed(self, speed: float) -> "Wall":
        """This wall with the constant outer coefficient of the driving speed ``speed`` [m/s] (itself without a
        table).

        Parameters
        ----------
        speed : float
            [m/s].
        """
        if not self.outer_speeds:
            return self
        return dataclasses.replace(
            self, outer_coefficient=self.coefficient_at(speed), outer_speeds=(), outer_coefficients=()
        )

    def outer_conductance(self, wall_area: float) -> float:
        """:math:`h_o A_o` [W/K]."""
        return self.outer_coefficient * (wall_area if self.outer_area is None else self.outer_area)

    def in_series(self, admittance, wall_area: float, s=0.0):
        r"""The gas-to-ambient admittance through this wall [W/K]: the gas law's ``admittance``
        :math:`Y` in series with the wall, :math:`Y (C_W s + h_o A_o)/(C_W s + h_o A_o + Y)`.

        At :math:`s = 0` the wall's capacity drops out and the steady conductances add in series;
        a zero ``admittance`` (no heat path) stays zero.

        Parameters
        ----------
        admittance : float or complex
            :math:`Y` [W/K], the gas law's heat admittance at ``s``.
        wall_area : float
            The chamber's wall area [m^2] (the outer area unless ``outer_area`` is set).
        s : float or complex
            Laplace variable [1/s]; 0 for the steady conductance.

        Examples
        --------
        >>> Wall(heat_capacity=100.0, outer_coefficient=10.0).in_series(2.0, wall_area=0.1)   # 2 W/K with 1 W/K
        0.6666666666666666
        """
        if admittance == 0:
            return admittance
        outer = self.outer_conductance(wall_area)
        if s != 0:
            outer = self.heat_capacity * s + outer
        return admittance * outer / (outer + admittance)


HEAT_KINDS: dict[str, type[HeatTransfer]] = {}


def register_heat_kind(cls: type[HeatTransfer], replace: bool = False) -> type[HeatTransfer]:
    """Register a heat-transfer kind under ``cls.kind``; returns ``cls``.

    ``cls`` is a dataclass subclass of :class:`HeatTransfer` with a kernel law ``code`` of
    :data:`HEAT_LAWS` and a unit in ``units`` for every field.

    Parameters
    ----------
    replace : bool
        Take a name another class holds (refused otherwise).

    Returns
    -------
    type
        ``cls``.

    Examples
    --------
    >>> import airspring as asp
    >>> sorted(asp.HEAT_KINDS)
    ['conduction', 'constant']
    >>> register_heat_kind(asp.ConstantHeatTransfer) is asp.ConstantHeatTransfer      # the same class again
    True
    """
    check_kind(cls, HeatTransfer, "heat-transfer")
    if cls.code not in HEAT_LAWS:
        raise TypeError(
            f"heat-transfer kind {cls.kind!r}: code = {cls.code!r}; expected a kernel law, one of "
            f"{', '.join(f'{c} ({n})' for c, n in HEAT_LAWS.items())}"
        )
    add_kind(HEAT_KINDS, cls, "heat-transfer", replace)
    return cls


def unregister_heat_kind(kind: str) -> None:
    """Remove a kind registered with :func:`register_heat_kind`."""
    HEAT_KINDS.pop(kind, None)


for _cls in (ConstantHeatTransfer, ConductionHeatTransfer):
    register_heat_kind(_cls)
