"""Saying on stderr, once per process, that numba is compiling the kernels (the command line turns it on).

A first run after an install or an upgrade compiles the kernels (numba, cached to disk afterwards,
:mod:`airspring._jit`): minutes without a word would look like a hang. :mod:`airspring._jit` reports
numba's compile events here (:func:`compile_started`, :func:`compile_ended`); they fire only when
numba really compiles, not when it loads a function from the cache. Once :func:`enable` has been
called, a compilation still running after :data:`GRACE_S` prints :data:`NOTICE` on stderr, once per
process (the few small laws ``airspring check`` compiles in about a second say nothing). This module
loads no numba, so the command line turns the notice on at no cost, before it knows whether a command
will compile anything.
"""

from __future__ import annotations

import sys
import threading

__all__ = ["COLD_COMPILE_S", "GRACE_S", "NOTICE", "enable", "compile_started", "compile_ended", "say"]

#: time of a first run with an empty compile cache [s]: the README's sweep on the 2-core development machine
#: took 59 s of CPU (its wall time where the machine is not shared with other work; benchmarks/README.md, first run)
COLD_COMPILE_S = 60
#: a compilation that runs longer than this [s] is announced
GRACE_S = 2.0
#: what is said, once per process
NOTICE = f"compiling the kernels (first run after install or upgrade, about {COLD_COMPILE_S} s) ..."

_state: dict = {"enabled": False, "said": False, "depth": 0, "timer": None}
_lock = threading.Lock()


def enable(on: bool = True) -> None:
    """Announce a compilation of this process that runs longer than :data:`GRACE_S` (the command line's setting)."""
    _state["enabled"] = bool(on)


def say() -> bool:
    """Print :data:`NOTICE` on stderr unless said before in this process -> whether it was printed now."""
    with _lock:
        if _state["said"]:
            return False
        _state["said"] = True
    print(NOTICE, file=sys.stderr, flush=True)
    return True


def compile_started() -> None:
    """Numba starts compiling a function (nested: the functions it calls compile inside it)."""
    with _lock:
        _state["depth"] += 1
        if _state["depth"] > 1 or not _state["enabled"] or _state["said"]:
            return
        timer = threading.Timer(GRACE_S, say)
        timer.daemon = True
        _state["timer"] = timer
    timer.start()


def compile_ended() -> None:
    """Numba has compiled a function; the outermost one ending cancels a notice not yet due."""
    with _lock:
        _state["depth"] = max(0, _state["depth"] - 1)
        timer = _state["timer"] if _state["depth"] == 0 else None
        if timer is not None:
            _state["timer"] = None
    if timer is not None:
        timer.cancel()
