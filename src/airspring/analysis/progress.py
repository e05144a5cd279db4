"""A progress bar for computations that take more than a second (rich, on stderr, only on a terminal)."""

from __future__ import annotations

__all__ = ["ProgressBar"]


class ProgressBar:
    """A transient rich progress bar over ``total`` units of work labelled ``label``.

    Silent when ``enabled`` is False or stderr is not a terminal (results go to stdout, a bar to a
    pipe would only be noise). ``advance(k)`` reports ``k`` more units done; ``close()`` removes it.
    (That the kernels are compiling is said by :mod:`airspring._notice`, on a terminal above the bar.)
    """

    def __init__(self, enabled: bool, total: int, label: str):
        import sys

        self._p = None
        if enabled and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self._p = Progress(
                TextColumn(label),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self._p.start()
            self._task = self._p.add_task(label, total=total)

    def advance(self, k: int) -> None:
        if self._p is not None:
            self._p.advance(self._task, k)

    def close(self) -> None:
        if self._p is not None:
            self._p.stop()
