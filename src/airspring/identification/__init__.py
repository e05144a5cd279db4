"""Identification of the bellows: generalized Maxwell model from a DMA, Masing model from pleat tests."""

from .dma import MaxwellFit, fit_maxwell, fit_maxwell_record
from .pleat import MasingFit, fit_masing, harmonic_loop

__all__ = ["MaxwellFit", "fit_maxwell", "fit_maxwell_record", "MasingFit", "fit_masing", "harmonic_loop"]
