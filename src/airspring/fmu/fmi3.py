"""The FMI 3.0 co-simulation slave of an LFD (pythonfmu3): :class:`~airspring.fmu.core.LFDCore` in FMI 3 types."""

from __future__ import annotations

from pythonfmu3 import Boolean, Float64, Fmi3Causality, Fmi3Slave, Fmi3Variability
from pythonfmu3.default_experiment import DefaultExperiment
from pythonfmu3.enums import Fmi3Status
from pythonfmu3.unit import Unit

from .core import UNITS, LFDCore, pin_module

__all__ = ["LFDSlave3", "pin_module"]

_KINDS = {
    "input": (Fmi3Causality.input, Fmi3Variability.continuous),
    "output": (Fmi3Causality.output, Fmi3Variability.continuous),
    "tunable": (Fmi3Causality.parameter, Fmi3Variability.tunable),
    "fixed": (Fmi3Causality.parameter, Fmi3Variability.fixed),
}


class LFDSlave3(LFDCore, Fmi3Slave):
    """The LFD as an FMI 3.0 co-simulation slave (subclassed in the FMU's script, which names the model)."""

    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._setup(self.resources)
        self.time = 0.0
        used = sorted({v.unit for v in self._variables() if v.unit is not None})
        self.register_units([Unit(u, **{k: e for k, e in zip(("kg", "m", "s", "K"), UNITS[u]) if e}) for u in used])
        self.register_variable(
            Float64(
                "time",
                causality=Fmi3Causality.independent,
                variability=Fmi3Variability.continuous,
                description="simulation time",
                unit="s",
                getter=lambda: self.time,
            )
        )
        self.register_units([Unit("s", s=1)])
        for v in self._variables():
            causality, variability = _KINDS[v.kind]
            kw = {"causality": causality, "variability": variability, "description": v.description, "getter": v.getter}
            if v.setter is not None:
                kw["setter"] = v.setter
            if v.boolean:
                self.register_variable(Boolean(v.name, **kw))
            else:
                self.register_variable(Float64(v.name, unit=v.unit, **kw))

    def _log_error(self, msg: str) -> None:
        self.log(msg, Fmi3Status.error)

    def enter_initialization_mode(self):
        self._start(self.time)

    def exit_initialization_mode(self):
        self._initialize()

    def do_step(self, current_time, step_size):
        ok = self._step(current_time, step_size)
        self.time = self._fe.time
        return ok
