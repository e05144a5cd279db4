r"""Pluggable mechanics: how the struts' compressions come about (prescribed, mass on base, quarter car, multibody).

A system is one mechanics carrying one or more struts (:mod:`airspring.numerics.blocks`). Each
mechanics is one module of this package that declares, in one place,

* ``NAME``, ``CODE`` (its integer mode in compiled code), ``STATES`` (``(name, kind)`` pairs,
  kind ``"position"`` or ``"velocity"``, which sets the state's scale), ``FLOATS`` (the names of
  its parameters in its float block, SI), ``DEFAULTS``, ``QUADRATURES`` and ``OUTPUTS`` (names
  of extra quadrature states and output columns), ``STRUTS`` (how many struts it carries) and
  ``validate(params)``; a mechanics whose states and struts follow from its parameters (the
  multibody vehicle) gives ``build(spec, **params)`` returning its :class:`MechanicsBlock` instead;
* compiled functions with one signature for all mechanics (``s`` a strut's index, ``ip`` the
  packed integers, whose :func:`~airspring.numerics.header.mechanics_offsets` give the mechanics'
  spans of the state vector, of the quadratures and of the float and integer blocks):

  - ``compression(s, t, y, f, ip) -> (z_s, zdot_s)``;
  - ``rhs(t, y, f, ip, dydt)``: its states' rates and its quadratures' rates, with the generalized
    forces *without* the struts' in the velocities' rows; ``add_force(s, force, f, ip, dydt)`` adds
    strut ``s``'s force there, and ``finish(t, y, f, ip, dydt)`` turns the forces into
    accelerations (so that one strut gives bit for bit the sums a hand-written right-hand side gives);
  - ``force_partial(s, c, dF, f, ip, jac)`` (how :math:`\partial F_s/\partial y_c` enters its rows) and
    ``force_rate(s, dFdt, f, ip, fx)`` (how an explicit time rate of :math:`F_s` enters them);
  - ``signs(t, y, f, ip, sgn)`` (directions of the finite-difference Jacobian columns of its states,
    returns the one of time) and ``output(t, y, f, ip, row, k)`` (its outputs into ``row[k:]``; the
    struts' outputs are already in the row, :func:`~airspring.numerics.header.strut_output`);
* optionally, for an analytic Jacobian, ``compression_gradient(s, k, t, y, f, ip)`` (the partials
  :math:`(\partial z_s/\partial y_k, \partial\dot z_s/\partial y_k)` by its state ``k``) and
  ``compression_rate(s, t, y, f, ip)`` (the explicit :math:`(\partial z_s/\partial t, \partial\dot z_s/\partial t)`),
  both or neither, with ``own_jacobian(t, y, f, ip, jac)`` and ``own_time_partial(t, y, f, ip, fx)``
  (what its rows depend on other than through the struts' forces; default nothing), and
  ``turning_floor(s, atol, f, ip)`` (the noise of :math:`\dot z_s`, default the absolute tolerance
  of its second state), and ``velocities(s, t, y, f, ip)`` (the measured body and wheel velocities
  :math:`(v_b, v_w)` [m/s], upward positive, at strut ``s``: what a valve controller switches on,
  :mod:`airspring.physics.control`; a mechanics without it refuses a controller). The kernels then form the mechanical columns and :math:`\partial f/\partial t`
  by the chain rule from each strut's partials by its z and zdot
  (:func:`airspring.numerics.kernels.system_jacobian`); without them its columns and
  :math:`\partial f/\partial t` are differenced. The defaults are in ``_defaults.py``.

Everything else is generated from these declarations: the packed layout and state scales
(:meth:`MechanicsSpec.block`, used by :func:`airspring.numerics.kernels.pack_system` and
:func:`airspring.numerics.solve.state_scales`) and the compiled dispatcher on the integer mode
(``_dispatch.py``, written by :func:`generate_dispatcher`; numba cannot take Python objects,
so the dispatch is an ``if`` chain on ``ip[SYS_MODE]`` in compiled code). A new compiled mechanics
is one new module listed in :data:`MODULES`, then ``python -m airspring.numerics.mechanics``
regenerates the dispatcher (a test checks it is current). A new *vehicle* (a half car, a rail
bogie) needs no code: it is a :class:`~airspring.numerics.mechanics.multibody.Multibody` built
from outside the package (docs/kinds.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

from ..._jit import compiled
from . import _defaults, mass_on_base, multibody, prescribed, quarter_car

__all__ = [
    "MechanicsSpec",
    "MechanicsBlock",
    "MODULES",
    "MECHANICS",
    "spec",
    "generate_dispatcher",
    "dispatch_namespace",
]

#: the mechanics modules, in the order of their codes
MODULES = (prescribed, mass_on_base, quarter_car, multibody)
#: compiled entry points every mechanics module provides (dispatched on the mode)
FUNCTIONS = {
    "compression": "s, t, y, f, ip",
    "rhs": "t, y, f, ip, dydt",
    "add_force": "s, force, f, ip, dydt",
    "finish": "t, y, f, ip, dydt",
    "force_partial": "s, c, dF, f, ip, jac",
    "force_rate": "s, dFdt, f, ip, fx",
    "signs": "t, y, f, ip, sgn",
    "output": "t, y, f, ip, row, k",
    "analytic": "ip",
    "compression_gradient": "s, k, t, y, f, ip",
    "compression_rate": "s, t, y, f, ip",
    "own_jacobian": "t, y, f, ip, jac",
    "own_time_partial": "t, y, f, ip, fx",
    "turning_floor": "s, atol, f, ip",
    "velocities": "s, t, y, f, ip",
}
#: entry points a mechanics module may leave out: the default is in ``_defaults`` (``analytic`` is generated:
#: whether the module gives ``compression_gradient``)
OPTIONAL = (
    "compression_gradient",
    "compression_rate",
    "own_jacobian",
    "own_time_partial",
    "turning_floor",
    "velocities",
)
VELOCITY_SCALE_FREQUENCY = 10.0  # [Hz]: a velocity's scale is that of a motion of the length scale at 10 Hz


@dataclass(frozen=True)
class MechanicsSpec:
    """The declarations of one mechanics module (see the package docstring)."""

    name: str
    code: int
    states: tuple
    floats: tuple
    defaults: dict
    quadratures: tuple
    outputs: tuple
    struts: int
    module: object

    @property
    def n_states(self) -> int:
        return len(self.states)

    def parameters(self, **given) -> np.ndarray:
        """The float block [SI] from keyword parameters (defaults filled in, validated)."""
        unknown = set(given) - set(self.floats)
        if unknown:
            raise TypeError(
                f"mechanics {self.name!r}: unknown parameters {sorted(unknown)}; expected {list(self.floats)}"
            )
        params = {**self.defaults, **{k: float(v) for k, v in given.items()}}
        missing = [k for k in self.floats if k not in params]
        if missing:
            raise TypeError(f"mechanics {self.name!r}: missing parameters {missing}")
        self.module.validate(params)
        return np.array([params[k] for k in self.floats], float)

    def scales(self, length_scale: float) -> np.ndarray:
        """Scale of every state: positions ``length_scale`` [m], velocities its 10 Hz rate [m/s]."""
        return _scales([kind for _, kind in self.states], np.ones(len(self.states)), length_scale)

    def block(self, **given) -> "MechanicsBlock":
        """This mechanics with its parameters: what :func:`~airspring.numerics.kernels.pack_system` lays out."""
        if hasattr(self.module, "build"):
            return self.module.build(self, **given)
        return MechanicsBlock(
            self,
            self.states,
            self.quadratures,
            self.outputs,
            self.struts,
            self.parameters(**given),
            np.zeros(0, np.int64),
        )


def _scales(kinds, factors, length_scale) -> np.ndarray:
    v = 2 * np.pi * VELOCITY_SCALE_FREQUENCY * length_scale
    return np.array([(length_scale if kind == "position" else v) * k for kind, k in zip(kinds, factors)], float)


@dataclass(frozen=True)
class MechanicsBlock:
    """One mechanics with its parameters: its named states, quadratures and outputs, how many struts it carries,
    and its packed float and integer blocks (SI). ``scales``: a factor per state on the default scale of its kind."""

    spec: MechanicsSpec
    states: tuple
    quadratures: tuple
    outputs: tuple
    struts: int
    floats: np.ndarray
    ints: np.ndarray
    scales_factor: np.ndarray = None

    def __post_init__(self):
        factor = np.ones(len(self.states)) if self.scales_factor is None else self.scales_factor
        for key, value in (
            ("states", tuple(self.states)),
            ("quadratures", tuple(self.quadratures)),
            ("outputs", tuple(self.outputs)),
            ("struts", int(self.struts)),
            ("floats", np.asarray(self.floats, float)),
            ("ints", np.asarray(self.ints, np.int64)),
            ("scales_factor", np.asarray(factor, float)),
        ):
            object.__setattr__(self, key, value)

    def scales(self, length_scale: float) -> np.ndarray:
        """Scale of every state: positions ``length_scale`` [m], velocities its 10 Hz rate [m/s], times its factor."""
        return _scales([kind for _, kind in self.states], self.scales_factor, length_scale)


def _spec(mod) -> MechanicsSpec:
    if hasattr(mod, "compression_gradient") != hasattr(mod, "compression_rate"):
        raise TypeError(
            f"mechanics {mod.NAME!r}: give both compression_gradient and compression_rate "
            "(an analytic Jacobian) or neither (finite differences)"
        )
    return MechanicsSpec(
        mod.NAME,
        mod.CODE,
        tuple(mod.STATES),
        tuple(mod.FLOATS),
        dict(mod.DEFAULTS),
        tuple(mod.QUADRATURES),
        tuple(mod.OUTPUTS),
        int(mod.STRUTS),
        mod,
    )


#: code -> MechanicsSpec
MECHANICS = {mod.CODE: _spec(mod) for mod in MODULES}
assert sorted(MECHANICS) == list(range(len(MODULES))), "mechanics codes must be 0..n-1 in MODULES order"


def spec(mode) -> MechanicsSpec:
    """The :class:`MechanicsSpec` of a mode (its code or its name)."""
    if isinstance(mode, str):
        for s in MECHANICS.values():
            if s.name == mode:
                return s
        raise ValueError(f"mechanics {mode!r}: expected one of {[s.name for s in MECHANICS.values()]}")
    try:
        return MECHANICS[int(mode)]
    except KeyError:
        raise ValueError(f"mechanics mode {mode}: expected one of {sorted(MECHANICS)}") from None


def _call(mod, fn, args) -> str:
    """The expression a mode's branch of the dispatcher returns for entry point ``fn``."""
    if fn == "analytic":
        return str(hasattr(mod, "compression_gradient"))
    owner = mod.__name__.rsplit(".", 1)[1] if hasattr(mod, fn) or fn not in OPTIONAL else "_defaults"
    return f"{owner}.{fn}({args})"


