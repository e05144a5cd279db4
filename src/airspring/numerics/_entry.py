r"""The integrator's entry points specialised per mechanics and Rosenbrock method: compile only what a run uses.

:func:`~airspring.numerics.rosenbrock.integrate` reaches the mechanics through the generated dispatcher
(:mod:`airspring.numerics.mechanics._dispatch`, an ``if`` chain on the mode inlined into every kernel) and
both methods' stages through ``tab.code``: compiling it compiles every mechanics and both methods, though a
run on the rig uses one mechanics (prescribed) and one method (Rodas4). :func:`integrator` gives the same
integrator for one mechanics and one method: copies of the compiled functions it reaches (the same
code objects, so the same source and the same floating-point operations, bit for bit), in which the
dispatcher module is replaced by a namespace of that mechanics' own entry points (or the defaults,
by the rule of the dispatcher's generator, :func:`airspring.numerics.mechanics.dispatch_namespace`)
and the other method's stage function by one that is never called (the method is fixed by the entry
point). Functions that do not depend on the mechanics (the valve laws, the LU decomposition, ...) are
shared. Each copy is compiled on its first call and cached to disk under its own name (the original's
qualified name with the mechanics appended, and the method where the copy depends on it:
``integrate__prescribed_rodas4``, ``system_rhs__prescribed``), keyed like the rest on the source files
(:mod:`airspring._jit`).
"""

from __future__ import annotations

import dis
import threading
from types import CodeType, FunctionType, ModuleType

from numba.core.dispatcher import Dispatcher

from .._jit import compiled
from . import rosenbrock
from .mechanics import MECHANICS, dispatch_namespace
from .mechanics import _dispatch
from .tableaus import METHODS

__all__ = ["integrator", "specialize"]

#: (mode, method) -> the compiled integrator of that mechanics and method
_ENTRIES: dict = {}
_LOCK = threading.Lock()


@compiled(inline="always")
def _other_method(P, hist, t, h, y, f0, fx, jac, e, piv, n_jac, fac, K, ytmp, ftmp):
    """The stages of the method an entry point is not for: never called (the entry point's tableau selects its own)."""
    return


def _names(code: CodeType) -> set:
    """Every global or attribute name a code object (and the functions defined in it) refers to."""
    names = set(code.co_names)
    for c in code.co_consts:
        if isinstance(c, CodeType):
            names |= _names(c)
    return names


def _globals(code: CodeType) -> set:
    """The global names a code object (and the functions defined in it) loads."""
    names = {i.argval for i in dis.get_instructions(code) if i.opname == "LOAD_GLOBAL"}
    for c in code.co_consts:
        if isinstance(c, CodeType):
            names |= _globals(c)
    return names


#: (id of the original, suffix) -> its copy, shared by every entry point that reaches it
_COPIES: dict = {}


class _Copier:
    """Copies of compiled functions with some of the objects they refer to replaced.

    ``subs``: id of a replaced object -> (its substitute, a tag). A copy is named after the tags of the
    substitutions it reaches (``system_rhs__prescribed``, ``integrate__prescribed_rodas4``), so that the
    entry points of two methods on one mechanics share the kernels that do not depend on the method.
    """

    def __init__(self, subs: dict, order: tuple):
        self.subs = subs
        self.order = order
        self.tags: dict = {}

    def _refs(self, disp: Dispatcher):
        fn = disp.py_func
        for name in sorted(_globals(fn.__code__)):
            if name in fn.__globals__:
                yield name, fn.__globals__[name]

    def reached(self, disp: Dispatcher) -> frozenset:
        """The tags of the replaced objects ``disp`` reaches (through the compiled functions it calls)."""
        key = id(disp)
        if key not in self.tags:
            tags: set = set()
            for _, obj in self._refs(disp):
                if id(obj) in self.subs:
                    tags.add(self.subs[id(obj)][1])
                elif isinstance(obj, Dispatcher):
                    tags |= self.reached(obj)
                elif isinstance(obj, ModuleType):
                    self._check_module(disp, obj)
            self.tags[key] = frozenset(tags)
        return self.tags[key]

    def _check_module(self, disp, mod):
        # a compiled function reached through a module attribute would not be replaced: refuse rather than mix
        for name in _names(disp.py_func.__code__):
            obj = getattr(mod, name, None)
            if isinstance(obj, Dispatcher) and id(obj) not in self.subs and self.reached(obj):
                raise TypeError(f"{disp.py_func.__qualname__} calls {mod.__name__}.{name}, which cannot be specialised")

    def copy(self, disp: Dispatcher) -> Dispatcher:
        """``disp`` itself where it reaches no replaced object, else its copy (compiled on first call, cached)."""
        if id(disp) in self.subs:
            return self.subs[id(disp)][0]
        tags = self.reached(disp)
        if not tags:
            return disp
        suffix = "_".join(t for t in self.order if t in tags)
        key = (id(disp), suffix)
        if key not in _COPIES:
            fn = disp.py_func
            glob = dict(fn.__globals__)
            for name, obj in self._refs(disp):
                if id(obj) in self.subs:
                    glob[name] = self.subs[id(obj)][0]
                elif isinstance(obj, Dispatcher):
                    glob[name] = self.copy(obj)
            new = FunctionType(fn.__code__, glob, fn.__name__, fn.__defaults__, fn.__closure__)
            new.__kwdefaults__ = fn.__kwdefaults__
            new.__qualname__ = f"{fn.__qualname__}__{suffix}"
            new.__module__ = fn.__module__
            new.__doc__ = fn.__doc__
            options = {k: v for k, v in disp.targetoptions.items() if k != "nopython"}
            _COPIES[key] = (disp, compiled(**options)(new))  # the original is kept: its id stays unique
        return _COPIES[key][1]


def specialize(disp: Dispatcher, mode: int, method: str) -> Dispatcher:
    """A copy of the compiled function ``disp`` (and of everything it calls that dispatches on the mechanics or
    the method) for the mechanics of code ``mode`` and the method ``method`` (a key of
    :data:`~airspring.numerics.tableaus.METHODS`); it may be called with that mechanics' systems and that
    method's tableau only."""
    spec = MECHANICS[int(mode)]
    subs = {id(_dispatch): (dispatch_namespace(spec.module), spec.name)}
    for key, stages in (("rodas4", rosenbrock.stages_rodas4), ("rodas5p", rosenbrock.stages_rodas5p)):
        if key != method:
            subs[id(stages)] = (_other_method, method)
    return _Copier(subs, (spec.name, method)).copy(disp)


def integrator(mode: int, method: str) -> Dispatcher:
    """:func:`~airspring.numerics.rosenbrock.integrate` for the mechanics of code ``mode`` and the method
    ``method`` (a key of :data:`~airspring.numerics.tableaus.METHODS`; its tableau is the one to pass)."""
    key = (int(mode), method)
    entry = _ENTRIES.get(key)
    if entry is None:
        if method not in METHODS:
            raise ValueError(f"method {method!r}: expected one of {sorted(METHODS)}")
        with _LOCK:
            entry = _ENTRIES.get(key)
            if entry is None:
                entry = _ENTRIES[key] = specialize(rosenbrock.integrate, *key)
    return entry
