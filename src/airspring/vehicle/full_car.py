r"""The full car: a body in heave, pitch and roll on four LFDs, four wheels on tires that lift off.

Coordinates (from static equilibrium, SI): body heave :math:`x` (up), pitch :math:`\theta` (nose up),
roll :math:`\varphi` (left side up), and the four wheels' heights. The body's corner points are
:math:`x + a\theta \pm (t_f/2)\varphi` at the front axle (a distance :math:`a` ahead of the centre of
gravity) and :math:`x - b\theta \pm (t_r/2)\varphi` at the rear (:math:`b = L - a`), left ``+``. Each
corner's strut is compressed by :math:`z = x_{wheel} - x_{corner}` and pushes back with its LFD's force;
a valve controller of a corner's LFD (:mod:`airspring.physics.control`) switches on that corner's body
point's and wheel's velocities, :math:`\dot x_{corner}` and :math:`\dot x_{wheel}` (one controller per
corner, each axle's LFD file giving its ``[control]``); an anti-roll bar of stiffness :math:`k` adds
:math:`k(z_{left} - z_{right})` to the left strut's force and subtracts it on the right. Each LFD is
levelled on its corner's static body load, :math:`Mgb/(2L)` at the front and :math:`Mga/(2L)` at the
rear, so that the car rests at zero. The tires lift off; the rear wheels meet the road a wheelbase later.

The car is a :class:`~airspring.numerics.mechanics.multibody.Multibody` (:meth:`FullCar.multibody`): the
kernels that run it are those of every multibody vehicle (docs/kinds.md).

References
----------
Mitschke & Wallentowitz, *Dynamik der Kraftfahrzeuge*, the full-vehicle vertical dynamics model; docs/model.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..numerics.kernels import MULTIBODY, pack_system
from ..numerics.mechanics import spec
from ..numerics.mechanics.multibody import Multibody
from ..physics.constants import STANDARD_GRAVITY
from . import parameters

if TYPE_CHECKING:
    from ..model import LFD

__all__ = ["Axle", "FullCar", "CORNERS", "DOFS", "TRACK_MODES"]

#: the corners in the order of the struts, contacts and outputs: front left, front right, rear left, rear right
CORNERS = ("fl", "fr", "rl", "rr")
#: the generalized coordinates
DOFS = ("heave", "pitch", "roll", "wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
#: how the right track follows the left under a harmonic road: the same (parallel) or in opposite phase
TRACK_MODES = ("parallel", "opposite")
#: relative tolerance of the levelled static equilibrium (each LFD's static force against its corner's load)
LEVEL_RTOL = 1e-9


@dataclass(frozen=True)
class Axle:
    """One axle of a full car: its LFD (the same design left and right), wheels and tires, track and anti-roll bar.

    Parameters
    ----------
    lfd : LFD
        The strut of each side, levelled on the corner's load.
    wheel_mass : float
        [kg] per wheel.
    tire_stiffness, tire_damping : float
        [N/m], [N s/m] per tire.
    track : float
        Distance of the left and right wheels [m].
    anti_roll_stiffness : float
        [N/m]: adds :math:`k(z_l - z_r)` to the left strut's force, subtracts it on the right.
    """

    lfd: LFD
    wheel_mass: float
    tire_stiffness: float
    track: float
    tire_damping: float = 0.0
    anti_roll_stiffness: float = 0.0

    def __post_init__(self):
        for p in parameters.AXLE:
            object.__setattr__(self, p.key, p.check(getattr(self, p.key)))


@dataclass(frozen=True)
class FullCar:
    """A full car (module docstring). Lengths [m], masses [kg], inertias [kg m^2], gravity [m/s^2].

    Parameters
    ----------
    body_mass : float
        Sprung mass :math:`M` [kg].
    pitch_inertia, roll_inertia : float
        The body's moments of inertia about the lateral and the longitudinal axis through its CG [kg m^2].
    wheelbase : float
        :math:`L` [m].
    cg_to_front_axle : float
        Distance :math:`a` [m] from the CG back to the front axle (:math:`b = L - a` to the rear one).
    front, rear : Axle
        The axles: their LFD, wheels, tires, track width and anti-roll bar.
    gravity : float
        [m/s^2].
    name : str
        What the car is called (tables, plots).

    Examples
    --------
    >>> from airspring.vehicle.config import load_full_car
    >>> car = load_full_car("examples/full_car.toml")
    >>> [round(w) for w in car.corner_loads]          # static body load per corner [N]: front, rear
    [4599, 3737]
    >>> car.multibody().dofs
    ('heave', 'pitch', 'roll', 'wheel_fl', 'wheel_fr', 'wheel_rl', 'wheel_rr')
    """

    body_mass: float
    pitch_inertia: float
    roll_inertia: float
    wheelbase: float
    cg_to_front_axle: float
    front: Axle
    rear: Axle
    gravity: float = STANDARD_GRAVITY
    name: str = field(default="full car")

    def __post_init__(self):
        for p in parameters.FULL_CAR:
            object.__setattr__(self, p.key, p.check(getattr(self, p.key)))
        if not self.cg_to_front_axle < self.wheelbase:
            raise ValueError(
                f"cg_to_front_axle = {self.cg_to_front_axle} m: the centre of gravity must lie between "
                f"the axles (0 < cg_to_front_axle < wheelbase = {self.wheelbase} m)"
            )

    @property
    def a(self) -> float:
        """Distance of the front axle ahead of the centre of gravity [m]."""
        return self.cg_to_front_axle

    @property
    def b(self) -> float:
        """Distance of the rear axle behind the centre of gravity [m]."""
        return self.wheelbase - self.cg_to_front_axle

    @property
    def corner_loads(self) -> tuple:
        """Static body load on one front and one rear corner [N]: :math:`Mgb/(2L)`, :math:`Mga/(2L)`."""
        w = self.body_mass * self.gravity
        return w * self.b / self.wheelbase / 2, w * self.a / self.wheelbase / 2

    @property
    def static_wheel_loads(self) -> np.ndarray:
        """Static tire force of each corner (fl, fr, rl, rr) [N]: corner load plus the wheel's weight."""
        f, r = self.corner_loads
        g = self.gravity
        return np.array([f + self.front.wheel_mass * g] * 2 + [r + self.rear.wheel_mass * g] * 2)

    @property
    def lfds(self) -> tuple:
        """The struts in corner order (fl, fr, rl, rr)."""
        return self.front.lfd, self.front.lfd, self.rear.lfd, self.rear.lfd

    def check_equilibrium(self) -> None:
        """ValueError unless each LFD carries its corner's load at z = 0 (it is levelled on it)."""
        for where, axle, load in (
            ("front", self.front, self.corner_loads[0]),
            ("rear", self.rear, self.corner_loads[1]),
        ):
            force = axle.lfd.static_force(0.0)
            if not abs(force - load) <= LEVEL_RTOL * load:
                raise ValueError(
                    f"vehicle.{where}.lfd: the LFD carries {force:.6g} N at z = 0, its corner's static "
                    f"body load is {load:.6g} N: the full car levels each LFD on its corner (leave the "
                    "initial pressure out of its file); a car on given pressures is not supported"
                )

    def strut_kinematics(self) -> np.ndarray:
        """:math:`G` (4 x 7): each strut's compression :math:`z = x_{wheel} - x_{corner}` in the coordinates."""
        a, b, tf, tr = self.a, self.b, self.front.track / 2, self.rear.track / 2
        G = np.zeros((4, 7))
        for k, (lever, half) in enumerate(((a, tf), (a, -tf), (-b, tr), (-b, -tr))):
            G[k, :3] = (-1.0, -lever, -half)
            G[k, 3 + k] = 1.0
        return G

    def multibody(self, delay: float = 0.0, right_sign: float = 1.0, right_track: int = 1) -> Multibody:
        """The car as a :class:`~airspring.numerics.mechanics.multibody.Multibody`.

        ``delay`` [s]: the rear contacts' road delay (wheelbase / speed); ``right_track``: the road track of the
        right wheels (1: a two-track road; 0: the left track, driven with ``right_sign`` +1 or -1).
        """
        g, G = self.gravity, self.strut_kinematics()
        K = np.zeros((7, 7))
        for axle, (left, right) in ((self.front, (0, 1)), (self.rear, (2, 3))):
            d = G[left] - G[right]
            K += axle.anti_roll_stiffness * np.outer(d, d)  # the bar: energy k (z_l - z_r)^2 / 2
        mf, mr = self.front.wheel_mass, self.rear.wheel_mass
        axles = (self.front, self.front, self.rear, self.rear)
        return Multibody(
            dofs=DOFS,
            mass=np.array([self.body_mass, self.pitch_inertia, self.roll_inertia, mf, mf, mr, mr]),
            struts=G,
            contacts=np.hstack([np.zeros((4, 3)), np.eye(4)]),
            preload=self.static_wheel_loads,
            contact_stiffness=np.array([a.tire_stiffness for a in axles]),
            contact_damping=np.array([a.tire_damping for a in axles]),
            stiffness=K,
            load=np.array([-self.body_mass * g, 0.0, 0.0, -mf * g, -mf * g, -mr * g, -mr * g]),
            track=np.array([0, right_track, 0, right_track]),
            delay=np.array([0.0, 0.0, delay, delay]),
            sign=np.array([1.0, right_sign, 1.0, right_sign]),
            lengths=np.array([1.0, self.wheelbase / 2, self.front.track / 2, 1.0, 1.0, 1.0, 1.0]),
            contact_names=CORNERS,
            strut_names=CORNERS,
            strut_body=-np.hstack([G[:, :3], np.zeros((4, 4))]),  # the corner x + lever theta + half phi
            strut_wheel=np.hstack([np.zeros((4, 3)), np.eye(4)]),
        )

    def pack(self, excitation, delay: float = 0.0, right_sign: float = 1.0, right_track: int = 1):
        """The packed :class:`~airspring.numerics.kernels.System` of this car on a road excitation (the left track
        first; :meth:`multibody` for the other arguments)."""
        return pack_system(
            self.lfds, excitation, spec(MULTIBODY).block(system=self.multibody(delay, right_sign, right_track))
        )
