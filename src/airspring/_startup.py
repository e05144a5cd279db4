"""Optional imports that libraries make on their own when they are imported, kept out where unused.

pint imports ``dask.base`` whenever dask is installed (for its dask-array wrappers; ~0.13 s), and
numba probes ``scipy.linalg.cython_blas`` for its ``np.dot`` (it imports ``scipy.linalg``; the kernels
use no BLAS). :func:`modules_hidden` hides such a module while the library is imported; the library
then takes it as not installed. The unit registry hides dask from pint
(:func:`airspring.io.quantities.unit_registry`); the FMU's runtime hides scipy from numba's probe
(:func:`airspring.fmu.core.scipy_hidden`). This module loads nothing.
"""

from __future__ import annotations

import contextlib
import sys

__all__ = ["modules_hidden"]


@contextlib.contextmanager
def modules_hidden(*names: str):
    """Within the block, ``import NAME`` raises ImportError for each of ``names`` that is not imported yet
    (``importlib.util.find_spec`` gives None); afterwards they are importable again, on demand."""
    hidden = [name for name in names if name not in sys.modules]
    for name in hidden:
        sys.modules[name] = None  # type: ignore[assignment]
    try:
        yield
    finally:
        for name in hidden:
            if name in sys.modules and sys.modules[name] is None:
                del sys.modules[name]
