r"""What the FMU of an LFD does, independent of the FMI version: variables, parameters, steps, state.

The slaves of :mod:`airspring.fmu.fmi2` (pythonfmu) and :mod:`airspring.fmu.fmi3` (pythonfmu3)
inherit :class:`LFDCore` and only declare the variables in their FMI version's types. The FMU
carries its configuration (``resources/lfd.toml``) and builds the model when it is
instantiated. Each ``doStep`` advances :class:`~airspring.analysis.force_element.ForceElement`
with the compiled kernels, their stiff solver and step control, from the current communication
point to the next (:meth:`~airspring.analysis.force_element.ForceElement.step_extrapolated`:
the inputs are the values at the current point, FMI semantics; the end of the step is
predicted by a cubic through the last two inputs).

Variables (SI; signs of docs/model.md: ``z > 0`` compresses the spring, ``F > 0`` pushes back):

* inputs ``z`` [m], ``zdot`` [m/s] (``inputs = "compression"``), or the displacements and
  velocities of the two attachments along the spring axis, positive from the lower attachment
  towards the upper one, ``x_top``, ``v_top``, ``x_bottom``, ``v_bottom`` [m, m/s] with
  :math:`z = z_{offset} + x_{bottom} - x_{top}` (``inputs = "attachments"``; the parameter
  ``z_offset`` [m] and the outputs ``F_top = F``, ``F_bottom = -F`` [N], the forces on the two
  attachments in the same axis);
* outputs ``F``, ``F_gas``, ``F_bellows`` [N], ``p_<chamber>`` [Pa] (absolute), ``T_<chamber>``
  [K], ``mdot_<k>`` [kg/s] (valve k, positive from its first chamber to its second);
* parameters: per orifice valve ``valve_<k>_area`` [m2] and ``valve_<k>_discharge_coefficient``
  [1], per linear valve ``valve_<k>_conductance`` [kg/(s.Pa)], per pressure-limiting valve its
  discharge coefficient, ``heat_transfer_coefficient`` [W/(m2.K)] (tunable: they may change
  between steps), ``initial_pressure`` [Pa], or ``load`` [N] with ``level_to_load`` (fixed:
  before initialization only);
* with ``area_inputs`` (``airspring fmu --area-input K``): per listed orifice valve ``K`` the input
  ``valve<K>_area`` [m2], its open area :math:`A_b` as a host's controller drives it (held over each
  communication step, FMI semantics; its start value is the configured area, and it replaces the
  tunable parameter ``valve_<K>_area``).

A parameter out of range raises ValueError naming it: pythonfmu logs the exception and returns
an error status (``fmi2Fatal`` / ``fmi3Fatal`` -- the builders turn every
Python exception into it); the host process is not harmed. An integration that fails logs an
error and makes ``doStep`` return ``Discard``.
"""

from __future__ import annotations

import base64
import contextlib
import math
import re
import sys
from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable

from .._startup import modules_hidden

__all__ = [
    "LFDCore",
    "Variable",
    "CONFIG_RESOURCE",
    "UNITS",
    "INPUT_KINDS",
    "pin_module",
    "scipy_hidden",
    "area_input_problem",
]

#: name of the configuration file in the FMU's resources
CONFIG_RESOURCE = "lfd.toml"
#: SI units of the variables and their base-unit exponents (kg, m, s, K) for modelDescription.xml
UNITS = {
    "m": (0, 1, 0, 0),
    "m/s": (0, 1, -1, 0),
    "N": (1, 1, -2, 0),
    "Pa": (1, -1, -2, 0),
    "K": (0, 0, 0, 1),
    "kg/s": (1, 0, -1, 0),
    "m2": (0, 2, 0, 0),
    "1": (0, 0, 0, 0),
    "W/(m2.K)": (1, 0, -3, -1),
    "kg/(s.Pa)": (0, 1, 1, 0),
}
#: extra references to the namespace of the FMU's script module (see :func:`pin_module`)
_PINNED: list = []


def pin_module(name: str) -> None:
    """Hold one more reference to the namespace of module ``name``.

    pythonfmu 0.7's binary releases a reference to the namespace of the FMU's script module that
    it does not own when it looks up the slave class (``findClass`` in ``PySlaveInstance.cpp``
    decrefs the borrowed ``PyModule_GetDict``): without a spare reference the namespace is freed
    after the first instantiation and the next one in the same process fails ("module has no
    attribute"), or a C host crashes. The script pins its namespace on import and every
    instantiation pins it once more, so the count never reaches zero (one list entry per
    instantiation is the cost).
    """
    module = sys.modules.get(name)
    if module is not None:
        _PINNED.append(module.__dict__)


