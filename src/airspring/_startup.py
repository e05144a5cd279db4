"""Start-up choices of a process: optional imports that libraries make on their own, kept out where unused.

Two libraries import more than airspring uses from them when they are imported: pint imports
``dask.base`` whenever dask is installed (for its dask-array wrappers; ~0.13 s), and numba probes
``scipy.linalg.cython_blas`` for its ``np.dot`` the first time it compiles or loads a function (it
imports ``scipy.linalg``, ~0.2-0.4 s; the kernels use no BLAS). :func:`modules_hidden` hides such a
module while the library is imported; the library then takes it as not installed. The unit registry
hides dask from pint in every process (:func:`airspring.io.quantities.unit_registry`); numba's probe
runs without scipy only where :data:`COMMAND_LINE` is set (the ``airspring`` command, which runs no
one else's numba code), since in a user's process it would leave numba without ``np.dot``.
This module loads nothing.
"""

from __future__ import annotations

import contextlib
import sys

__all__ = ["COMMAND_LINE", "modules_hidden"]

#: set by the command line at its start: :mod:`airspring._jit` runs numba's BLAS probe with scipy hidden
COMMAND_LINE = False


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
