"""airspring: thermo-fluid-dynamic simulation of air spring air damping systems (LFD).

Conventions (``../shared/design/MODEL.md``): SI inside, all pressures absolute, ``z`` is the
compression (``z > 0`` shortens the spring), a force ``F > 0`` pushes back.

Quick start::

    import airspring as asp
    model = asp.load_config("examples/lfd_2chamber.toml")
    r = asp.characterize(model, amplitude=1e-3, frequency=2.0)   # periodic steady state
    s = asp.sweep(model, [1e-3, 2e-3, 3e-3], [0.1, 1.0, 10.0])    # a DataFrame in s.table
"""
from .analysis.harmonic import HarmonicResult, characterize
from .analysis.history import simulate
from .analysis.sweep import SweepResult, sweep
from .excitation import Harmonic, Sampled
from .io.config import ConfigError, build_model, load_config
from .model import LFD, SolverOptions

__version__ = "0.1.0"
__all__ = ["LFD", "SolverOptions", "load_config", "build_model", "ConfigError", "characterize", "HarmonicResult",
           "sweep", "SweepResult", "simulate", "Harmonic", "Sampled", "__version__"]
