"""The LFD as an FMI 2.0 / 3.0 co-simulation FMU (pythonfmu / pythonfmu3), validated with FMPy: docs/fmu.md."""

from .builder import FMI_VERSIONS, MODEL_IDENTIFIER, build_fmu

__all__ = ["build_fmu", "MODEL_IDENTIFIER", "FMI_VERSIONS"]