@contextlib.contextmanager
def scipy_hidden():
    """Keep scipy out of the process while the FMU's runtime is first imported and built.

    The runtime (configuration, model, compiled kernels, :class:`~airspring.analysis.force_element.ForceElement`)
    needs numpy only, but two libraries import scipy on their own when they are imported: numba probes
    ``scipy.linalg.cython_blas`` for its ``np.dot`` (our kernels use none) and pint probes ``scipy`` for
    optional wrappers. ``scipy.linalg`` loads scipy's bundled gfortran and OpenBLAS runtimes, whose
    finalizer aborts a C host at its exit ("free(): corrupted unsorted chunks", after the results are
    complete). Inside the block ``import scipy`` raises ImportError (both probes take it as "not
    installed"); afterwards scipy is importable again, on demand. Where scipy is already loaded (a Python
    host such as FMPy) nothing changes.
    """
    with modules_hidden("scipy"):
        try:
            import numba.np.arraymath  # noqa: F401  (numba's BLAS probe runs on this import)
        except ImportError:
            pass
        yield


def _ident(name: str) -> str:
    return re.sub(r"\W", "_", str(name))


def _nonneg(v):
    return None if math.isfinite(v) and v >= 0 else "expected a finite value >= 0"


def _positive(v):
    return None if math.isfinite(v) and v > 0 else "expected a finite value > 0"


def _finite(v):
    return None if math.isfinite(v) else "expected a finite value"


@dataclass(frozen=True)
class Variable:
    """One FMU variable, in no FMI version's types: ``kind`` is input, output, tunable or fixed (parameters)."""

    name: str
    unit: str | None
    description: str
    kind: str
    getter: Callable
    setter: Callable | None = None
    boolean: bool = False


def _compression_inputs(core) -> list[Variable]:
    return [
        Variable(
            "z",
            "m",
            "compression of the spring (z > 0 shortens it), at the current communication point",
            "input",
            lambda: core._inputs["z"],
            lambda x: core._set_input("z", x),
        ),
        Variable(
            "zdot",
            "m/s",
            "rate of compression dz/dt at the current communication point",
            "input",
            lambda: core._inputs["zdot"],
            lambda x: core._set_input("zdot", x),
        ),
    ]


def _attachment_inputs(core) -> list[Variable]:
    axis = "along the spring axis, positive from the lower attachment towards the upper one"
    v = [
        Variable(
            name,
            unit,
            f"{what} of the {end} attachment {axis}, at the current communication point",
            "input",
            lambda name=name: core._inputs[name],
            lambda x, name=name: core._set_input(name, x),
        )
        for name, unit, what, end in (
            ("x_top", "m", "displacement", "upper"),
            ("v_top", "m/s", "velocity", "upper"),
            ("x_bottom", "m", "displacement", "lower"),
            ("v_bottom", "m/s", "velocity", "lower"),
        )
    ]
    v.append(
        core._parameter(
            "z_offset",
            "m",
            "compression when both attachments are at 0: z = z_offset + x_bottom - x_top",
            0.0,
            _finite,
            "fixed",
        )
    )
    v += [
        Variable("F_top", "N", f"force on the upper attachment {axis} (= F)", "output", lambda: core._out.force),
        Variable("F_bottom", "N", f"force on the lower attachment {axis} (= -F)", "output", lambda: -core._out.force),
    ]
    return v


def _compression_of_inputs(core) -> tuple:
    return core._inputs["z"], core._inputs["zdot"]


def _compression_of_attachments(core) -> tuple:
    i = core._inputs
    return core._params["z_offset"] + i["x_bottom"] - i["x_top"], i["v_bottom"] - i["v_top"]


#: how the host gives the motion (registry: name -> input names, their variables, the compression they make)
INPUT_KINDS = {
    "compression": (("z", "zdot"), _compression_inputs, _compression_of_inputs),
    "attachments": (("x_top", "v_top", "x_bottom", "v_bottom"), _attachment_inputs, _compression_of_attachments),
}


def area_input_problem(model, k) -> str | None:
    """What keeps valve ``k`` of ``model`` from having its area as an FMU input (None: nothing).

    Parameters
    ----------
    model : LFD
        The configured LFD.
    k : int
        The valve's index (0-based, in the configuration's valve order).
    """
    n = len(model.valves)
    if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < n:
        if n == 0:
            return "expected a valve index; the LFD has no valve"
        return "expected 0, the LFD's only valve" if n == 1 else f"expected a valve index from 0 to {n - 1}"
    valve = model.valves[k]
    if valve.kind != "orifice":
        return f"valve {k} is a {valve.kind!r} valve; expected an orifice valve (its area is the input)"
    if valve.area_schedule() is not None:
        return f"valve {k} follows an area schedule; expected an orifice valve with a fixed area"
    return None


