"""A rig record made by the model itself, read back through ``airspring analyze``; displacement histories."""

import json

import numpy as np
import pandas as pd
import pytest

from airspring.analysis.harmonic import characterize
from airspring.analysis.history import simulate
from airspring.excitation import Harmonic, Sampled
from airspring.physics.elements import Masing, Maxwell, Spring
from helpers_models import reference

BELLOWS = [
    Spring(8e3),
    Masing((2e5, 6e4, 1.5e4), (15.0, 25.0, 20.0)),
    Maxwell((6e3, 4e3, 3e3, 2e3), (0.002, 0.02, 0.2, 2.0)),
]


@pytest.mark.parametrize("amplitude, frequency", [(1e-3, 2.0), (0.3e-3, 0.3)])
def test_analyze_recovers_the_model_characteristics(tmp_path, amplitude, frequency, cli):
    # the periodic loop of the model with bellows, 3 cycles at 200 samples, noise-free, as a rig CSV
    r = characterize(reference(elements=BELLOWS), amplitude, frequency)
    n = len(r.time)
    t = np.arange(3 * n) / (n * frequency)
    csv = tmp_path / "record.csv"
    with open(csv, "w") as fh:
        fh.write("# synthetic record made by airspring itself\ntime_s,displacement_mm,force_n\n")
        for k in range(3 * n):
            fh.write(f"{t[k]:.9g},{r.z[k % n] * 1e3:.12g},{r.force[k % n]:.12g}\n")
    res = cli("analyze", csv, "--out", tmp_path / "o")
    assert res.exit_code == 0, res.stderr
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["cdyn_n_per_mm"] * 1e3 == pytest.approx(r.cdyn, rel=5e-3)
    assert s["wd_j"] == pytest.approx(r.wd, rel=5e-3)
    assert s["frequency_hz"] == pytest.approx(frequency, rel=1e-6)
    assert not s["drift"]


def test_sampled_history_matches_the_harmonic_rig_protocol():
    # a sine sampled at 2000 points per cycle and spline-interpolated, from rest, gives the same last
    # cycle as the harmonic "cycles from rest" protocol
    model = reference(elements=BELLOWS)
    f, a, cycles = 2.0, 1e-3, 4
    t = np.linspace(0.0, cycles / f, 2000 * cycles + 1)
    hist = simulate(model, Sampled(t, Harmonic(a, f).at(t)), t_out=(cycles - 1) / f + np.arange(200) / (200 * f))
    rig = characterize(model, a, f, protocol="cycles", cycles=cycles)
    scale = np.ptp(rig.force)
    assert np.max(np.abs(hist.force - rig.force)) / scale < 2e-4


def test_simulate_cli_writes_the_history(tmp_path, reference_config_path, cli):
    t = np.linspace(0, 1, 401)
    pd.DataFrame({"time_s": t, "displacement_mm": 2 * np.sin(2 * np.pi * 3 * t)}).to_csv(
        tmp_path / "d.csv", index=False
    )
    res = cli("simulate", reference_config_path, "-d", tmp_path / "d.csv", "--out", tmp_path / "o")
    assert res.exit_code == 0, res.stderr
    df = pd.read_csv(tmp_path / "o" / "history.csv")
    assert len(df) == 401 and df["force_n"].iloc[0] == pytest.approx(6400.0, rel=1e-6)
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,displacement_mm\n0,0\n0,1\n1,2\n2,3\n")
    res = cli("simulate", reference_config_path, "-d", bad, "--out", tmp_path / "o2")
    assert res.exit_code == 2 and "not strictly increasing" in res.stderr
    assert not (tmp_path / "o2").exists()
