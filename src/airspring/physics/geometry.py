r"""Chamber geometry: areas as functions of the compression z, and the exact volume.

Sign convention (docs/model.md, section 1): ``z`` is the spring compression, ``z > 0`` shortens the spring.
Chamber :math:`i` has displacement area :math:`A_i(z)` with :math:`dV_i/dz = -A_i(z)`, so

.. math:: V_i(z) = V_{i0} - \int_0^z A_i(\zeta)\, d\zeta

An area may be negative (a chamber that grows on compression). Position-dependent areas
(rolling-lobe bellows) are tables interpolated linearly between knots and held constant
beyond the first and last knot; the volume is the exact integral of that interpolant.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from .._jit import compiled
from .heat import HeatTransfer, Wall

__all__ = ["AreaTable", "Chamber", "table_cumulative", "table_value", "table_slope", "table_integral"]


@dataclass(frozen=True)
class AreaTable:
    r"""An area [m^2] as a piecewise-linear function of the compression z [m].

    Parameters
    ----------
    z : sequence of float
        Strictly increasing knots [m]; a single knot means a constant area.
    value : sequence of float
        Area at the knots [m^2], same length as ``z``.

    Examples
    --------
    >>> import airspring as asp
    >>> a = asp.AreaTable([0.0, 0.1], [0.02, 0.03])      # 200 cm^2 at z = 0, 300 cm^2 at 100 mm
    >>> round(float(a.integral(0.1)), 6), round(a.slope(0.05), 6)  # m^3 (trapezoid), m
    (0.0025, 0.1)
    """

    z: np.ndarray
    value: np.ndarray
    cumulative: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        z = np.atleast_1d(np.asarray(self.z, dtype=float))
        v = np.atleast_1d(np.asarray(self.value, dtype=float))
        if z.shape != v.shape or z.ndim != 1 or len(z) == 0:
            raise ValueError(f"area table: z has {z.size} knots and value {v.size}; expected the same number (>= 1)")
        if np.any(np.diff(z) <= 0):
            raise ValueError(f"area table: z = {z.tolist()} m must be strictly increasing")
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(v))):
            raise ValueError("area table: knots and values must be finite")
        object.__setattr__(self, "z", z)
        object.__setattr__(self, "value", v)
        object.__setattr__(self, "cumulative", table_cumulative(z, v))

    @classmethod
    def constant(cls, area: float) -> "AreaTable":
        """A constant area [m^2]."""
        return cls(np.array([0.0]), np.array([float(area)]))

    def __call__(self, z):
        """Area [m^2] at compression ``z`` [m] (scalar or array)."""
        return np.interp(z, self.z, self.value)

    def integral(self, z) -> np.ndarray:
        r""":math:`\int_0^z A\, d\zeta` [m^3], exact for the interpolant (scalar or array)."""
        zz = np.asarray(z, dtype=float)
        n = len(self.z)
        buf = np.concatenate((self.z, self.value, self.cumulative))
        out = np.array([table_integral(buf, 0, n, 2 * n, n, float(q)) for q in zz.ravel()])
        return out.reshape(zz.shape) if zz.ndim else float(out[0])

    def slope(self, z: float) -> float:
        """dA/dz [m] at ``z`` (right-hand slope at a knot, 0 outside the table)."""
        if len(self.z) == 1:
            return 0.0
        k = int(np.searchsorted(self.z, z, side="right")) - 1
        if k < 0 or k >= len(self.z) - 1:
            return 0.0
        return float((self.value[k + 1] - self.value[k]) / (self.z[k + 1] - self.z[k]))


def table_cumulative(z: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Integral of the interpolant from 0 to each knot [m^3] (helper for :func:`table_integral`)."""
    out = np.empty(len(z))
    for k in range(len(z)):
        out[k] = _integral_from_scratch(z, v, z[k])
    return out


def _integral_from_scratch(z, v, x):
    # Integral of the held-linear interpolant from 0 to x, by summing exact pieces.
    if x == 0.0:
        return 0.0
    lo, hi, sign = (0.0, x, 1.0) if x > 0 else (x, 0.0, -1.0)
    pts = np.unique(np.concatenate(([lo, hi], z[(z > lo) & (z < hi)])))
    vals = np.interp(pts, z, v)
    return sign * float(np.sum(0.5 * (vals[1:] + vals[:-1]) * np.diff(pts)))


@compiled(inline="always")
def table_value(buf, oz, ov, n, x):
    """Piecewise-linear interpolation, held beyond the ends.

    The knots are ``buf[oz:oz+n]`` and the values ``buf[ov:ov+n]``: tables live in one flat
    array so that compiled callers pass them without creating views.
    """
    if n == 1 or x <= buf[oz]:
        return buf[ov]
    if x >= buf[oz + n - 1]:
        return buf[ov + n - 1]
    k = 0
    while buf[oz + k + 1] < x:
        k += 1
    w = (x - buf[oz + k]) / (buf[oz + k + 1] - buf[oz + k])
    return buf[ov + k] + w * (buf[ov + k + 1] - buf[ov + k])


@compiled(inline="always")
def table_slope(buf, oz, ov, n, x, s):
    """Derivative of :func:`table_value` at ``x``: the slope of the segment holding it, 0 where it is held.

    At a knot (and at the ends) the one-sided derivative in the direction ``s`` (> 0: towards
    larger ``x``, else smaller), as a forward difference in that direction would see it.

    Examples
    --------
    >>> import numpy as np
    >>> buf = np.array([0.0, 1.0, 3.0, 10.0, 20.0, 20.0])    # knots 0, 1, 3; values 10, 20, 20
    >>> table_slope(buf, 0, 3, 3, 0.5, 1.0), table_slope(buf, 0, 3, 3, 1.0, 1.0), table_slope(buf, 0, 3, 3, 1.0, -1.0)
    (10.0, 0.0, 10.0)
    """
    last = buf[oz + n - 1]
    if n == 1 or x < buf[oz] or x > last or (x == buf[oz] and s <= 0.0) or (x == last and s > 0.0):
        return 0.0
    k = 0
    while k < n - 2 and (buf[oz + k + 1] < x or (buf[oz + k + 1] == x and s > 0.0)):
        k += 1
    return (buf[ov + k + 1] - buf[ov + k]) / (buf[oz + k + 1] - buf[oz + k])


