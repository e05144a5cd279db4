"""Physical laws and the components of an LFD network, in SI units.

Layer 1 of the package (``physics <- numerics <- analysis <- interfaces``): nothing here
imports from the numerics, the analyses or the interfaces. Scalar laws are numba-compiled
plain functions so that the kernels in :mod:`airspring.numerics` call them without the
interpreter; the dataclasses describe the network (chambers = state-carrying nodes,
valves and bellows elements = stateless or history-carrying connectors).
"""

__all__ = []
