"""The public surface: ``__all__`` in every module, one flat namespace ``airspring``, one import to build a model."""

import ast
import importlib
import inspect
import pkgutil

import pytest

import airspring as asp

MODULES = sorted(
    m.name for m in pkgutil.walk_packages(asp.__path__, prefix="airspring.") if not m.name.endswith("__main__")
)


@pytest.mark.parametrize("name", MODULES)
def test_every_module_declares_all(name):
    mod = importlib.import_module(name)
    assert hasattr(mod, "__all__"), f"{name} has no __all__"
    missing = [n for n in mod.__all__ if not hasattr(mod, n)]
    assert not missing, f"{name}.__all__ names what it does not define: {missing}"


#: public functions and classes of the compiled engine that their module's ``__all__`` does not name: the
#: mechanics modules' entry points (found by name by the generated dispatcher, numerics/mechanics) and the
#: kernels' laws; left to the engine's owner. The test fails when one of them is named or made private.
OUTSIDE_ALL = {
    "airspring.numerics.kernels": {
        "chamber_volume",
        "displacement_area",
        "displacement_slope",
        "bearing_area",
        "bearing_slope",
        "chamber_pressure",
        "chamber_temperature",
        "valve_area",
        "valve_flow",
        "gas_rhs",
        "gas_jacobian",
        "schedule_rate",
        "elements_partials",
        "gas_force",
        "element_force",
        "elements_rhs",
        "update_strut_jenkins",
        "compression",
    },
    **{
        f"airspring.numerics.mechanics.{m}": {
            "compression",
            "rhs",
            "add_force",
            "finish",
            "force_partial",
            "force_rate",
            "signs",
            "output",
            "compression_gradient",
            "compression_rate",
        }
        | extra
        for m, extra in (
            ("prescribed", set()),
            ("mass_on_base", {"own_jacobian"}),
            ("quarter_car", {"own_jacobian", "own_time_partial"}),
            ("multibody", {"own_jacobian", "own_time_partial", "turning_floor"}),
        )
    },
    "airspring.physics.elements": {"Damper", "damper_dissipation"},
}


@pytest.mark.parametrize("name", MODULES)
def test_every_public_definition_is_in_all(name):
    """A module's public functions and classes (defined there, not imported) are named in its ``__all__``."""
    mod = importlib.import_module(name)
    tree = ast.parse(inspect.getsource(mod))
    public = {
        n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not n.name.startswith("_")
    }
    outside = public - set(mod.__all__)
    known = OUTSIDE_ALL.get(name, set())
    assert outside <= known, (
        f"{name}: public definitions missing from __all__ (add them or make them private): {sorted(outside - known)}"
    )
    assert known <= outside, f"{name}: remove from OUTSIDE_ALL, now in __all__ or private: {sorted(known - outside)}"


def test_flat_namespace_exports_exist():
    missing = [n for n in asp.__all__ if not hasattr(asp, n)]
    assert not missing


#: what a user builds and calls ("the model and its parts, the analyses, records, identification")
EXPECTED = {
    "model and parts": [
        "LFD",
        "SolverOptions",
        "Chamber",
        "AreaTable",
        "Gas",
        "OrificeValve",
        "LinearValve",
        "PressureLimitingValve",
        "Spring",
        "Coulomb",
        "Jenkins",
        "Masing",
        "Maxwell",
        "VALVE_KINDS",
        "ELEMENT_KINDS",
    ],
    "configuration": ["load_config", "build_model", "model_to_toml", "ConfigError"],
    "analyses": [
        "characterize",
        "HarmonicResult",
        "sweep",
        "valve_area_sweep",
        "SweepResult",
        "simulate",
        "Harmonic",
        "Sampled",
        "mass_on_base",
    ],
    "linear theory and scaling": [
        "c0",
        "c_inf",
        "zener",
        "Zener",
        "state_space",
        "complex_stiffness",
        "relaxation_frequencies",
        "equivalent_conductance",
    ],
    "records and identification": [
        "read_record",
        "read_dma",
        "analyze_record",
        "analyze_directory",
        "fit_maxwell",
        "fit_masing",
        "calibrate",
    ],
    "vehicle": [
        "QuarterCar",
        "load_quarter_car",
        "ride",
        "response",
        "iso8608",
        "read_road",
        "weighting",
        "weighted_rms",
        "optimize",
        "sensitivity",
        "SensitivityResult",
    ],
}


@pytest.mark.parametrize("group", sorted(EXPECTED))
def test_flat_namespace_has_what_users_build_and_call(group):
    missing = [n for n in EXPECTED[group] if n not in asp.__all__]
    assert not missing, f"airspring does not export {missing} ({group})"


def test_a_model_with_one_import():
    """The reference two-chamber LFD built in Python from ``airspring`` alone."""
    c = asp.AreaTable.constant
    model = asp.LFD(
        chambers=[
            asp.Chamber("upper", 1.5e-3, c(0.02), c(0.02), 0.08),
            asp.Chamber("lower", 1.5e-3, c(-0.012), c(-0.012), 0.08),
        ],
        valves=[asp.OrificeValve(between=("upper", "lower"), area=4e-6)],
        initial_pressure=9e5,
        ambient_pressure=1e5,
        heat_transfer_coefficient=20.0,
    )
    # eq. (1) with kappa p0 A_T A / V = 1.4 * 9e5 * 0.008^2 / 3e-3 = 26.88 N/mm
    assert asp.c0(model) == pytest.approx(26880.0, rel=1e-12)