class LFDCore(ABC):
    """The LFD behind an FMU: call :meth:`_setup` from the slave's ``__init__``, then declare :meth:`_variables`.

    The class attribute ``inputs`` (a key of :data:`INPUT_KINDS`) says how the host gives the motion,
    ``area_inputs`` (valve indices) which orifice valves' areas are inputs.
    """

    #: what the FMU says of itself in modelDescription.xml (both FMI versions)
    author = "airspring"
    description = "Air spring air damper (LFD) force element: z, zdot in; force and observables out"

    inputs = "compression"
    area_inputs: tuple = ()

    def _setup(self, resources) -> None:
        pin_module(type(self).__module__)
        with scipy_hidden():  # the runtime needs numpy only (scipy_hidden)
            from ..analysis.force_element import ForceElement
            from ..io.config import load_config

            self._base = load_config(Path(resources) / CONFIG_RESOURCE)
            self._fe = ForceElement(self._base)
        self._params: dict[str, float] = {}
        self._dirty, self._t0, self.level_to_load = False, 0.0, False
        names, variables, self._compression = INPUT_KINDS[self.inputs]
        self._inputs = dict.fromkeys(names, 0.0)
        for k in self.area_inputs:
            problem = area_input_problem(self._base, k)
            if problem:
                raise ValueError(f"area input {k}: {problem}")
        self._areas = {int(k): float(self._base.valves[k].area) for k in self.area_inputs}
        self._out = self._fe.output
        self._vars = variables(self) + self._area_variables() + self._io_variables() + self._parameter_variables()

    def _variables(self) -> list[Variable]:
        return self._vars

    # -- variables -----------------------------------------------------------------------------
    def _area_variables(self) -> list[Variable]:
        return [
            Variable(
                f"valve{k}_area",
                "m2",
                f"open area A_b [m2] of valve {k} (orifice), driven by the host (a controller): held over each "
                "communication step; start: the configured area",
                "input",
                lambda k=k: self._areas[k],
                lambda x, k=k: self._set_area(k, x),
            )
            for k in self._areas
        ]

    def _set_area(self, k, x):
        x = float(x)
        if not (math.isfinite(x) and x >= 0):
            raise ValueError(f"input valve{k}_area = {x:g} m2: expected a finite area >= 0; the value is not taken")
        if x != self._areas[k]:  # the host sets every input every step: an unchanged area changes nothing
            self._areas[k] = x
            self._dirty = True

    def _io_variables(self) -> list[Variable]:
        m = self._base
        v = [
            Variable(
                "F",
                "N",
                "total force (gas + bellows), positive pushing back (compressive)",
                "output",
                lambda: self._out.force,
            ),
            Variable("F_gas", "N", "gas force sum_i (p_i - p_a) A_T,i", "output", lambda: self._out.force_gas),
            Variable(
                "F_bellows",
                "N",
                "force of the bellows elements (springs, friction, Maxwell)",
                "output",
                lambda: self._out.force_elements,
            ),
        ]
        for i, name in enumerate(m.chamber_names):
            v.append(
                Variable(
                    f"p_{_ident(name)}",
                    "Pa",
                    f"absolute pressure of chamber {name!r}",
                    "output",
                    lambda i=i: self._out.pressure[i],
                )
            )
            v.append(
                Variable(
                    f"T_{_ident(name)}",
                    "K",
                    f"gas temperature of chamber {name!r}",
                    "output",
                    lambda i=i: self._out.temperature[i],
                )
            )
        for k, valve in enumerate(m.valves):
            a, b = m.chamber_names[valve.between[0]], m.chamber_names[valve.between[1]]
            v.append(
                Variable(
                    f"mdot_{k}",
                    "kg/s",
                    f"mass flow through valve {k} ({valve.kind}), positive from {a!r} to {b!r}",
                    "output",
                    lambda k=k: self._out.mass_flow[k],
                )
            )
        return v

    def _parameter(self, name, unit, description, value, check, kind="tunable") -> Variable:
        self._params[name] = float(value)

        def setter(x):
            x = float(x)
            problem = check(x)
            if problem:
                raise ValueError(f"parameter {name} = {x:g} {unit}: {problem}; the value is not taken")
            self._params[name] = x
            self._dirty = True

        return Variable(name, unit, description, kind, lambda: self._params[name], setter)

    def _parameter_variables(self) -> list[Variable]:
        m = self._base
        v = []
        for k, valve in enumerate(m.valves):
            for field, unit, what, check in (
                ("area", "m2", "open area A_b", _nonneg),
                ("discharge_coefficient", "1", "discharge coefficient alpha", _positive),
                ("conductance", "kg/(s.Pa)", "conductance G", _nonneg),
            ):
                driven = field == "area" and (valve.area_schedule() is not None or k in self._areas)
                if hasattr(valve, field) and not driven:
                    v.append(
                        self._parameter(
                            f"valve_{k}_{field}",
                            unit,
                            f"valve {k} ({valve.kind}): {what}",
                            getattr(valve, field),
                            check,
                        )
                    )
        v.append(
            self._parameter(
                "heat_transfer_coefficient",
                "W/(m2.K)",
                "wall heat-transfer coefficient h of every chamber",
                m.heat_transfer_coefficient,
                _nonneg,
            )
        )
        v.append(
            self._parameter(
                "initial_pressure",
                "Pa",
                "absolute pressure of every chamber at rest at z = 0 (unless level_to_load)",
                m.initial_pressure,
                _positive,
                "fixed",
            )
        )
        v.append(
            self._parameter(
                "load",
                "N",
                "static load carried at z = 0; sets the initial pressure when level_to_load",
                m.static_force(0.0),
                _finite,
                "fixed",
            )
        )
        v.append(
            Variable(
                "level_to_load",
                None,
                "true: initial pressure p0 = p_a + load / A_T(0) (load levelling)",
                "fixed",
                lambda: self.level_to_load,
                lambda x: setattr(self, "level_to_load", bool(x)),
                boolean=True,
            )
        )
        return v

    def _set_input(self, name, x):
        x = float(x)
        if not math.isfinite(x):
            raise ValueError(f"input {name} = {x}: expected a finite value")
        self._inputs[name] = x

    @abstractmethod
    def _log_error(self, msg: str) -> None:
        """Log ``msg`` with the error status of the slave's FMI version (the slave defines it)."""

    # -- the model with the parameters -----------------------------------------------------------
    def _model(self):
        m, p = self._base, self._params
        valves = []
        for k, v in enumerate(m.valves):
            changes = {
                f: p[f"valve_{k}_{f}"]
                for f in ("area", "discharge_coefficient", "conductance")
                if f"valve_{k}_{f}" in p
            }
            if k in self._areas:
                changes["area"] = self._areas[k]
            valves.append(replace(v, **changes))
        p0 = p["initial_pressure"]
        if self.level_to_load:
            p0 = m.pressure_for_load(p["load"], m.bearing_area(0.0), m.ambient_pressure)
        return m.replace(valves=valves, heat_transfer_coefficient=p["heat_transfer_coefficient"], initial_pressure=p0)

    # -- the steps -------------------------------------------------------------------------------
    def _start(self, start_time: float) -> None:
        self._t0 = float(start_time)

    def _initialize(self) -> None:
        from ..analysis.force_element import ForceElement

        z, zdot = self._compression(self)
        self._fe = ForceElement(self._model(), z0=z, zdot0=zdot, t0=self._t0)
        self._out, self._dirty = self._fe.output, False

    def _step(self, current_time: float, step_size: float) -> bool:
        from ..analysis.force_element import IntegrationError

        fe = self._fe
        if abs(current_time - fe.time) > 1e-9 * max(1.0, abs(current_time)):
            self._log_error(
                f"doStep at t = {current_time:.9g} s, but the FMU is at t = {fe.time:.9g} s; expected "
                f"consecutive steps (or a state set with SetFMUState)"
            )
            return False
        try:
            if self._dirty:
                fe.set_model(self._model())
                self._dirty = False
            self._out = fe.step_extrapolated(fe.time + step_size, *self._compression(self))
        except (IntegrationError, ValueError) as exc:
            self._log_error(f"doStep from t = {current_time:.9g} s by {step_size:.6g} s failed: {exc}")
            return False
        return True

    # -- state ---------------------------------------------------------------------------------
    def _get_fmu_state(self):
        return {
            "fe": base64.b64encode(self._fe.to_bytes()).decode("ascii"),
            "params": dict(self._params),
            "level_to_load": bool(self.level_to_load),
            "inputs": dict(self._inputs),
            "areas": {str(k): a for k, a in self._areas.items()},
            "dirty": self._dirty,
        }

    def _set_fmu_state(self, state):
        params = dict(state["params"])
        areas = {int(k): float(a) for k, a in state.get("areas", {}).items()}
        changed = (
            params != self._params or areas != self._areas or bool(state["level_to_load"]) != bool(self.level_to_load)
        )
        self._params, self._areas, self.level_to_load = params, areas, bool(state["level_to_load"])
        self._inputs, self._dirty = {k: float(x) for k, x in state["inputs"].items()}, bool(state["dirty"])
        if changed:
            self._fe.set_model(self._model())
        fe = self._fe
        fe.restore(fe.from_bytes(base64.b64decode(state["fe"])))
        self._out = fe.output
