"""The duty of a long run from rest: against an independent brute-force program, and the periodic state.

The independent program (benchmarks/baseline_duty.py, which also runs it over 30 minutes) integrates the
chamber equations (docs/model.md, section 3) of two chambers joined by a linear valve, with walls that store
heat, by scipy's Radau from rest: nothing of airspring's packing, kernels or integrator is shared.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import airspring as asp
from airspring.analysis.duty import duty

ROOT = Path(__file__).resolve().parents[1]


def _program():
    """benchmarks/baseline_duty.py: the brute-force program (it imports no airspring but in ``model()``)."""
    spec = importlib.util.spec_from_file_location(
        "airspring_benchmark_baseline_duty", ROOT / "benchmarks" / "baseline_duty.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


PROGRAM = _program()
T0 = PROGRAM.T0
_model = PROGRAM.model


def test_a_long_run_matches_an_independent_brute_force_program():
    """60 s at 2 Hz, 3 mm from rest, the valve tuned near 2 Hz (the walls warm with their time constants
    C_W/(h A_W + h_o A_W) = 62 and 38 s): per recorded cycle the mean gas and wall temperatures within 1e-4 K of
    the brute-force program at the same 64 sampling instants (measured 3e-7 K: both integrate to rtol 1e-8 or
    better, while the gas warms by 5.7 K and the walls by 1.8 and 2.5 K)."""
    a, f, t_end = 3e-3, 2.0, 60.0
    r = duty(_model(), a, f, t_end, every=10.0, samples=PROGRAM.SAMPLES)
    gas, wall = PROGRAM.cycle_means(a, f, t_end, r.time)
    assert gas[-1].min() - T0 > 5.0 and wall[-1].min() - T0 > 1.5  # a real warming, not a flat line
    np.testing.assert_allclose(r.mean_temperature, gas, atol=1e-4)
    np.testing.assert_allclose(r.wall_temperature, wall, atol=1e-4)


def test_the_periodic_state_with_walls_is_the_end_of_a_long_run():
    """The periodic steady state with walls that store heat is the thermal equilibrium a long run from rest
    reaches: after 20 wall time constants (1200 s) the mean gas and wall temperatures within 0.05 K of it, and
    c_dyn and W_d within 0.1 %."""
    model = _model()
    a, f = 3e-3, 2.0
    r = duty(model, a, f, 1200.0, every=600.0)
    p = asp.characterize(model, a, f)
    assert p.converged and p.valid
    np.testing.assert_allclose(r.mean_temperature[-1], p.mean_temperature, atol=0.05)
    np.testing.assert_allclose(r.wall_temperature[-1], p.mean_wall_temperature, atol=0.05)
    assert r.cdyn[-1] == pytest.approx(p.cdyn, rel=1e-3)
    assert r.wd[-1] == pytest.approx(p.wd, rel=1e-3)


def test_a_bound_crossed_is_reported_with_its_time():
    """A mean gas temperature above max_temperature makes the run not valid, with the first cycle's end time."""
    r = duty(_model(), 3e-3, 2.0, 30.0, max_temperature=T0 + 2.0)
    assert not r.valid
    first = np.flatnonzero(r.mean_temperature.max(axis=1) > T0 + 2.0)[0]
    assert r.crossed_at == pytest.approx(r.time[first]) and "from t = " in r.validity


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"duration": 0.1}, "less than one cycle"),
        ({"duration": -1.0}, "duration"),
        ({"duration": 10.0, "every": 0.0}, "every"),
        ({"duration": 10.0, "samples": 4}, "samples"),
    ],
)
def test_duty_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        duty(_model(), 1e-3, 2.0, **kwargs)


def test_cli_duration_writes_the_cycles_and_refuses_cycles_with_it(tmp_path, cli):
    from airspring.io.config import model_to_toml

    cfg = tmp_path / "walls.toml"
    cfg.write_text(model_to_toml(_model()))
    r = cli("harmonic", cfg, "-a", 2, "-f", 2, "--duration", 20, "--every", 5, "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    import pandas as pd

    frame = pd.read_csv(tmp_path / "o" / "cycles.csv")
    assert list(frame.columns) == [
        "cycle",
        "time_s",
        "cdyn_n_per_mm",
        "wd_j",
        "power_w",
        "t_mean_upper_k",
        "t_mean_lower_k",
        "t_wall_upper_k",
        "t_wall_lower_k",
    ]
    assert list(frame["time_s"]) == [5.0, 10.0, 15.0, 20.0] and (tmp_path / "o" / "duty.png").exists()
    for args, what in (
        (("--duration", 20, "--cycles", 5), "--cycles"),
        (("--every", 5), "--duration"),
        (("--duration", 0.1), "shorter than one cycle"),
        (("--duration", -3), "--duration"),
    ):
        r = cli("harmonic", cfg, "-a", 2, "-f", 2, *args, "--out", tmp_path / "bad")
        assert r.exit_code == 2 and what in r.stderr and r.stderr.count("error:") == 1, (args, r.stderr)
        assert not (tmp_path / "bad").exists()
    hot = cli("harmonic", cfg, "-a", 3, "-f", 2, "--duration", 30, "--max-temperature", 22)
    assert hot.exit_code == 3 and "from t = " in hot.stderr
