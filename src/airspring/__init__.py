"""airspring: thermo-fluid-dynamic simulation of air spring air damping systems (LFD)."""
from .model import LFD, SolverOptions

__version__ = "0.1.0"
__all__ = ["LFD", "SolverOptions"]
