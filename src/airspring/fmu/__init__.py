"""The LFD as an FMI co-simulation FMU (pythonfmu), validated with FMPy: docs/fmu.md."""
from .builder import MODEL_IDENTIFIER, build_fmu

__all__ = ["build_fmu", "MODEL_IDENTIFIER"]
