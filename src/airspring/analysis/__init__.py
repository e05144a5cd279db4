"""Analyses built on the model and the numerics: harmonic characterization, sweeps, linear theory,
dimensional analysis, and the characteristics of measured loops."""

__all__ = []
