"""The FMI 2.0 co-simulation slave of an LFD (pythonfmu 0.7): :class:`~airspring.fmu.core.LFDCore` in FMI 2 types."""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status

from .core import UNITS, LFDCore, pin_module

__all__ = ["LFDSlave", "pin_module"]

_KINDS = {
    "input": (Fmi2Causality.input, None),
    "output": (Fmi2Causality.output, None),
    "tunable": (Fmi2Causality.parameter, Fmi2Variability.tunable),
    "fixed": (Fmi2Causality.parameter, Fmi2Variability.fixed),
}


class LFDSlave(LFDCore, Fmi2Slave):
    """The LFD as an FMI 2.0 co-simulation slave (subclassed in the FMU's script, which names the model)."""

    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._setup(self.resources)
        self._units = {}
        for v in self._variables():
            causality, variability = _KINDS[v.kind]
            kw = {"causality": causality, "description": v.description, "getter": v.getter}
            if variability is not None:
                kw["variability"] = variability
            if v.setter is not None:
                kw["setter"] = v.setter
            self.register_variable((Boolean if v.boolean else Real)(v.name, **kw))
            if v.unit is not None:
                self._units[v.name] = v.unit

    def _log_error(self, msg: str) -> None:
        self.log(msg, Fmi2Status.error)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start(start_time)

    def exit_initialization_mode(self):
        self._initialize()

    def do_step(self, current_time, step_size):
        return self._step(current_time, step_size)

    def to_xml(self, model_options=None) -> Element:
        """pythonfmu's model description plus units (``UnitDefinitions``) and ``InitialUnknowns`` (the outputs)."""
        root = super().to_xml({} if model_options is None else model_options)
        units = Element("UnitDefinitions")
        for name in sorted(set(self._units.values())):
            u = SubElement(units, "Unit", {"name": name})
            exps = dict(zip(("kg", "m", "s", "K"), UNITS[name]))
            SubElement(u, "BaseUnit", {k: str(e) for k, e in exps.items() if e})
        root.insert(list(root).index(root.find("CoSimulation")) + 1, units)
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