@compiled(inline="always")
def table_integral(buf, oz, ov, oc, n, x):
    r"""Exact :math:`\int_0^x` of the interpolant of :func:`table_value`; ``buf[oc:oc+n]`` from :func:`table_cumulative`."""
    if n == 1:
        return buf[ov] * x
    if x <= buf[oz]:
        return buf[oc] + buf[ov] * (x - buf[oz])
    if x >= buf[oz + n - 1]:
        return buf[oc + n - 1] + buf[ov + n - 1] * (x - buf[oz + n - 1])
    k = 0
    while buf[oz + k + 1] < x:
        k += 1
    z0, v0 = buf[oz + k], buf[ov + k]
    vx = v0 + (x - z0) / (buf[oz + k + 1] - z0) * (buf[ov + k + 1] - v0)
    return buf[oc + k] + 0.5 * (v0 + vx) * (x - z0)


def _is_number(value) -> bool:
    """A real number (not a bool): what a length, an area or a volume can be given as."""
    import numbers

    return isinstance(value, numbers.Real) and not isinstance(value, bool)


@dataclass(frozen=True)
class Chamber:
    r"""A chamber of compressed air: the state-carrying node of the network.

    Parameters
    ----------
    name : str
    volume : float
        Volume at z = 0, :math:`V_{i0}` [m^3], > 0.
    displacement_area : AreaTable or float
        :math:`A_i(z) = -dV_i/dz` [m^2]; negative for a chamber that grows on compression. A
        number is a constant area (:meth:`AreaTable.constant`).
    bearing_area : AreaTable or float
        :math:`A_{T,i}(z)` [m^2], the area on which the gauge pressure carries load (eq. (17));
        a number is a constant area.
    wall_area : float
        Heat-exchanging wall area :math:`A_{W,i}` [m^2], >= 0.
    heat_transfer : HeatTransfer, optional
        This chamber's heat-transfer law (:mod:`airspring.physics.heat`); None: the LFD's.
    wall : Wall, optional
        A wall that stores heat (its temperature a state); None: the wall is held at the ambient temperature.

    Examples
    --------
    >>> import airspring as asp
    >>> area = asp.AreaTable.constant(0.02)                # 200 cm^2 [m^2]
    >>> c = asp.Chamber("upper", volume=1.5e-3, displacement_area=area, bearing_area=area)
    >>> round(float(c.volume_at(0.01)) * 1e3, 6)          # V0 - A z [L]: 1.5 L - 200 cm^2 * 10 mm
    1.3
    """

    name: str
    volume: float
    displacement_area: AreaTable
    bearing_area: AreaTable
    wall_area: float = 0.0
    heat_transfer: HeatTransfer | None = None
    wall: Wall | None = None

    def __post_init__(self):
        for key in ("displacement_area", "bearing_area"):
            value = getattr(self, key)
            if _is_number(value):
                object.__setattr__(self, key, AreaTable.constant(float(value)))
            elif not isinstance(value, AreaTable):
                raise TypeError(
                    f"chamber {self.name!r}: {key} = {value!r}: expected an AreaTable or a number "
                    f"[m^2] (a constant area), got {type(value).__name__}"
                )
        for key in ("volume", "wall_area"):
            if not _is_number(getattr(self, key)):
                raise TypeError(
                    f"chamber {self.name!r}: {key} = {getattr(self, key)!r}: expected a number "
                    f"[{'m^3' if key == 'volume' else 'm^2'}], got {type(getattr(self, key)).__name__}"
                )
        if not 0 < self.volume < np.inf:
            raise ValueError(f"chamber {self.name!r}: volume = {self.volume} m^3; expected a finite value > 0")
        if not 0 <= self.wall_area < np.inf:
            raise ValueError(f"chamber {self.name!r}: wall_area = {self.wall_area} m^2; expected a finite value >= 0")
        for key, cls in (("heat_transfer", HeatTransfer), ("wall", Wall)):
            value = getattr(self, key)
            if value is not None and not isinstance(value, cls):
                raise TypeError(f"chamber {self.name!r}: {key} = {value!r}: expected a {cls.__name__} or None")

    def volume_at(self, z):
        r""":math:`V_i(z) = V_{i0} - \int_0^z A_i\,d\zeta` [m^3]."""
        return self.volume - self.displacement_area.integral(z)

    def min_volume(self, z_lo: float, z_hi: float) -> float:
        """Smallest volume [m^3] over the compression range [z_lo, z_hi] [m] (exact: V is piecewise quadratic)."""
        a = self.displacement_area
        pts = np.concatenate(([z_lo, z_hi], a.z[(a.z > z_lo) & (a.z < z_hi)]))
        # V is concave/convex per piece; its extremes lie at knots, ends or where A = 0.
        zero = []
        for k in range(len(a.z) - 1):
            v0, v1 = a.value[k], a.value[k + 1]
            if v0 * v1 < 0:
                zc = a.z[k] - v0 * (a.z[k + 1] - a.z[k]) / (v1 - v0)
                if z_lo < zc < z_hi:
                    zero.append(zc)
        pts = np.concatenate((pts, zero))
        return float(np.min(self.volume_at(pts)))
