"""The integrator's entry points per mechanics and method: the same kernels, bit for bit, compiling less."""

import numpy as np
import pytest

from airspring.excitation import Harmonic
from airspring.numerics import _entry, mechanics, rosenbrock
from airspring.numerics.kernels import (
    MASS_ON_BASE,
    PRESCRIBED,
    QUARTER_CAR,
    pack,
    system_output,
    system_rhs,
)
from airspring.numerics.mechanics import _defaults, prescribed, quarter_car
from airspring.numerics.solve import rest_state
from airspring.physics.elements import Jenkins, Maxwell
from helpers_models import reference

MODES = {
    PRESCRIBED: {},
    MASS_ON_BASE: {"mass": 600.0, "weight": 6400.0},
    QUARTER_CAR: {"body_mass": 600.0, "wheel_mass": 55.0, "tire_stiffness": 2.8e5, "tire_damping": 200.0},
}


def _system(mode):
    model = reference(elements=[Jenkins(2e5, 40.0), Maxwell((3e4,), (0.005,))])
    P = pack(model, Harmonic(2e-3, 3.0), mode, **MODES[mode])
    y = rest_state(model, P)
    y[0] *= 1.3  # chamber 1 above chamber 2: the valve flows, the force is not the static one
    y[P.layout["maxwell"]] = 7.0
    mech = P.layout["mechanics"]
    y[mech] = np.linspace(1e-3, -2e-3, mech.stop - mech.start)  # moving masses off their rest
    return P, y, np.array([1e-4, 0.0])


@pytest.mark.parametrize("mode", list(MODES))
def test_specialised_kernels_give_the_dispatchers_numbers_bit_for_bit(mode):
    # the same code objects compiled with the mechanics' own entry points in place of the if chain on the mode:
    # the same floating-point operations in the same order, so equal to the last bit (no tolerance)
    P, y, hist = _system(mode)
    n = len(y)
    for fn, width in ((system_rhs, n), (system_output, P.n_outputs)):
        a, b = np.empty(width), np.empty(width)
        fn(0.0123, y, P, hist, a)
        _entry.specialize(fn, mode, "rodas4")(0.0123, y, P, hist, b)
        assert np.array_equal(a, b), fn.py_func.__name__
        assert np.all(np.isfinite(a))


def test_the_rig_entry_point_reaches_one_mechanics_and_one_method():
    entry = _entry.integrator(PRESCRIBED, "rodas4")
    assert entry is _entry.integrator(PRESCRIBED, "rodas4")  # built once per process
    glob = entry.py_func.__globals__
    assert entry.py_func.__qualname__ == "integrate__prescribed_rodas4"
    assert glob["stages_rodas5p"] is _entry._other_method  # Rodas5P's stages are not compiled into it
    rhs = glob["system_rhs"]
    assert rhs.py_func.__qualname__ == "system_rhs__prescribed"  # shared with the Rodas5P entry point
    assert rhs.py_func.__globals__["mech"].rhs is prescribed.rhs  # no dispatch on the mode
    assert entry.py_func.__code__ is rosenbrock.integrate.py_func.__code__  # the same code
    other = _entry.integrator(PRESCRIBED, "rodas5p").py_func.__globals__
    assert other["stages_rodas4"] is _entry._other_method
    assert other["system_rhs"] is rhs


def test_the_namespace_of_one_mechanics_follows_the_generated_dispatchers_rule():
    # each entry point is the module's own where the generated dispatcher calls the module's, else the default
    for mod in mechanics.MODULES:
        ns = mechanics.dispatch_namespace(mod)
        for fn, args in mechanics.FUNCTIONS.items():
            call = mechanics._call(mod, fn, args)
            if fn == "analytic":
                assert getattr(ns, fn).py_func(None) is (call == "True")
                continue
            owner = _defaults if call.startswith("_defaults.") else mod
            assert getattr(ns, fn) is getattr(owner, fn), (mod.NAME, fn)
    ns = mechanics.dispatch_namespace(quarter_car)
    assert ns.velocities is quarter_car.velocities and ns.turning_floor is _defaults.turning_floor


def test_an_unknown_method_is_refused_by_name():
    with pytest.raises(ValueError, match="method 'rodas9'"):
        _entry.integrator(PRESCRIBED, "rodas9")


def test_inlining_with_shared_scope_copies_gives_the_python_numbers():
    # numba's inliner copies a callee's blocks with one memo per scope (airspring._jit): a helper with branches
    # and loops inlined twice into one function must still compute what Python computes (exact: the same
    # IEEE operations in the same order)
    import numba

    from airspring import _jit

    assert _jit._SHARED_SCOPE_COPIES

    @numba.njit(inline="always")
    def helper(x, k):
        acc = 0.0
        for i in range(k):
            acc = acc * 0.5 + x if x > 0.0 else acc - x * i
        return acc

    @numba.njit
    def twice(a):
        s = 0.0
        for v in a:
            s += helper(v, 3) - helper(v + 1.0, 4)
        return s

    a = np.linspace(-2.0, 3.0, 11)
    assert twice(a) == twice.py_func(a)


def test_modules_hidden_hides_only_while_inside():
    import importlib.util
    import sys

    from airspring._startup import modules_hidden

    name = "tabnanny"  # a standard-library module nothing here imports
    sys.modules.pop(name, None)
    with modules_hidden(name, "numpy"):
        assert importlib.util.find_spec(name) is None  # pint's and numba's probes take it as not installed
        with pytest.raises(ImportError):
            __import__(name)
        assert sys.modules["numpy"] is np  # one already imported stays
    assert importlib.util.find_spec(name) is not None
    assert __import__(name).__name__ == name
