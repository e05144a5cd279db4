"""Smoke test of the independent scipy baseline (benchmarks/baseline.py).

The baseline does not import airspring; it is loaded from its file path.
"""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "benchmarks" / "baseline.py"


def _load_baseline():
    spec = importlib.util.spec_from_file_location("airspring_benchmark_baseline", BASELINE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def baseline():
    return _load_baseline()


def test_units_parse(baseline):
    q = baseline._q
    assert q("9 bar") == pytest.approx(9e5)
    assert q("1.5 L") == pytest.approx(1.5e-3)
    assert q("200 cm^2") == pytest.approx(0.02)
    assert q("4 mm^2") == pytest.approx(4e-6)
    assert q("20 degC") == pytest.approx(293.15)
    assert q("20 W/(m^2*K)") == pytest.approx(20.0)
    assert q(1.4) == 1.4


def test_one_point_1hz_1mm(baseline):
    config = baseline.default_config()
    r = baseline.run_point(config, 1e-3, 1.0)
    assert r["converged"]
    assert r["residual"] < 1e-9
    assert 26.0 < r["cdyn_n_per_mm"] < 457.0
    assert r["wd_j"] > 0.0
    assert 0.0 < r["loss_angle_deg"] < 90.0
    # W_d = pi a F1 sin(delta) is built in; the energy balance is an independent check
    assert r["wd_heat_j"] == pytest.approx(r["wd_j"], rel=1e-3)
