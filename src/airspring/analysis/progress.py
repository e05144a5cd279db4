"""A progress bar for computations that take more than a second (rich, on stderr, only on a terminal)."""
from __future__ import annotations

__all__ = ["ProgressBar", "say_compiling"]


class ProgressBar:
    """A transient rich progress bar over ``total`` units of work labelled ``label``.

    Silent when ``enabled`` is False or stderr is not a terminal (results go to stdout, a bar to a
    pipe would only be noise). ``advance(k)`` reports ``k`` more units done; ``close()`` removes it.
    When the compiled kernels are not yet cached, the first bar of the process says, once, that
    they are being compiled (the bar stands still until then).
    """

    #: whether a bar of this process has said that the kernels are being compiled
    compiling_said = False

    def __init__(self, enabled: bool, total: int, label: str):
        import sys
        self._p = None
        if enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
            self._p = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                               console=Console(stderr=True), transient=True)
            self._p.start()
            self._task = self._p.add_task(label, total=total)
            say_compiling(self._p.console, "the bar starts when they are ready")

    def advance(self, k: int) -> None:
        if self._p is not None:
            self._p.advance(self._task, k)

    def close(self) -> None:
        if self._p is not None:
            self._p.stop()


def say_compiling(console, then: str) -> None:
    """Print on ``console``, once per process and only when the compiled kernels are not cached, that they are
    being compiled (``then``: what the user will see when they are)."""
    from .._jit import kernels_cached
    if ProgressBar.compiling_said or kernels_cached() is not False:
        return
    ProgressBar.compiling_said = True
    console.print("compiling the numerical kernels (numba; the first run after an install or an update, a "
                  f"minute or two; later runs load them from the cache): {then}")
