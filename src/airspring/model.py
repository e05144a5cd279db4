r"""The LFD network: chambers (nodes) joined by valves (connectors), bellows elements in parallel.

:class:`LFD` is the one object that owns a model's data, its solver tolerances and the entry
points to simulate it. It is built from Python directly or from a configuration file
(:func:`airspring.io.config.load_config`). All values are SI and all pressures absolute.

Sign convention (docs/model.md, section 1): ``z`` is the spring compression (``z > 0`` shortens the spring);
the force ``F > 0`` pushes back; a stiffness ``dF/dz`` is positive.

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository, section 2, 5.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np

from .physics.control import Controller
from .physics.elements import Element, Primitives, combine
from .physics.gas import Gas
from .physics.geometry import Chamber
from .physics.heat import CONSTANT, ConstantHeatTransfer, HeatTransfer
from .physics.level import LevelControl
from .physics.valves import ORIFICE, Valve

__all__ = ["SolverOptions", "LFD", "METHOD_NAMES"]

#: the values of ``SolverOptions.method`` (the keys of :data:`airspring.numerics.rosenbrock.METHODS` and "auto")
METHOD_NAMES = ("auto", "rodas4", "rodas5p")


@dataclass(frozen=True)
class SolverOptions:
    """Tolerances of the time integration and of the periodic steady state.

    Parameters
    ----------
    rtol : float
        Relative tolerance of the Rosenbrock integrator [-].
    atol : float
        Absolute tolerance, relative to each state's scale at rest (mass, energy) [-].
    shooting_tol : float
        Periodic steady state: largest residual of the one-period map, relative to the state scale [-].
    max_newton : int
        Newton iterations of the shooting method before giving up (reported as not converged).
    warmup_cycles : int
        Cycles integrated from rest before the Newton iterations start.
    max_steps : int
        Steps of one integration before it gives up.
    method : str
        The Rosenbrock method (:mod:`airspring.numerics.rosenbrock`): ``"rodas4"``, ``"rodas5p"``
        or ``"auto"`` (the default): Rodas4, but Rodas5P for a ride of the quarter car, whose rough
        road makes the higher order pay (:data:`airspring.vehicle.RIDE_METHOD`, docs/engine.md).

    Examples
    --------
    >>> import airspring as asp
    >>> model = asp.load_config("examples/lfd_2chamber.toml")
    >>> model.solver.rtol, model.solver.method
    (1e-08, 'auto')
    >>> loose = model.replace(solver=asp.SolverOptions(rtol=1e-6))
    >>> r, rl = asp.characterize(model, 1e-3, 2.0), asp.characterize(loose, 1e-3, 2.0)
    >>> r.converged, rl.converged, abs(rl.cdyn / r.cdyn - 1) < 1e-4, rl.steps < r.steps
    (True, True, True, True)
    """

    rtol: float = 1e-8
    atol: float = 1e-10
    shooting_tol: float = 1e-7
    max_newton: int = 12
    warmup_cycles: int = 2
    max_steps: int = 2_000_000
    method: str = "auto"

    def __post_init__(self):
        if self.method not in METHOD_NAMES:
            close = difflib.get_close_matches(str(self.method), METHOD_NAMES, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"method = {self.method!r}: expected one of {', '.join(METHOD_NAMES)}{hint}")


@dataclass(frozen=True)
class LFD:
    r"""An n-chamber air spring air damper.

    Parameters
    ----------
    chambers : sequence of Chamber
    valves : sequence of Valve
        ``between`` may name chambers or give their indices.
    elements : sequence of Element
        Bellows elements in parallel with the gas force (sections 4, 5).
    gas : Gas
    ambient_pressure : float
        :math:`p_a` [Pa] (absolute).
    ambient_temperature : float
        :math:`T_a` [K].
    initial_pressure : float
        :math:`p_0` [Pa] (absolute) in every chamber at rest at z = 0.
    initial_temperature : float
        :math:`T_0` [K].
    heat_transfer_coefficient : float
        :math:`h` [W/(m^2 K)] of the constant heat-transfer law of every chamber wall (the default law).
    name : str
    solver : SolverOptions
    heat_transfer : HeatTransfer, optional
        The heat-transfer law of every chamber that has none of its own (:mod:`airspring.physics.heat`);
        None: :class:`~airspring.physics.heat.ConstantHeatTransfer` with ``heat_transfer_coefficient``
        (a constant law given here sets that coefficient).
    controls : sequence of Controller
        Semi-active control of orifice valves (:mod:`airspring.physics.control`): at most one controller per
        valve; its area becomes a state driven by the controller (on a mechanics with a body, a vehicle).
    level_control : LevelControl, optional
        A level controller that feeds and bleeds one chamber to hold the ride height
        (:mod:`airspring.physics.level`; on a mechanics with a body, a vehicle).

    Examples
    --------
    >>> import airspring as asp
    >>> area = asp.AreaTable.constant(0.02)                # 200 cm^2 [m^2]
    >>> lfd = asp.LFD(chambers=[asp.Chamber("a", 1.5e-3, area, area)], initial_pressure=9e5)   # 1.5 L at 9 bar
    >>> round(lfd.static_force(0.0), 6)                    # (p0 - pa) A_T [N]: 8 bar on 200 cm^2
    16000.0
    >>> round(float(lfd.initial_masses()[0]) * 1e3, 3)     # p0 V / (R T0) [g]
    16.043
    """

    chambers: Sequence[Chamber]
    valves: Sequence[Valve] = ()
    elements: Sequence[Element] = ()
    gas: Gas = field(default_factory=Gas)
    ambient_pressure: float = 1e5
    ambient_temperature: float = 293.15
    initial_pressure: float = 1e5
    initial_temperature: float = 293.15
    heat_transfer_coefficient: float = 0.0
    name: str = "LFD"
    solver: SolverOptions = field(default_factory=SolverOptions)
    heat_transfer: HeatTransfer | None = None
    controls: Sequence[Controller] = ()
    level_control: LevelControl | None = None

    def __post_init__(self):
        chambers = tuple(self.chambers)
        if not chambers:
            raise ValueError("an LFD needs at least one chamber")
        names = [c.name for c in chambers]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"chamber names must be unique; repeated: {sorted(dup)}")
        valves = []
        for v in self.valves:
            ij = tuple(self._index(b, names) for b in v.between)
            if len(ij) != 2 or ij[0] == ij[1]:
                raise ValueError(f"valve between {list(v.between)}: expected two different chambers")
            v.check_gas(self.gas)  # what the valve's kind needs of the gas (e.g. laminar ratio above critical)
            valves.append(replace(v, between=ij))
        object.__setattr__(self, "chambers", chambers)
        object.__setattr__(self, "valves", tuple(valves))
        object.__setattr__(self, "elements", tuple(self.elements))
        for key in ("ambient_pressure", "ambient_temperature", "initial_pressure", "initial_temperature"):
            if not 0 < getattr(self, key) < np.inf:
                raise ValueError(f"{key} = {getattr(self, key)}: expected a positive finite absolute value (SI)")
        if not 0 <= self.heat_transfer_coefficient < np.inf:
            raise ValueError(
                f"heat_transfer_coefficient = {self.heat_transfer_coefficient}: expected a finite value >= 0"
            )
        if isinstance(self.heat_transfer, ConstantHeatTransfer):
            object.__setattr__(self, "heat_transfer_coefficient", float(self.heat_transfer.coefficient))
            object.__setattr__(self, "heat_transfer", None)
        elif self.heat_transfer is not None and not isinstance(self.heat_transfer, HeatTransfer):
            raise TypeError(
                f"heat_transfer = {self.heat_transfer!r}: expected a HeatTransfer (airspring.physics.heat) or None"
            )
        object.__setattr__(self, "controls", self._check_controls(tuple(self.controls)))
        lc = self.level_control
        if lc is not None and not isinstance(lc, LevelControl):
            raise TypeError(f"level_control = {lc!r}: expected a LevelControl (airspring.physics.level) or None")
        if lc is not None and not lc.chamber < len(chambers):
            raise ValueError(
                f"level_control chamber = {lc.chamber}: expected a chamber's index, 0 to {len(chambers) - 1}"
            )

    def _check_controls(self, controls: tuple) -> tuple:
        """Each controller drives its own orifice valve (with a fixed area: no schedule)."""
        taken: set = set()
        for c in controls:
            if not isinstance(c, Controller):
                raise TypeError(f"controls: {c!r} is not a Controller (airspring.physics.control)")
            if not 0 <= c.valve < len(self.valves):
                raise ValueError(
                    f"control valve = {c.valve}: expected the index of a valve, 0 to {len(self.valves) - 1}"
                    if self.valves
                    else f"control valve = {c.valve}: the LFD has no valve to control"
                )
            v = self.valves[c.valve]
            if v.code != ORIFICE or v.area_schedule() is not None:
                raise ValueError(
                    f"control valve = {c.valve}: valve {c.valve} is a {v.kind!r} valve"
                    f"{' with an area schedule' if v.code == ORIFICE else ''}; expected an orifice "
                    "valve with a fixed area (its area is what the controller drives)"
                )
            if c.valve in taken:
                raise ValueError(f"control valve = {c.valve}: driven by two controllers; expected one per valve")
            taken.add(c.valve)
        return controls

    @staticmethod
    def _index(b, names):
        if isinstance(b, (int, np.integer)):
            if not 0 <= b < len(names):
                raise ValueError(f"valve names chamber index {b}; there are {len(names)} chambers")
            return int(b)
        if b not in names:
            close = difflib.get_close_matches(str(b), names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"valve between: unknown chamber {b!r} (chambers: {names}){hint}")
        return names.index(b)

    def at_speed(self, speed: float) -> "LFD":
        """This LFD with every wall's outer coefficient at the driving speed ``speed`` [m/s]
        (:meth:`~airspring.physics.heat.Wall.at_speed`; itself where no wall has a speed table).

        Parameters
        ----------
        speed : float
            [m/s].
        """
        if not any(c.wall is not None and c.wall.outer_speeds for c in self.chambers):
            return self
        chambers = [c if c.wall is None else replace(c, wall=c.wall.at_speed(speed)) for c in self.chambers]
        return replace(self, chambers=chambers)

    # -- derived quantities ------------------------------------------------------------------
    @property
    def n_chambers(self) -> int:
        return len(self.chambers)

    @property
    def chamber_names(self) -> list[str]:
        return [c.name for c in self.chambers]

    def heat_law(self, i: int) -> HeatTransfer:
        """The heat-transfer law of chamber ``i``: its own, else the LFD's, else the constant coefficient."""
        own = self.chambers[i].heat_transfer
        if own is not None:
            return own
        return (
            self.heat_transfer
            if self.heat_transfer is not None
            else ConstantHeatTransfer(self.heat_transfer_coefficient)
        )

    def chamber_heat_conductances(self) -> np.ndarray:
        r"""Steady heat flow per kelvin [W/K] from each chamber's gas to the ambient (at z = 0).

        The law's :math:`H_i(0)`, in series with its wall's :math:`h_o A_o` where the wall stores heat.
        """
        out = np.zeros(self.n_chambers)
        for i, c in enumerate(self.chambers):
            g = self.heat_law(i).steady_conductance(c.volume, c.wall_area)
            if c.wall is not None:
                g = c.wall.in_series(g, c.wall_area)
            out[i] = g
        return out

    def heat_conductance(self) -> float:
        """Steady heat flow per kelvin [W/K] from the gas to the ambient, summed over the chambers."""
        return float(self.chamber_heat_conductances().sum())

    @property
    def exchanges_heat(self) -> bool:
        """Whether any chamber exchanges heat with the ambient (:meth:`heat_conductance` > 0)."""
        return self.heat_conductance() > 0.0

    @property
    def wall_chambers(self) -> tuple:
        """Indices of the chambers whose wall stores heat (its temperature a state)."""
        return tuple(i for i, c in enumerate(self.chambers) if c.wall is not None)

    @property
    def heat_laws_constant(self) -> bool:
        """Whether every chamber has the constant law and a wall held at ambient (the paper's model)."""
        return all(self.heat_law(i).code == CONSTANT and c.wall is None for i, c in enumerate(self.chambers))

    @property
    def primitives(self) -> Primitives:
        """Springs, Jenkins elements and Maxwell branches of all bellows elements together."""
        return combine(self.elements)

    def bearing_area(self, z: float = 0.0) -> float:
        r""":math:`A_T(z) = \sum_i A_{T,i}(z)` [m^2] (eq. (2))."""
        return float(sum(c.bearing_area(z) for c in self.chambers))

    def static_force(self, z: float = 0.0) -> float:
        r"""Gas force at rest at ``z`` [m] after isothermal settling, :math:`\sum_i (p_i - p_a) A_{T,i}(z)` [N] (eq. (17)).

        At z = 0 every chamber holds :math:`p_0`; elsewhere each chamber has kept its mass and
        the initial temperature (slow, isothermal preload).
        """
        p = self.rest_pressures(z)
        return float(sum((pi - self.ambient_pressure) * c.bearing_area(z) for pi, c in zip(p, self.chambers)))

    def rest_pressures(self, z: float = 0.0) -> np.ndarray:
        """Chamber pressures [Pa] at rest at ``z`` [m], isothermal from :math:`p_0` at z = 0."""
        v0 = np.array([c.volume for c in self.chambers])
        vz = np.array([c.volume_at(z) for c in self.chambers])
        return self.initial_pressure * v0 / vz

    def initial_masses(self) -> np.ndarray:
        """Mass of gas [kg] in each chamber at :math:`p_0`, :math:`T_0`, z = 0."""
        v0 = np.array([c.volume for c in self.chambers])
        return self.initial_pressure * v0 / (self.gas.gas_constant * self.initial_temperature)

    def check_stroke(self, z_lo: float, z_hi: float) -> None:
        """Raise ValueError if a chamber volume reaches zero for compressions in [z_lo, z_hi] [m]."""
        for c in self.chambers:
            vmin = c.min_volume(z_lo, z_hi)
            if not vmin > 0:
                raise ValueError(
                    f"chamber {c.name!r}: volume reaches {vmin * 1e3:.4g} L inside the excitation range "
                    f"z = {z_lo * 1e3:.4g} mm .. {z_hi * 1e3:.4g} mm; expected a positive volume "
                    f"(reduce the amplitude or offset, or enlarge the chamber)"
                )

    def replace(self, **changes) -> "LFD":
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)

    @staticmethod
    def pressure_for_load(load: float, bearing_area: float, ambient_pressure: float) -> float:
        r"""Load levelling: the absolute pressure that carries ``load`` [N] at z = 0.

        .. math:: p_0 = p_a + F_0 / A_T(0)
        """
        if bearing_area == 0:
            raise ValueError("load levelling needs a non-zero total bearing area at z = 0")
        p0 = ambient_pressure + load / bearing_area
        if not p0 > 0:
            raise ValueError(f"load {load} N needs an absolute pressure {p0} Pa <= 0; expected a positive pressure")
        return p0