def generate_dispatcher() -> str:
    """Source of ``_dispatch.py``: one compiled function per entry point, an ``if`` chain on the mode."""
    lines = [
        '"""Generated by airspring.numerics.mechanics.generate_dispatcher from MODULES: do not edit;',
        'run ``python -m airspring.numerics.mechanics`` after adding a mechanics."""',
        "from ..._jit import compiled",
        "from .._slots import SYS_MODE",
        "from . import _defaults",
    ]
    lines += [f"from . import {m.__name__.rsplit('.', 1)[1]}" for m in MODULES]
    lines += ["", "__all__ = [" + ", ".join(f'"{fn}"' for fn in FUNCTIONS) + "]"]
    for fn, args in FUNCTIONS.items():
        lines += ["", "", '@compiled(inline="always")', f"def {fn}({args}):", "    mode = ip[SYS_MODE]"]
        for m in MODULES[1:]:
            lines += [f"    if mode == {m.CODE}:", f"        return {_call(m, fn, args)}"]
        lines += [f"    return {_call(MODULES[0], fn, args)}"]
    return "\n".join(lines) + "\n"


DISPATCHER = Path(__file__).with_name("_dispatch.py")


@compiled(inline="always")
def _analytic(ip):
    return True


@compiled(inline="always")
def _differenced(ip):
    return False


def dispatch_namespace(mod) -> ModuleType:
    """The dispatcher of one mechanics module alone: a namespace with the attributes of ``_dispatch.py``, each
    the module's own entry point or the default, by the generator's rule (:func:`generate_dispatcher`).

    In place of ``_dispatch`` in a copy of the compiled kernels (:mod:`airspring.numerics._entry`), it
    compiles that mechanics only, with no ``if`` chain on the mode.
    """
    ns = ModuleType(f"{__name__}._dispatch[{mod.NAME}]")
    for fn in FUNCTIONS:
        if fn == "analytic":
            setattr(ns, fn, _analytic if hasattr(mod, "compression_gradient") else _differenced)
        else:
            setattr(ns, fn, getattr(mod if hasattr(mod, fn) or fn not in OPTIONAL else _defaults, fn))
    return ns
