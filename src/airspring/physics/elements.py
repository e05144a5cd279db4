r"""Bellows elements in parallel with the gas force (paper sections 4, 5; Figures 7, 9; docs/model.md, section 6).

Sign convention: an element force is positive when it pushes back against compression
(``z > 0`` shortens the spring), like the gas force, so a stiffness is positive.

Every element reduces to three primitives the kernels integrate:

* a linear spring :math:`F = k z`;
* Jenkins elements (stiffness :math:`k` in series with a slider :math:`F_s`), updated exactly
  for a displacement increment, :math:`f \leftarrow \mathrm{clip}(f + k\,\Delta z, -F_s, F_s)`;
* Maxwell branches (spring :math:`c` in series with a damper :math:`d = c\tau`),
  :math:`\dot q = c\,\dot z - q/\tau`;
* viscous dampers, :math:`F = c\dot z` plus a force-velocity table :math:`F_d(\dot z)`.

**Kinds carry their own behaviour.** A kind is a frozen dataclass subclass of :class:`Element`,
registered in :data:`ELEMENT_KINDS` under its configuration name with
:func:`register_element_kind`. It reaches the compiled kernels through :meth:`Element.primitives`
(a new kind from outside is any combination of the three primitives, e.g. a standard linear solid
is a spring and one Maxwell branch), and carries the SI unit of each of its keys (``units``; keys
with a default are optional in the configuration) and its small-amplitude linearization
:meth:`Element.linearized` (a :class:`LinearElement`: the stiffness of its springs and stuck
Jenkins elements and its relaxation branches), from which the linear theory builds the
complex stiffness :math:`K(f)` of the bellows.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 6.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from .._jit import compiled
from .kinds import add_kind, check_kind

__all__ = [
    "Primitives",
    "LinearElement",
    "Element",
    "Spring",
    "Jenkins",
    "Coulomb",
    "Masing",
    "Maxwell",
    "COULOMB_PRESLIP",
    "ELEMENT_KINDS",
    "register_element_kind",
    "unregister_element_kind",
    "combine",
    "linearize",
    "maxwell_storage_stiffness",
    "maxwell_loss_stiffness",
    "jenkins_dissipation",
    "jenkins_dynamic_stiffness",
    "jenkins_force",
    "jenkins_stiffness",
    "maxwell_branch_update",
]


@dataclass(frozen=True)
class Primitives:
    """What an element is made of: linear stiffness [N/m], Jenkins (k [N/m], F_s [N]), Maxwell (c [N/m], tau [s]),
    linear damping [N s/m] and force-velocity tables ((v [m/s], F [N]) pairs of arrays)."""

    stiffness: float = 0.0
    jenkins: tuple = ()
    maxwell: tuple = ()
    damping: float = 0.0
    damper_tables: tuple = ()

    def __add__(self, other: "Primitives") -> "Primitives":
        return Primitives(
            self.stiffness + other.stiffness,
            self.jenkins + other.jenkins,
            self.maxwell + other.maxwell,
            self.damping + other.damping,
            self.damper_tables + other.damper_tables,
        )

    @property
    def damping_slope(self) -> float:
        r"""Small-signal damping :math:`c + dF_d/d\dot z|_0` [N s/m] (the slope of every table at zero velocity)."""
        c = self.damping
        for v, f in self.damper_tables:
            v, f = np.asarray(v, float), np.asarray(f, float)
            k = int(np.clip(np.searchsorted(v, 0.0, side="right") - 1, 0, len(v) - 2))
            c += (f[k + 1] - f[k]) / (v[k + 1] - v[k])
        return float(c)


@dataclass(frozen=True)
class LinearElement:
    r"""Small-amplitude linearization of bellows elements: what they add to the complex stiffness.

    .. math:: K_{el}(\omega) = k + i\omega d + \sum_k c_k \frac{i\omega\tau_k}{1 + i\omega\tau_k}

    Parameters
    ----------
    stiffness : float
        :math:`k` [N/m]: springs, and Jenkins elements taken stuck (amplitude below slip, :math:`\hat z < F_s/k`).
    branches : tuple of (float, float)
        Relaxation branches :math:`(c_k` [N/m], :math:`\tau_k` [s]), one state each in the linear theory.
    damping : float
        :math:`d` [N s/m], a viscous feedthrough (small-signal slope of a damper), default 0.
    """

    stiffness: float = 0.0
    branches: tuple = ()
    damping: float = 0.0

    def __add__(self, other: "LinearElement") -> "LinearElement":
        return LinearElement(
            self.stiffness + other.stiffness, self.branches + other.branches, self.damping + other.damping
        )

    def complex_stiffness(self, frequency):
        """:math:`K_{el}` [N/m] at ``frequency`` [Hz] (scalar or array).

        Examples
        --------
        >>> LinearElement(1000.0, ((500.0, 0.01),)).complex_stiffness(0.0)
        (1000+0j)
        """
        f = np.asarray(frequency, float)
        k = self.stiffness + 2j * np.pi * f * self.damping + np.zeros(f.shape)
        for c, tau in self.branches:
            iwt = 2j * np.pi * f * tau
            k = k + c * iwt / (1.0 + iwt)
        return k if f.ndim else complex(k)


class Element(ABC):
    """A bellows element: a connector between the spring's two ends, in parallel with the gas.

    A kind carries ``kind`` (its configuration name), ``units`` (the SI unit of each field, ``""``
    for a plain number), :meth:`primitives` (how the kernels integrate it) and :meth:`linearized`.

    Examples
    --------
    >>> import airspring as asp
    >>> issubclass(asp.Spring, asp.Element), asp.Spring(1e4).kind
    (True, 'spring')
    >>> asp.Spring(1e4).linearized().complex_stiffness(1.0)        # K(f) [N/m] at 1 Hz
    (10000+0j)
    """

    kind: ClassVar[str]
    units: ClassVar[dict] = {}

    @abstractmethod
    def primitives(self) -> Primitives:
        """The springs, Jenkins elements and Maxwell branches this element is made of."""

    def linearized(self) -> LinearElement:
        """Small-amplitude contribution to :math:`K(f)`: springs and stuck Jenkins elements as a stiffness,
        Maxwell branches as relaxation branches (from :meth:`primitives`; a kind may know better)."""
        p = self.primitives()
        return LinearElement(
            float(p.stiffness + sum(k for k, _ in p.jenkins)), tuple(p.maxwell), float(getattr(p, "damping_slope", 0.0))
        )  # dampers: where primitives carry them


def _check(kind, key, values, allow_zero=False):
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    ok = (arr >= 0) if allow_zero else (arr > 0)
    if arr.size == 0 or not np.all(np.isfinite(arr) & ok):
        raise ValueError(
            f"element {kind}: {key} = {arr.tolist()}; expected "
            f"{'non-negative' if allow_zero else 'positive'} finite values"
        )
    return arr


@dataclass(frozen=True)
class Spring(Element):
    """Linear spring, :math:`F = k z`.

    Parameters
    ----------
    stiffness : float
        :math:`k` [N/m], >= 0.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.characterize(model.replace(elements=(asp.Spring(1e4),)), 1e-3, 1.0)
    >>> round(r.cdyn_elements, 6), round(r.wd_elements, 9)       # k [N/m]; a spring dissipates nothing [J]
    (10000.0, 0.0)
    """

    stiffness: float
    kind: ClassVar[str] = "spring"
    units: ClassVar[dict] = {"stiffness": "N/m"}

    def __post_init__(self):
        _check(self.kind, "stiffness", self.stiffness, allow_zero=True)

    def primitives(self):
        return Primitives(stiffness=float(self.stiffness))


@dataclass(frozen=True)
class Jenkins(Element):
    r"""Jenkins element: stiffness ``stiffness`` [N/m] in series with a slider of ``slip_force`` [N].

    It sticks truly (no velocity regularization); it slips once the spring force reaches
    :math:`\pm F_s`. Closed forms for a harmonic amplitude :math:`a > F_s/k` (docs/model.md, section 6):
    :math:`W_d = 4F_s(a - F_s/k)`, :math:`c_{dyn} = F_s/a`.

    Parameters
    ----------
    stiffness : float
        :math:`k` [N/m], > 0, of the spring in series with the slider.
    slip_force : float
        :math:`F_s` [N], >= 0, the force at which the slider slips.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.characterize(model.replace(elements=(asp.Jenkins(stiffness=2e5, slip_force=20.0),)), 1e-3, 1.0)
    >>> round(r.cdyn_elements, 6), round(r.wd_elements, 6)    # F_s/a [N/m], 4 F_s (a - F_s/k) [J]
    (20000.0, 0.072)
    """

    stiffness: float
    slip_force: float
    kind: ClassVar[str] = "jenkins"
    units: ClassVar[dict] = {"stiffness": "N/m", "slip_force": "N"}

    def __post_init__(self):
        _check(self.kind, "stiffness", self.stiffness)
        _check(self.kind, "slip_force", self.slip_force, allow_zero=True)

    def primitives(self):
        return Primitives(jenkins=((float(self.stiffness), float(self.slip_force)),))


#: Default pre-slip displacement of a Coulomb element [m] when no stiffness is given.
COULOMB_PRESLIP = 1e-5


@dataclass(frozen=True)
class Coulomb(Element):
    r"""Coulomb friction :math:`\pm F_c` (Figure 7), as a Jenkins element with an elastic pre-slip.

    Parameters
    ----------
    slip_force : float
        :math:`F_c` [N], > 0.
    stiffness : float, optional
        Pre-slip stiffness [N/m], > 0; None (the default): :math:`F_c / 10\,\mu m`
        (:data:`COULOMB_PRESLIP`), stiff enough to look rigid-plastic, finite so it sticks truly.

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.characterize(model.replace(elements=(asp.Coulomb(20.0),)), 1e-3, 1.0)
    >>> round(r.cdyn_elements, 6), round(r.wd_elements, 6)       # F_c/a [N/m]; 4 F_c (a - 10 um) [J]
    (20000.0, 0.0792)
    """

    slip_force: float
    stiffness: float | None = None
    kind: ClassVar[str] = "coulomb"
    units: ClassVar[dict] = {"slip_force": "N", "stiffness": "N/m"}

    def __post_init__(self):
        _check(self.kind, "slip_force", self.slip_force)
        if self.stiffness is not None:
            _check(self.kind, "stiffness", self.stiffness)

    def primitives(self):
        k = self.stiffness if self.stiffness is not None else self.slip_force / COULOMB_PRESLIP
        return Primitives(jenkins=((float(k), float(self.slip_force)),))


@dataclass(frozen=True)
class Masing(Element):
    """Masing model: Jenkins elements in parallel (amplitude-dependent hysteresis), lists of equal length.

    Parameters
    ----------
    stiffness : sequence of float
        :math:`k_j` [N/m], > 0, of each Jenkins element.
    slip_force : sequence of float
        :math:`F_{s,j}` [N], >= 0, of each Jenkins element (as many as ``stiffness``).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> masing = asp.Masing(stiffness=(2e5, 1e5), slip_force=(10.0, 20.0))
    >>> r = asp.characterize(model.replace(elements=(masing,)), 1e-3, 1.0)
    >>> round(r.cdyn_elements, 6), round(r.wd_elements, 6)       # sum F_s/a [N/m]; sum 4 F_s (a - F_s/k) [J]
    (30000.0, 0.102)
    """

    stiffness: tuple
    slip_force: tuple
    kind: ClassVar[str] = "masing"
    units: ClassVar[dict] = {"stiffness": "N/m", "slip_force": "N"}

    def __post_init__(self):
        k = _check(self.kind, "stiffness", self.stiffness)
        f = _check(self.kind, "slip_force", self.slip_force, allow_zero=True)
        if k.size != f.size:
            raise ValueError(
                f"element masing: {k.size} stiffness values but {f.size} slip_force values; "
                "expected lists of equal length"
            )
        object.__setattr__(self, "stiffness", tuple(k.tolist()))
        object.__setattr__(self, "slip_force", tuple(f.tolist()))

    def primitives(self):
        return Primitives(jenkins=tuple(zip(self.stiffness, self.slip_force)))


@dataclass(frozen=True)
class Maxwell(Element):
    r"""Generalized Maxwell model (Prony series): branches :math:`c_k`, :math:`\tau_k` in parallel with :math:`c_e`.

    .. math::
        K'(\omega) = c_e + \sum_k c_k \frac{\omega^2\tau_k^2}{1+\omega^2\tau_k^2}, \qquad
        K''(\omega) = \sum_k c_k \frac{\omega\tau_k}{1+\omega^2\tau_k^2}

    Parameters
    ----------
    stiffness : sequence of float
        Branch stiffnesses :math:`c_k` [N/m], >= 0.
    relaxation_time : sequence of float
        Relaxation times :math:`\tau_k` [s], > 0 (as many as ``stiffness``).
    elastic_stiffness : float
        :math:`c_e` [N/m], >= 0, default 0.

    Examples
    --------
    >>> import airspring as asp
    >>> mx = asp.Maxwell(stiffness=(6e3, 4e3), relaxation_time=(0.002, 0.2), elastic_stiffness=8e3)
    >>> mx.storage_stiffness([0.1, 10.0]).round(1), mx.loss_stiffness([0.1, 10.0]).round(1)   # N/m
    (array([ 8062.2, 12068.1]), array([ 502.4, 1058.6]))
    """

    stiffness: tuple
    relaxation_time: tuple
    elastic_stiffness: float = 0.0
    kind: ClassVar[str] = "maxwell"
    units: ClassVar[dict] = {"stiffness": "N/m", "relaxation_time": "s", "elastic_stiffness": "N/m"}

    def __post_init__(self):
        c = _check(self.kind, "stiffness", self.stiffness, allow_zero=True)
        tau = _check(self.kind, "relaxation_time", self.relaxation_time)
        if c.size != tau.size:
            raise ValueError(
                f"element maxwell: {c.size} stiffness values but {tau.size} relaxation_time values; "
                "expected lists of equal length"
            )
        _check(self.kind, "elastic_stiffness", self.elastic_stiffness, allow_zero=True)
        object.__setattr__(self, "stiffness", tuple(c.tolist()))
        object.__setattr__(self, "relaxation_time", tuple(tau.tolist()))

    def primitives(self):
        return Primitives(
            stiffness=float(self.elastic_stiffness), maxwell=tuple(zip(self.stiffness, self.relaxation_time))
        )

    def storage_stiffness(self, frequency):
        """:math:`K'` [N/m] at ``frequency`` [Hz]."""
        return maxwell_storage_stiffness(
            2 * np.pi * np.asarray(frequency, float),
            self.elastic_stiffness,
            np.array(self.stiffness),
            np.array(self.relaxation_time),
        )

    def loss_stiffness(self, frequency):
        """:math:`K''` [N/m] at ``frequency`` [Hz]."""
        return maxwell_loss_stiffness(
            2 * np.pi * np.asarray(frequency, float), np.array(self.stiffness), np.array(self.relaxation_time)
        )


@dataclass(frozen=True)
class Damper(Element):
    r"""Viscous damper: :math:`F = c\,\dot z + F_d(\dot z)` [N], positive when it resists compression.

    A table over :math:`\dot z \ge 0` only is taken odd-symmetric, :math:`F_d(-v) = -F_d(v)`; otherwise it
    must span both signs. Dissipative: :math:`F_d(v)\,v \ge 0`.

    Closed form for a linear damper under :math:`z = \hat z\sin\omega t`:
    :math:`W_d = \pi c\,\omega\,\hat z^2` per cycle; complex stiffness :math:`i\omega c`.

    Parameters
    ----------
    damping : float
        :math:`c` [N s/m], >= 0, default 0.
    velocity : sequence of float
        Velocities :math:`\dot z` [m/s] of the force-velocity table :math:`F_d`, strictly increasing;
        empty (the default): no table.
    force : sequence of float
        :math:`F_d` [N] at those velocities (as many), interpolated linearly and held beyond the ends.

    References
    ----------
    docs/model.md, section 6 "Bellows elements".

    Examples
    --------
    >>> import math
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> r = asp.characterize(model.replace(elements=(asp.Damper(100.0),)), 1e-3, 1.0)
    >>> round(r.wd_elements / (math.pi * 100.0 * 2 * math.pi * 1.0 * 1e-3 ** 2), 4)   # W_d / (pi c omega a^2)
    1.0
    >>> table = asp.Damper(velocity=(0.0, 0.5), force=(0.0, 40.0))          # one-sided: taken odd-symmetric
    >>> table.velocity, table.force                                          # [m/s], [N]
    ((-0.5, 0.0, 0.5), (-40.0, 0.0, 40.0))
    """

    damping: float = 0.0
    velocity: tuple = ()
    force: tuple = ()
    kind: ClassVar[str] = "damper"
    units: ClassVar[dict] = {"damping": "N*s/m", "velocity": "m/s", "force": "N"}

    def __post_init__(self):
        _check(self.kind, "damping", self.damping, allow_zero=True)
        v = np.asarray(self.velocity, float).ravel()
        f = np.asarray(self.force, float).ravel()
        if v.size != f.size:
            raise ValueError(
                f"element damper: {v.size} velocity values but {f.size} force values; expected lists of equal length"
            )
        if v.size:
            if v.size < 2 or not np.all(np.isfinite(v) & np.isfinite(f)) or np.any(np.diff(v) <= 0):
                raise ValueError(
                    f"element damper: velocity = {v.tolist()}; expected at least 2 finite, "
                    "strictly increasing velocities"
                )
            if v[0] >= 0:  # one-sided: odd-symmetric
                v, f = _odd(v, f)
            if np.any(f * v < 0):
                raise ValueError(
                    f"element damper: force = {f.tolist()} N against velocity: expected a dissipative table (F v >= 0)"
                )
        object.__setattr__(self, "velocity", tuple(v.tolist()))
        object.__setattr__(self, "force", tuple(f.tolist()))

    def primitives(self):
        tables = ((self.velocity, self.force),) if self.velocity else ()
        return Primitives(damping=float(self.damping), damper_tables=tables)


def _odd(v, f):
    """An odd-symmetric table from one over v >= 0 (a point at v = 0 must carry F = 0)."""
    if v[0] == 0.0:
        if f[0] != 0.0:
            raise ValueError(
                f"element damper: force {f[0]} N at zero velocity; expected 0 for a one-sided (odd-symmetric) table"
            )
        v, f = v[1:], f[1:]
    return np.concatenate((-v[::-1], [0.0], v)), np.concatenate((-f[::-1], [0.0], f))


def damper_dissipation(amplitude, frequency, damping):
    r"""Closed form :math:`W_d = \pi c\,\omega\,\hat z^2` [J] per cycle of a linear damper; ``frequency`` [Hz]."""
    return np.pi * damping * 2 * np.pi * np.asarray(frequency, float) * np.asarray(amplitude, float) ** 2


#: Registry: configuration ``kind`` -> element class (:func:`register_element_kind`).
ELEMENT_KINDS: dict[str, type[Element]] = {}


def register_element_kind(cls: type[Element], replace: bool = False) -> type[Element]:
    """Register an element kind under ``cls.kind`` (usable as a class decorator); returns ``cls``.

    A name another class holds is refused unless ``replace``.

    Checks that ``cls`` is a dataclass subclass of :class:`Element` with a unit for every field.

    Parameters
    ----------
    replace : bool
        Whether ``cls`` may take a element kind name that another class holds in :data:`ELEMENT_KINDS`
        (default False: a ValueError naming the holder).

    Returns
    -------
    type of Element
        ``cls`` itself, now in :data:`ELEMENT_KINDS` (a configuration's ``[[element]] kind`` or ``[bellows]`` key can name it), so that
        the function works as a class decorator.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> from typing import ClassVar
    >>> @dataclass(frozen=True)
    ... class StandardLinearSolid(Element):
    ...     static_stiffness: float
    ...     dynamic_stiffness: float
    ...     relaxation_time: float
    ...     kind: ClassVar[str] = "sls_doc"
    ...     units: ClassVar[dict] = {"static_stiffness": "N/m", "dynamic_stiffness": "N/m", "relaxation_time": "s"}
    ...     def primitives(self):
    ...         return Primitives(self.static_stiffness,
    ...                           maxwell=((self.dynamic_stiffness - self.static_stiffness, self.relaxation_time),))
    >>> register_element_kind(StandardLinearSolid).kind
    'sls_doc'
    >>> k = StandardLinearSolid(1e4, 3e4, 0.01).linearized().complex_stiffness(1e6)   # f >> 1/tau: k_d
    >>> round(k.real, 3)
    30000.0
    >>> unregister_element_kind("sls_doc")
    """
    check_kind(cls, Element, "element")
    add_kind(ELEMENT_KINDS, cls, "element", replace)
    return cls


def unregister_element_kind(kind: str) -> None:
    """Remove a kind registered with :func:`register_element_kind`."""
    ELEMENT_KINDS.pop(kind, None)


for _cls in (Spring, Coulomb, Jenkins, Masing, Maxwell, Damper):
    register_element_kind(_cls)


def combine(elements) -> Primitives:
    """Sum the primitives of elements in parallel."""
    total = Primitives()
    for e in elements:
        total = total + e.primitives()
    return total


def linearize(elements) -> LinearElement:
    """Sum the small-amplitude linearizations (:meth:`Element.linearized`) of elements in parallel.

    Examples
    --------
    >>> linearize([Spring(1000.0), Jenkins(500.0, 2.0), Maxwell((300.0,), (0.1,))])
    LinearElement(stiffness=1500.0, branches=((300.0, 0.1),), damping=0.0)
    """
    total = LinearElement()
    for e in elements:
        total = total + e.linearized()
    return total


def maxwell_storage_stiffness(omega, elastic, stiffness, tau):
    r"""Storage stiffness :math:`K'(\omega)` [N/m] of a generalized Maxwell model; ``omega`` [rad/s]."""
    w = np.asarray(omega, float)[..., None]
    wt2 = (w * tau) ** 2
    return elastic + np.sum(stiffness * wt2 / (1 + wt2), axis=-1)


def maxwell_loss_stiffness(omega, stiffness, tau):
    r"""Loss stiffness :math:`K''(\omega)` [N/m] of a generalized Maxwell model; ``omega`` [rad/s]."""
    w = np.asarray(omega, float)[..., None]
    wt = w * tau
    return np.sum(stiffness * wt / (1 + wt**2), axis=-1)


def jenkins_dissipation(amplitude, stiffness, slip_force):
    r"""Closed form :math:`W_d = 4F_s(a - F_s/k)` [J] per cycle, 0 while it sticks (:math:`a \le F_s/k`)."""
    a = np.asarray(amplitude, float)
    return np.where(a > slip_force / stiffness, 4 * slip_force * (a - slip_force / stiffness), 0.0)


def jenkins_dynamic_stiffness(amplitude, stiffness, slip_force):
    r"""Closed form :math:`c_{dyn} = F_s/a` [N/m] (slipping), :math:`k` while it sticks."""
    a = np.asarray(amplitude, float)
    return np.where(a > slip_force / stiffness, slip_force / a, stiffness)


@compiled(inline="always")
def jenkins_force(f0, z0, z, k, fs):
    r"""Force [N] of a Jenkins element at ``z`` [m] after its state ``f0`` [N] at ``z0`` [m].

    .. math:: f = \mathrm{clip}(f_0 + k (z - z_0), -F_s, F_s)

    Exact for a monotone displacement path from ``z0`` to ``z`` (docs/model.md, section 6).
    """
    f = f0 + k * (z - z0)
    if f > fs:
        return fs
    if f < -fs:
        return -fs
    return f


@compiled(inline="always")
def jenkins_stiffness(f0, z0, z, k, fs, s):
    r"""Tangent stiffness [N/m] of :func:`jenkins_force` at ``z`` in the direction ``s`` of the motion.

    .. math:: \partial f/\partial z = k \text{ while } |f_0 + k(z - z_0)| < F_s, \quad 0 \text{ while it slips}

    At the slip force itself (the start of a step, after slipping) the one-sided derivative: 0
    moving on in the slip direction, :math:`k` moving back (it sticks), as a forward difference
    in the direction ``s`` (> 0: increasing z) sees it.
    """
    f = f0 + k * (z - z0)
    if f > fs or f < -fs or (f == fs and s > 0.0) or (f == -fs and s <= 0.0):
        return 0.0
    return k


@compiled(inline="always")
def maxwell_branch_update(q, c, tau, dt, dz):
    r"""Exact update of a Maxwell branch force over a step with constant velocity (docs/model.md, section 6).

    .. math:: q \leftarrow e^{-\Delta t/\tau} q + c\,\frac{\tau}{\Delta t}(1 - e^{-\Delta t/\tau})\,\Delta z
    """
    if dt <= 0.0:
        return q + c * dz
    e = np.exp(-dt / tau)
    return e * q + c * tau / dt * (1.0 - e) * dz
