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

#: public name -> the module that defines it (imported on first use: ``import airspring`` stays light,
#: so the command line starts fast; ``asp.NAME`` and ``from airspring import NAME`` work as usual)
_EXPORTS = {
    "LFD": ".model",
    "SolverOptions": ".model",
    "Gas": ".physics.gas",
    "AreaTable": ".physics.geometry",
    "Chamber": ".physics.geometry",
    "VALVE_KINDS": ".physics.valves",
    "LinearValve": ".physics.valves",
    "OrificeValve": ".physics.valves",
    "PressureLimitingValve": ".physics.valves",
    "Valve": ".physics.valves",
    "register_valve_kind": ".physics.valves",
    "ELEMENT_KINDS": ".physics.elements",
    "Coulomb": ".physics.elements",
    "Damper": ".physics.elements",
    "Element": ".physics.elements",
    "Jenkins": ".physics.elements",
    "Masing": ".physics.elements",
    "Maxwell": ".physics.elements",
    "Spring": ".physics.elements",
    "register_element_kind": ".physics.elements",
    "HEAT_KINDS": ".physics.heat",
    "HeatTransfer": ".physics.heat",
    "ConstantHeatTransfer": ".physics.heat",
    "ConductionHeatTransfer": ".physics.heat",
    "Wall": ".physics.heat",
    "register_heat_kind": ".physics.heat",
    "CONTROL_KINDS": ".physics.control",
    "Controller": ".physics.control",
    "Skyhook": ".physics.control",
    "Groundhook": ".physics.control",
    "Hybrid": ".physics.control",
    "register_control_kind": ".physics.control",
    "LevelControl": ".physics.level",
    "Harmonic": ".excitation",
    "Hermite": ".excitation",
    "Sampled": ".excitation",
    "ConfigError": ".io.config",
    "build_model": ".io.config",
    "load_config": ".vehicle.config",
    "model_to_toml": ".io.config",
    "HarmonicResult": ".analysis.harmonic",
    "characterize": ".analysis.harmonic",
    "SweepResult": ".analysis.sweep",
    "sweep": ".analysis.sweep",
    "valve_area_sweep": ".analysis.sweep",
    "HistoryResult": ".analysis.history",
    "simulate": ".analysis.history",
    "CoupledResult": ".analysis.coupled",
    "mass_on_base": ".analysis.coupled",
    "ThermalBalance": ".analysis.thermal",
    "thermal_balance": ".analysis.thermal",
    "DutyResult": ".analysis.duty",
    "duty": ".analysis.duty",
    "ForceElement": ".analysis.force_element",
    "StateSpace": ".analysis.linear",
    "Zener": ".analysis.linear",
    "c0": ".analysis.linear",
    "c_inf": ".analysis.linear",
    "complex_stiffness": ".analysis.linear",
    "equivalent_conductance": ".analysis.linear",
    "relaxation_frequencies": ".analysis.linear",
    "state_space": ".analysis.linear",
    "zener": ".analysis.linear",
    "displacement_volume": ".analysis.scaling",
    "equivalent_tuning_frequency": ".analysis.linear",
    "tuning_frequency_law": ".analysis.scaling",
    "wd_max_law": ".analysis.scaling",
    "TuningPoint": ".analysis.tuning",
    "tuning_point": ".analysis.tuning",
    "read_dma": ".io.records",
    "read_record": ".io.records",
    "RecordAnalysis": ".analysis.records",
    "analyze_directory": ".analysis.records",
    "analyze_record": ".analysis.records",
    "MaxwellFit": ".identification.dma",
    "fit_maxwell": ".identification.dma",
    "MasingFit": ".identification.pleat",
    "fit_masing": ".identification.pleat",
    "CalibrationResult": ".identification.calibration",
    "calibrate": ".identification.calibration",
    "QuarterCar": ".vehicle.car",
    "FullCar": ".vehicle.full_car",
    "RideResult": ".vehicle.dynamics",
    "RideStopped": ".vehicle.dynamics",
    "ResponseResult": ".vehicle.dynamics",
    "response": ".vehicle.dynamics",
    "ride": ".vehicle.dynamics",
    "load_quarter_car": ".vehicle.config",
    "load_full_car": ".vehicle.config",
    "load_vehicle": ".vehicle.config",
    "Road": ".vehicle.road",
    "bump": ".vehicle.road",
    "iso8608": ".vehicle.road",
    "read_road": ".vehicle.road",
    "sine": ".vehicle.road",
    "write_road": ".vehicle.road",
    "weighted_rms": ".vehicle.comfort",
    "weighting": ".vehicle.comfort",
    "weighting_filter": ".vehicle.comfort",
    "DesignVariable": ".vehicle.design",
    "parse_vary": ".vehicle.design",
    "OptimizationResult": ".vehicle.optimize",
    "optimize": ".vehicle.optimize",
    "DriveResult": ".vehicle.duty",
    "drive": ".vehicle.duty",
    "SensitivityResult": ".vehicle.sensitivity",
    "sensitivity": ".vehicle.sensitivity",
}

__version__ = "0.1.0"
__all__ = [*_EXPORTS, "__version__"]


from ._exports import lazy_exports  # noqa: E402

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
