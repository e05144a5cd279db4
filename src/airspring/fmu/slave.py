r"""The FMI 2.0 co-simulation slave of an LFD (pythonfmu): a force element for a host's master.

The FMU carries its configuration (``resources/lfd.toml``) and builds the model when it is
instantiated. Each ``doStep`` advances :class:`~airspring.analysis.force_element.ForceElement`
with the compiled kernels, their stiff solver and step control, from the current communication
point to the next (:meth:`~airspring.analysis.force_element.ForceElement.step_extrapolated`:
the inputs are the values at the current point, FMI semantics; the end of the step is
predicted by a cubic through the last two inputs).

Variables (SI; signs of docs/model.md: ``z > 0`` compresses the spring, ``F > 0`` pushes back):

* inputs ``z`` [m], ``zdot`` [m/s];
* outputs ``F``, ``F_gas``, ``F_bellows`` [N], ``p_<chamber>`` [Pa] (absolute), ``T_<chamber>``
  [K], ``mdot_<k>`` [kg/s] (valve k, positive from its first chamber to its second);
* parameters: per orifice valve ``valve_<k>_area`` [m2] and ``valve_<k>_discharge_coefficient``
  [1], per linear valve ``valve_<k>_conductance`` [kg/(s.Pa)], per pressure-limiting valve its
  discharge coefficient, ``heat_transfer_coefficient`` [W/(m2.K)] (tunable: they may change
  between steps), ``initial_pressure`` [Pa], or ``load`` [N] with ``level_to_load`` (fixed:
  before initialization only).

A parameter out of range raises ValueError naming it: pythonfmu logs the message and returns
an error status (``fmi2Fatal`` -- pythonfmu turns every Python exception into it); the host
process is not harmed. An integration that fails logs an error and makes ``doStep`` return
``fmi2Discard``.
"""
from __future__ import annotations

import base64
import re
import sys
from dataclasses import replace
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status
from pythonfmu.default_experiment import DefaultExperiment

__all__ = ["LFDSlave", "CONFIG_RESOURCE", "UNITS"]

#: name of the configuration file in the FMU's resources
CONFIG_RESOURCE = "lfd.toml"
#: SI units of the variables and their base-unit exponents (kg, m, s, K) for modelDescription.xml
UNITS = {"m": (0, 1, 0, 0), "m/s": (0, 1, -1, 0), "N": (1, 1, -2, 0), "Pa": (1, -1, -2, 0), "K": (0, 0, 0, 1),
         "kg/s": (1, 0, -1, 0), "m2": (0, 2, 0, 0), "1": (0, 0, 0, 0), "W/(m2.K)": (1, 0, -3, -1),
         "kg/(s.Pa)": (0, 1, 1, 0)}


#: extra references to the namespace of the FMU's script module (see :func:`pin_module`)
_PINNED: list = []


def pin_module(name: str) -> None:
    """Hold one more reference to the namespace of module ``name``.

    pythonfmu 0.7's binary releases a reference to the namespace of the FMU's script module that
    it does not own when it looks up the slave class (``findClass`` in ``PySlaveInstance.cpp``
    decrefs the borrowed ``PyModule_GetDict``): without a spare reference the namespace is freed
    after the first instantiation and the next one in the same process fails ("module has no
    attribute"). The script pins its namespace on import and every instantiation pins it once
    more, so the count never reaches zero (one list entry per instantiation is the cost).
    """
    module = sys.modules.get(name)
    if module is not None:
        _PINNED.append(module.__dict__)


def _ident(name: str) -> str:
    return re.sub(r"\W", "_", str(name))


