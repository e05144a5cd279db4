r"""The quarter car as a model: the LFD between a body and a wheel on a tire (docs/model.md, section 11).

:class:`QuarterCar` owns the data (SI), checked against the declared parameters
(:mod:`airspring.vehicle.parameters`), and its static equilibrium; the analyses that run it
(:func:`~airspring.vehicle.dynamics.ride`, :func:`~airspring.vehicle.dynamics.response`) live in
:mod:`airspring.vehicle.dynamics`, the configuration reader in :mod:`airspring.vehicle.config`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..io.arguments import require_instance
from ..numerics.kernels import QUARTER_CAR, pack
from ..physics.constants import STANDARD_GRAVITY
from . import parameters

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["QuarterCar", "settled_masses", "STANDARD_GRAVITY", "MIN_VOLUME_FRACTION", "require_car"]

#: the static equilibrium must leave every chamber at least this fraction of its volume at z = 0
MIN_VOLUME_FRACTION = 0.5


@dataclass(frozen=True)
class QuarterCar:
    r"""A quarter car: the LFD between a body mass and a wheel mass, on a tire.

    Parameters
    ----------
    lfd : LFD
        The suspension (gas and bellows elements in parallel).
    body_mass : float
        :math:`M` [kg], the sprung mass on this corner.
    wheel_mass : float
        :math:`m` [kg].
    tire_stiffness : float
        :math:`k_t` [N/m].
    tire_damping : float
        :math:`c_t` [N s/m], default 0.
    gravity : float
        :math:`g` [m/s^2], default standard gravity.

    Examples
    --------
    >>> from airspring.vehicle.config import load_quarter_car
    >>> car = load_quarter_car("examples/quarter_car.toml")
    >>> round(car.static_wheel_load)          # (M + m) g [N]
    6423
    >>> round(car.equilibrium_compression * 1e3, 6)   # levelled: z_eq = 0 mm
    0.0
    """

    lfd: LFD
    body_mass: float
    wheel_mass: float
    tire_stiffness: float
    tire_damping: float = 0.0
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self):
        for p in parameters.QUARTER_CAR:  # the declared bounds
            object.__setattr__(self, p.key, p.check(getattr(self, p.key)))

    @classmethod
    def levelled(cls, lfd, body_mass, wheel_mass, tire_stiffness, tire_damping=0.0, gravity=STANDARD_GRAVITY):
        r"""The quarter car with the LFD's pressure set so that its static force at z = 0 carries :math:`Mg`.

        :math:`p_0 = p_a + M g / A_T(0)` (:meth:`~airspring.model.LFD.pressure_for_load`).
        """
        p0 = lfd.pressure_for_load(body_mass * gravity, lfd.bearing_area(0.0), lfd.ambient_pressure)
        return cls(lfd.replace(initial_pressure=p0), body_mass, wheel_mass, tire_stiffness, tire_damping, gravity)

    @property
    def static_wheel_load(self) -> float:
        """:math:`(M + m) g` [N]."""
        return (self.body_mass + self.wheel_mass) * self.gravity

    @property
    def body_weight(self) -> float:
        """:math:`M g` [N]."""
        return self.body_mass * self.gravity

    def static_force(self, z: float) -> float:
        r"""Static LFD force [N] at compression ``z`` [m]: the settled gas plus the bellows springs.

        Settled: isothermal at :math:`T_0`, every group of chambers joined by valves at one
        pressure with the mass it holds at :math:`p_0`, z = 0 (:func:`settled_masses`). Jenkins
        elements are unstressed and Maxwell branches relaxed at equilibrium.
        """
        lfd = self.lfd
        m = settled_masses(lfd, z)
        t0, r = lfd.initial_temperature, lfd.gas.gas_constant
        f = sum(
            (mi * r * t0 / c.volume_at(z) - lfd.ambient_pressure) * c.bearing_area(z) for mi, c in zip(m, lfd.chambers)
        )
        return float(f + lfd.primitives.stiffness * z)

    @property
    def equilibrium_compression(self) -> float:
        r""":math:`z_{eq}` [m] where the static LFD force carries the body, :math:`F_s(z_{eq}) = M g`.

        Raises ValueError if no such compression exists where every chamber keeps at least
        :data:`MIN_VOLUME_FRACTION` of its volume (the pressure cannot carry the body).
        """
        return _equilibrium(self)

    def replace(self, **changes) -> "QuarterCar":
        return replace(self, **changes)

    def pack(self, road_excitation):
        """The compiled model of this car on a road excitation (height [m] over time [s])."""
        return pack(
            self.lfd,
            road_excitation,
            mode=QUARTER_CAR,
            body_mass=self.body_mass,
            wheel_mass=self.wheel_mass,
            tire_stiffness=self.tire_stiffness,
            tire_damping=self.tire_damping,
            gravity=self.gravity,
            static_compression=self.equilibrium_compression,
        )


def settled_masses(lfd, z: float) -> np.ndarray:
    r"""Gas masses [kg] per chamber at rest at compression ``z`` [m] after the valves have equalized.

    Every group of chambers joined by valves holds its mass at :math:`p_0`, :math:`T_0`, z = 0,
    at one pressure :math:`p = p_0\sum V_{i}(0)/\sum V_i(z)` (isothermal). Exact for orifice and
    linear valves; a pressure-limiting valve without leak settles within its opening pressure,
    which is not modelled (it is taken as equalizing).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = lfd.n_chambers
    ij = np.array([v.between for v in lfd.valves], int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(ij)), (ij[:, 0], ij[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    vz = np.array([float(c.volume_at(z)) for c in lfd.chambers])
    m0 = lfd.initial_masses()
    m = np.empty(n)
    for g in np.unique(label):
        k = label == g
        m[k] = m0[k].sum() * vz[k] / vz[k].sum()
    return m


def _equilibrium(car) -> float:
    from scipy.optimize import brentq

    w = car.body_weight
    if car.static_force(0.0) == w:
        return 0.0
    lo, hi = _volume_limits(car.lfd)
    g = lambda z: car.static_force(z) - w  # noqa: E731
    pts = np.linspace(lo, hi, 201)
    vals = np.array([g(z) for z in pts])
    k0 = int(np.argmin(np.abs(pts)))
    # the root nearest to z = 0 of a sign change
    cands = [k for k in range(len(pts) - 1) if np.sign(vals[k]) != np.sign(vals[k + 1])]
    if not cands:
        raise ValueError(
            f"initial pressure {car.lfd.initial_pressure / 1e5:.4g} bar cannot carry the body: the static force "
            f"ranges {vals.min() + w:.4g} N .. {vals.max() + w:.4g} N over the compressions "
            f"{lo * 1e3:.3g} mm .. {hi * 1e3:.3g} mm that keep {MIN_VOLUME_FRACTION:.0%} of every chamber volume, "
            f"but the body weighs {w:.4g} N; expected a pressure near "
            f"{car.lfd.pressure_for_load(w, car.lfd.bearing_area(0.0), car.lfd.ambient_pressure) / 1e5:.4g} bar "
            "(or leave the pressure out to level the LFD)"
        )
    k = min(cands, key=lambda k: abs(k - k0))
    return float(brentq(g, pts[k], pts[k + 1], xtol=1e-15, rtol=1e-14))


def _volume_limits(lfd):
    """Compressions [m] between which every chamber keeps MIN_VOLUME_FRACTION of its volume at z = 0."""
    from scipy.optimize import brentq

    lo, hi = -1.0, 1.0
    for c in lfd.chambers:

        def f(z, c=c):
            return c.volume_at(z) - MIN_VOLUME_FRACTION * c.volume

        for sgn in (1.0, -1.0):
            edge = sgn * 1.0
            if f(edge) < 0:
                r = brentq(f, 0.0, edge)
                if sgn > 0:
                    hi = min(hi, r)
                else:
                    lo = max(lo, r)
    return lo, hi


def require_car(car, name: str = "car"):
    """``car`` if it is a :class:`QuarterCar`; else a TypeError naming ``name``."""
    hint = (
        "read a configuration with a [vehicle] table with airspring.load_quarter_car(path)"
        if isinstance(car, (str, bytes)) or hasattr(car, "__fspath__")
        else "an LFD alone is no car: put it in one with airspring.QuarterCar(lfd, body_mass=..., ...) or "
        "load_quarter_car(path)"
    )
    return require_instance(car, name, QuarterCar, "a QuarterCar (airspring.QuarterCar)", hint)
