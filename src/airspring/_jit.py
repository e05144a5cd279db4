"""The one numba decorator of the package, and where its compiled code is cached.

:func:`compiled` is ``numba.njit`` cached to disk with the NumPy error model (no Python
zero-division checks in the hot loops: a division by zero gives inf/nan, which the
integrator's error control rejects). Small laws and kernel helpers are marked
``@compiled(inline="always")``: inlined at numba's IR level into the entry points
(``integrate``, ``system_rhs``, ...), so a call passes no arrays (each array argument of a real
call costs reference counting). It halves the cost of the right-hand side and roughly doubles
the cold compile (docs/engine.md).

Cache location. numba keys a cached function on its own source file only: after an edit of
``physics/valves.py`` it would load a stale ``integrate`` that inlined the old valve law. So the
cache lives in a directory named after a hash of every module with compiled code (and the numba
version): ``$XDG_CACHE_HOME/airspring/numba-<hash>`` (``~/.cache`` by default). A user's own
``NUMBA_CACHE_DIR`` is respected; where no cache directory can be written numba's default is kept.

Threads. Every compiled function releases the GIL while it runs (``nogil``): the integrator's entry
points run in parallel on Python threads (a sweep's chains on a thread pool, no process start-up).

Inlining. numba inlines an ``inline="always"`` function by deep-copying its IR block by block, and
each block's copy copies the function's whole variable scope again (every block of a function
shares one scope): the cost grows with blocks times variables, a quarter of the compile of an
entry point that inlines the kernel helpers. :func:`_share_scope_copies` gives the blocks of one
such copy one shared copy of their scope, as a freshly built IR has (numba's inliner, where its
internals are as expected; elsewhere numba is left as it is).

Compile notice. numba's compile event (it fires when numba really compiles, not when it loads from
the cache) is reported to :mod:`airspring._notice`, which says once per process, on stderr, that the
kernels are compiling (the command line turns it on).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sys
from pathlib import Path

import numba
from numba import njit
from numba.core import event

from . import _notice

__all__ = ["compiled", "kernels_cached"]

#: package folders (and files) whose modules hold compiled code
_COMPILED_SOURCES = ("physics", "numerics", "identification", "_jit.py")


def _source_hash() -> str:
    root = Path(__file__).resolve().parent
    files = []
    for entry in _COMPILED_SOURCES:
        p = root / entry
        files += sorted(p.rglob("*.py")) if p.is_dir() else [p]
    h = hashlib.sha1(numba.__version__.encode())
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _use_source_keyed_cache() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    try:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "airspring"
        target = base / f"numba-{_source_hash()}"
        target.mkdir(parents=True, exist_ok=True)
        (target / ".writable").touch()
    except (OSError, RuntimeError, KeyError):  # no home directory, or nothing writable there
        return
    numba.config.CACHE_DIR = str(target)  # type: ignore[attr-defined]  # set by numba.config at import


_use_source_keyed_cache()


def _share_scope_copies() -> bool:
    """Make numba's inliner copy the blocks of one IR with one memo (one copy of their shared scope).

    ``InlineWorker.inline_ir`` copies the callee's IR twice with ``copy.deepcopy`` per block; within
    that call, this module's stand-in for ``copy`` gives the blocks that share a scope one memo, so the
    scope (and every variable in it) is copied once per IR instead of once per block. The copies are
    the same IR (blocks, statements, variables), the compiled code the same. Returns whether it was
    installed (numba's internals as expected).
    """
    import copy
    import threading

    try:
        from numba.core import inline_closurecall as inliner
        from numba.core import ir
    except ImportError:  # another numba layout: leave it alone
        return False
    worker = getattr(inliner, "InlineWorker", None)
    if worker is None or getattr(inliner, "copy", None) is not copy or not hasattr(worker, "inline_ir"):
        return False
    state = threading.local()

    class _Copy:
        """``copy`` as numba's inliner sees it: ``deepcopy`` of a block within ``inline_ir`` shares a memo."""

        def __getattr__(self, name):
            return getattr(copy, name)

        @staticmethod
        def deepcopy(x, memo=None):
            memos = getattr(state, "memos", None)
            if memo is None and memos is not None and isinstance(x, ir.Block):
                memo = memos.setdefault(id(x.scope), {})
            return copy.deepcopy(x, memo)

    original = worker.inline_ir

    def inline_ir(self, *args, **kwargs):
        outer = getattr(state, "memos", None)
        state.memos = {}
        try:
            return original(self, *args, **kwargs)
        finally:
            state.memos = outer

    inliner.copy = _Copy()  # type: ignore[assignment]  # the module as the inliner uses it
    worker.inline_ir = inline_ir
    return True


_SHARED_SCOPE_COPIES = _share_scope_copies()


class _CompileListener(event.Listener):
    """numba's ``numba:compile`` event -> :mod:`airspring._notice` (a real compilation, nested ones inside it)."""

    def on_start(self, event):
        _notice.compile_started()

    def on_end(self, event):
        _notice.compile_ended()


event.register("numba:compile", _CompileListener())

#: the function whose cached code says whether the kernels are compiled: (module file, qualified name); the
#: integrator's entry point of the rig (:func:`airspring.numerics._entry.integrator`, prescribed mechanics, Rodas4)
_PROBE = (Path("numerics") / "rosenbrock.py", "integrate__prescribed_rodas4")


def kernels_cached() -> bool | None:
    """Whether the integrator's compiled code of this source tree is in the cache and fresh (False: the first
    computation compiles it, a minute or two); None where it cannot be told (numba's default cache).

    Read as numba reads it: the index ``<module>.<name>-<line>.py<version>.nbi`` in the cache's folder of the
    module's directory, written by this numba version, for the source file's current modification time and
    size, with at least one compiled signature.
    """
    where = numba.config.CACHE_DIR  # type: ignore[attr-defined]
    if not where:
        return None
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), str(_PROBE[0]))
    folder = os.path.dirname(source)
    sub = f"{os.path.basename(folder)}_{hashlib.sha1(folder.encode()).hexdigest()}"
    try:
        st = os.stat(source)
    except OSError:
        return None
    tag = f"py{sys.version_info[0]}{sys.version_info[1]}{getattr(sys, 'abiflags', '')}"
    for index in (Path(where) / sub).glob(f"{Path(source).stem}.{_PROBE[1]}-*.{tag}.nbi"):
        try:
            with open(index, "rb") as f:
                if pickle.load(f) != numba.__version__:
                    continue
                stamp, overloads = pickle.loads(f.read())
        except Exception:  # unreadable or foreign: numba would not use it either
            continue
        if tuple(stamp) == (st.st_mtime, st.st_size) and overloads:
            return True
    return False


def compiled(fn=None, kernel: bool = False, **options):
    """``numba.njit(cache=True, error_model="numpy", nogil=True, **options)``; use as ``@compiled`` or
    ``@compiled(inline="always")``.

    ``kernel=True`` compiles a function that allocates no array without NRT reference counting
    (numba's ``_nrt=False``): the arrays it is given are borrowed from its caller. An inlined
    dispatch on the mechanics (an ``if`` chain whose branches use the array arguments) otherwise costs
    reference-count operations that numba cannot prune, ~33 ns a dispatch (docs/engine.md).
    """
    opts = {"cache": True, "error_model": "numpy", "nogil": True, **options}
    if kernel:
        opts["_nrt"] = False
    if fn is None:
        return lambda f: njit(**opts)(f)
    return njit(**opts)(fn)
