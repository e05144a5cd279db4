"""``airspring harmonic`` and ``sweep`` never show an unconverged or invalid number without its warning:
such a result is printed and written with the reason and the thermal balance beside it, and
the command exits with status 3 (results written, but not converged or not valid)."""

from __future__ import annotations

import json

import pandas as pd
import pytest

NOT_OK = 3


@pytest.fixture
def cfg(reference_config_path):
    return reference_config_path


def test_runaway_is_flagged_with_its_diagnosis(cli, cfg, tmp_path):
    # as a user met it: "-a 40 -f 2: not converged, 94.6 / 97.7 K, files written, exit 0"
    out = tmp_path / "h"
    r = cli("harmonic", cfg, "-a", 40, "-f", 2, "--out", out)
    assert r.exit_code == NOT_OK, r.stderr
    assert "[NOT CONVERGED, NOT VALID: see below]" in r.stdout
    assert "converged: NO" in r.stdout and "valid: NO (" in r.stdout
    assert "WARNING: the numbers above are not a periodic state" in r.stdout
    assert "running away (thermal runaway" in r.stdout and "K per cycle" in r.stdout
    assert "warning: not converged" in r.stderr
    summary = json.loads((out / "summary.json").read_text())  # written, and says so
    assert summary["converged"] is False and summary["valid"] is False and summary["validity"]
    assert summary["thermal_case"] == "runaway" and summary["thermal_rise_k_per_cycle"] > 10
    assert (out / "loop.csv").exists()


@pytest.mark.parametrize("amplitude, frequency", [(74, 50), (70, 10), (60, 5)])
def test_large_strokes_exit_3(cli, cfg, amplitude, frequency):
    r = cli("harmonic", cfg, "-a", amplitude, "-f", frequency)
    assert r.exit_code == NOT_OK, r.stderr
    assert "valid: NO" in r.stdout and "thermal runaway" in r.stdout


def test_rig_protocol_at_40mm(cli, cfg):
    # as a user met it: "--cycles 20 shows 1343 K after 20 cycles and rising"
    r = cli("harmonic", cfg, "-a", 40, "-f", 2, "--cycles", 20)
    assert r.exit_code == NOT_OK, r.stderr
    assert "above the bound 423.1 K (150 degC)" in r.stdout


def test_temperature_bound_is_an_option(cli, cfg):
    # 20 mm at 2 Hz converges at 525 K: not valid under the default 150 degC, valid under 300 degC
    r = cli("harmonic", cfg, "-a", 20, "-f", 2)
    assert r.exit_code == NOT_OK and "converged: yes" in r.stdout and "above the bound" in r.stdout
    r = cli("harmonic", cfg, "-a", 20, "-f", 2, "--max-temperature", 300)
    assert r.exit_code == 0, r.stdout
    assert "valid: yes (mean gas temperatures below 300 degC" in r.stdout


def test_bad_temperature_bound(cli, cfg, tmp_path):
    r = cli("harmonic", cfg, "-a", 1, "-f", 2, "--max-temperature", -300, "--out", tmp_path / "o")
    assert r.exit_code == 2
    assert r.stderr.strip() == "error: --max-temperature = -300 degC: expected a finite temperature above -273.15 degC"
    assert not (tmp_path / "o").exists()


def test_good_point_exits_0(cli, cfg):
    r = cli("harmonic", cfg, "-a", 1, "-f", 2)
    assert r.exit_code == 0 and "valid: yes" in r.stdout and "WARNING" not in r.stdout


def test_sweep_marks_counts_and_exits_3(cli, cfg, tmp_path):
    # as a user met it: "sweep -a 40 --fmin 0.01 --fmax 100 --points 9: 4 of 9 converged, one W_d = -0.0104 J"
    out = tmp_path / "s"
    r = cli("sweep", cfg, "-a", 40, "--fmin", 0.01, "--fmax", 100, "--points", 9, "--workers", 1, "--out", out)
    assert r.exit_code == NOT_OK, r.stderr
    assert "4 of 9 points converged, 4 of 9 valid" in r.stdout
    assert "* marks points that did not converge, ! points that are not physically valid" in r.stdout
    assert r.stdout.count(" * !") == 10  # 5 points x (c_dyn, W_d)
    assert r.stderr.count("thermal balance: runaway") == 5
    t = pd.read_csv(out / "sweep.csv")
    assert list(t.columns[:8]) == [
        "amplitude_mm",
        "frequency_hz",
        "cdyn_n_per_mm",
        "wd_j",
        "loss_angle_deg",
        "converged",
        "valid",
        "validity",
    ]
    assert not t.loc[t["wd_j"] < 0, "valid"].any()


def test_large_orifice_at_1khz(cli, cfg):
    # as a user met it: "orifice 1000 mm^2 at 1000 Hz: not converged, 83 K" (3 mm)
    r = cli("sweep", cfg, "-a", 3, "-f", 1000, "--valve-area", 1000, "--workers", 1)
    assert r.exit_code == NOT_OK, r.stderr
    assert "0 of 1 points converged, 0 of 1 valid" in r.stdout


def test_integration_failure_is_no_result(cli, cfg, tmp_path, monkeypatch):
    # where even the integration leaves the physical range, nothing is printed as a result
    import airspring.analysis.harmonic as harmonic
    from airspring.numerics.solve import IntegrationError

    def broken(*a, **k):
        raise IntegrationError("40 mm at 2 Hz: no periodic state found (the integration failed); thermal balance ...")

    monkeypatch.setattr(harmonic, "characterize", broken)
    r = cli("harmonic", cfg, "-a", 1, "-f", 2, "--out", tmp_path / "o")
    assert r.exit_code == NOT_OK
    assert r.stderr.splitlines()[-1].startswith("no result: 40 mm at 2 Hz: no periodic state found")
    assert "c_dyn" not in r.stdout and not (tmp_path / "o").exists()