class LFDSlave(Fmi2Slave):
    """The LFD as an FMI 2.0 co-simulation slave (subclassed in the FMU's script, which names the model)."""

    author = "airspring"
    description = "Air spring air damper (LFD) force element: z, zdot in; force and observables out"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        pin_module(type(self).__module__)
        from ..analysis.force_element import ForceElement
        from ..io.config import load_config
        self._base = load_config(Path(self.resources) / CONFIG_RESOURCE)
        self._units, self._params, self._dirty, self._t0 = {}, {}, False, 0.0
        self.z, self.zdot = 0.0, 0.0
        self._fe = ForceElement(self._base)
        self._out = self._fe.output
        self._register_io()
        self._register_parameters()

    # -- variables -----------------------------------------------------------------------------
    def _real(self, name, unit, description, causality, getter, setter=None, variability=None):
        kw = {"causality": causality, "description": description, "getter": getter}
        if variability is not None:
            kw["variability"] = variability
        if setter is not None:
            kw["setter"] = setter
        self.register_variable(Real(name, **kw))
        self._units[name] = unit

    def _register_io(self):
        inp, out = Fmi2Causality.input, Fmi2Causality.output
        self._real("z", "m", "compression of the spring (z > 0 shortens it), at the current communication point",
                   inp, lambda: self.z, lambda v: setattr(self, "z", self._finite("z", v)))
        self._real("zdot", "m/s", "rate of compression dz/dt at the current communication point", inp,
                   lambda: self.zdot, lambda v: setattr(self, "zdot", self._finite("zdot", v)))
        self._real("F", "N", "total force (gas + bellows), positive pushing back (compressive)", out,
                   lambda: self._out.force)
        self._real("F_gas", "N", "gas force sum_i (p_i - p_a) A_T,i", out, lambda: self._out.force_gas)
        self._real("F_bellows", "N", "force of the bellows elements (springs, friction, Maxwell)", out,
                   lambda: self._out.force_elements)
        for i, name in enumerate(self._base.chamber_names):
            self._real(f"p_{_ident(name)}", "Pa", f"absolute pressure of chamber {name!r}", out,
                       lambda i=i: self._out.pressure[i])
            self._real(f"T_{_ident(name)}", "K", f"gas temperature of chamber {name!r}", out,
                       lambda i=i: self._out.temperature[i])
        names = self._base.chamber_names
        for k, v in enumerate(self._base.valves):
            a, b = names[v.between[0]], names[v.between[1]]
            self._real(f"mdot_{k}", "kg/s", f"mass flow through valve {k} ({v.kind}), positive from {a!r} to {b!r}",
                       out, lambda k=k: self._out.mass_flow[k])

    def _parameter(self, name, unit, description, value, check, variability=Fmi2Variability.tunable):
        self._params[name] = float(value)

        def setter(v, name=name, unit=unit, check=check):
            v = float(v)
            problem = check(v)
            if problem:
                msg = f"parameter {name} = {v:g} {unit}: {problem}; the value is not taken"
                self.log(msg, Fmi2Status.error)
                raise ValueError(msg)
            self._params[name] = v
            self._dirty = True

        self._real(name, unit, description, Fmi2Causality.parameter, lambda name=name: self._params[name],
                   setter, variability)

    def _register_parameters(self):
        m = self._base
        nonneg = lambda v: None if v >= 0 and v == v and v != float("inf") else "expected a finite value >= 0"  # noqa: E731
        pos = lambda v: None if v > 0 and v != float("inf") else "expected a finite value > 0"  # noqa: E731
        for k, v in enumerate(m.valves):
            for field, unit, what, check in (("area", "m2", "open area A_b", nonneg),
                                             ("discharge_coefficient", "1", "discharge coefficient alpha", pos),
                                             ("conductance", "kg/(s.Pa)", "conductance G", nonneg)):
                if hasattr(v, field) and not (field == "area" and v.area_schedule() is not None):
                    self._parameter(f"valve_{k}_{field}", unit, f"valve {k} ({v.kind}): {what}", getattr(v, field),
                                    check)
        self._parameter("heat_transfer_coefficient", "W/(m2.K)", "wall heat-transfer coefficient h of every chamber",
                        m.heat_transfer_coefficient, nonneg)
        fixed = Fmi2Variability.fixed
        self._parameter("initial_pressure", "Pa", "absolute pressure of every chamber at rest at z = 0 "
                        "(unless level_to_load)", m.initial_pressure, pos, fixed)
        self._parameter("load", "N", "static load carried at z = 0; sets the initial pressure when level_to_load",
                        m.static_force(0.0), lambda v: None if v == v and abs(v) != float("inf") else "expected a finite force",
                        fixed)
        self.level_to_load = False
        self.register_variable(Boolean("level_to_load", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       description="true: initial pressure p0 = p_a + load / A_T(0) (load levelling)"))

    @staticmethod
    def _finite(name, v):
        v = float(v)
        if v != v or abs(v) == float("inf"):
            raise ValueError(f"input {name} = {v}: expected a finite value")
        return v

    # -- the model with the parameters -----------------------------------------------------------
    def _model(self):
        m, p = self._base, self._params
        valves = []
        for k, v in enumerate(m.valves):
            changes = {f: p[f"valve_{k}_{f}"] for f in ("area", "discharge_coefficient", "conductance")
                       if f"valve_{k}_{f}" in p}
            valves.append(replace(v, **changes))
        p0 = p["initial_pressure"]
        if self.level_to_load:
            p0 = m.pressure_for_load(p["load"], m.bearing_area(0.0), m.ambient_pressure)
        return m.replace(valves=valves, heat_transfer_coefficient=p["heat_transfer_coefficient"], initial_pressure=p0)

    # -- FMI -------------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t0 = float(start_time)

    def exit_initialization_mode(self):
        from ..analysis.force_element import ForceElement
        self._fe = ForceElement(self._model(), z0=self.z, zdot0=self.zdot, t0=self._t0)
        self._out, self._dirty = self._fe.output, False

    def do_step(self, current_time, step_size):
        from ..analysis.force_element import IntegrationError
        fe = self._fe
        if abs(current_time - fe.time) > 1e-9 * max(1.0, abs(current_time)):
            self.log(f"doStep at t = {current_time:.9g} s, but the FMU is at t = {fe.time:.9g} s; expected "
                     f"consecutive steps (or a state set with fmi2SetFMUstate)", Fmi2Status.error)
            return False
        try:
            if self._dirty:
                fe.set_model(self._model())
                self._dirty = False
            self._out = fe.step_extrapolated(fe.time + step_size, self.z, self.zdot)
        except (IntegrationError, ValueError) as exc:
            self.log(f"doStep from t = {current_time:.9g} s by {step_size:.6g} s failed: {exc}", Fmi2Status.error)
            return False
        return True

    def _get_fmu_state(self):
        return {"fe": base64.b64encode(self._fe.to_bytes()).decode("ascii"), "params": dict(self._params),
                "level_to_load": bool(self.level_to_load), "z": self.z, "zdot": self.zdot, "dirty": self._dirty}

    def _set_fmu_state(self, state):
        params = dict(state["params"])
        changed = params != self._params or bool(state["level_to_load"]) != bool(self.level_to_load)
        self._params, self.level_to_load = params, bool(state["level_to_load"])
        self.z, self.zdot, self._dirty = float(state["z"]), float(state["zdot"]), bool(state["dirty"])
        if changed:
            self._fe.set_model(self._model())
        fe = self._fe
        fe.restore(fe.from_bytes(base64.b64decode(state["fe"])))
        self._out = fe.output

    # -- modelDescription.xml: units and initial unknowns ----------------------------------------
    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        units = Element("UnitDefinitions")
        for name in sorted(set(self._units.values())):
            u = SubElement(units, "Unit", {"name": name})
            exps = dict(zip(("kg", "m", "s", "K"), UNITS[name]))
            SubElement(u, "BaseUnit", {k: str(e) for k, e in exps.items() if e})
        children = list(root)
        root.insert(children.index(root.find("CoSimulation")) + 1, units)
        for sv in root.find("ModelVariables"):
            unit = self._units.get(sv.get("name"))
            if unit is not None:
                sv.find("Real").set("unit", unit)
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        if outputs is not None:
            initial = SubElement(structure, "InitialUnknowns")
            for u in outputs:
                SubElement(initial, "Unknown", {"index": u.get("index")})
        return root
