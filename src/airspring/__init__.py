"""airspring: thermo-fluid-dynamic simulation of air spring air damping systems (LFD).

One flat namespace: everything a user builds and calls is here, ``import airspring as asp``.

Conventions (docs/model.md, section 1): SI inside, all pressures absolute, ``z`` is the
compression (``z > 0`` shortens the spring), a force ``F > 0`` pushes back.

Examples
--------
The reference two-chamber LFD, built in Python (``examples/lfd_2chamber.toml`` is the same model):

>>> import airspring as asp
>>> area = asp.AreaTable.constant
>>> lfd = asp.LFD(chambers=[asp.Chamber("upper", 1.5e-3, area(0.02), area(0.02), 0.08),
...                         asp.Chamber("lower", 1.5e-3, area(-0.012), area(-0.012), 0.08)],
...               valves=[asp.OrificeValve(between=("upper", "lower"), area=4e-6)],
...               initial_pressure=9e5, ambient_pressure=1e5, heat_transfer_coefficient=20.0)
>>> round(asp.c0(lfd) * 1e-3, 2), round(asp.c_inf(lfd) * 1e-3, 2)      # N/mm, eqs. (1) and (5)
(26.88, 456.96)
>>> r = asp.characterize(lfd, amplitude=1e-3, frequency=2.0)          # periodic steady state
>>> r.converged, r.valid, round(r.cdyn * 1e-3, 1)                      # c_dyn in N/mm
(True, True, 175.6)

References
----------
.. [1] W. A. Fongue, P. F. Pelz, J. Kieserling, "The dynamic performance of air spring air damping
   systems by means of small excitations", ISMA 2012, pp. 3891-3904.
.. [2] docs/model.md of this repository: the model, its conventions and closed forms.
"""
# the model and its parts
from .model import LFD, SolverOptions
from .physics.gas import Gas
from .physics.geometry import AreaTable, Chamber
from .physics.valves import (VALVE_KINDS, LinearValve, OrificeValve, PressureLimitingValve, Valve,
                             register_valve_kind)
from .physics.elements import (ELEMENT_KINDS, Coulomb, Damper, Element, Jenkins, Masing, Maxwell, Spring,
                               register_element_kind)
from .excitation import Harmonic, Hermite, Sampled
# configuration files
from .io.config import ConfigError, build_model, load_config, model_to_toml
# analyses on the virtual test rig
from .analysis.harmonic import HarmonicResult, characterize
from .analysis.sweep import SweepResult, sweep, valve_area_sweep
from .analysis.history import HistoryResult, simulate
from .analysis.coupled import CoupledResult, mass_on_base
from .analysis.thermal import ThermalBalance, thermal_balance
from .analysis.force_element import ForceElement
# linear theory and dimensional analysis
from .analysis.linear import (StateSpace, Zener, c0, c_inf, complex_stiffness, equivalent_conductance,
                              relaxation_frequencies, state_space, zener)
from .analysis.scaling import (displacement_volume, equivalent_tuning_frequency, tuning_frequency_law,
                               wd_max_law)
from .analysis.tuning import TuningPoint, tuning_point
# measured records and identification
from .io.records import read_dma, read_record
from .analysis.records import RecordAnalysis, analyze_directory, analyze_record
from .identification.dma import MaxwellFit, fit_maxwell
from .identification.pleat import MasingFit, fit_masing
from .identification.calibration import CalibrationResult, calibrate
# the vehicle
from .car import QuarterCar
from .vehicle import RideResult, ResponseResult, load_quarter_car, response, ride
from .road import Road, bump, iso8608, read_road, sine, write_road
from .comfort import weighted_rms, weighting, weighting_filter
from .design import DesignVariable, parse_vary
from .optimize import OptimizationResult, optimize

__version__ = "0.1.0"
__all__ = [
    "LFD", "SolverOptions", "Gas", "AreaTable", "Chamber",
    "Valve", "OrificeValve", "LinearValve", "PressureLimitingValve", "VALVE_KINDS", "register_valve_kind",
    "Element", "Spring", "Coulomb", "Jenkins", "Masing", "Maxwell", "Damper", "ELEMENT_KINDS",
    "register_element_kind", "Harmonic", "Sampled", "Hermite",
    "ConfigError", "load_config", "build_model", "model_to_toml",
    "characterize", "HarmonicResult", "sweep", "valve_area_sweep", "SweepResult", "simulate", "HistoryResult",
    "mass_on_base", "CoupledResult", "thermal_balance", "ThermalBalance", "ForceElement",
    "c0", "c_inf", "zener", "Zener", "state_space", "StateSpace", "complex_stiffness", "relaxation_frequencies",
    "equivalent_conductance", "displacement_volume", "equivalent_tuning_frequency", "tuning_frequency_law",
    "wd_max_law", "tuning_point", "TuningPoint",
    "read_record", "read_dma", "analyze_record", "analyze_directory", "RecordAnalysis",
    "fit_maxwell", "MaxwellFit", "fit_masing", "MasingFit", "calibrate", "CalibrationResult",
    "QuarterCar", "load_quarter_car", "ride", "RideResult", "response", "ResponseResult",
    "Road", "iso8608", "sine", "bump", "read_road", "write_road", "weighting", "weighting_filter", "weighted_rms",
    "DesignVariable", "parse_vary", "optimize", "OptimizationResult",
    "__version__",
]
