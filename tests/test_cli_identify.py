"""``airspring analyze`` and ``airspring fit ...`` on the synthetic data of tests/data."""
from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd
import pytest

from airspring.io.config import build_model, load_toml, merge_fragment

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"   # synthetic (tests/data/README.md)




def test_analyze_directory_writes_table_and_plot(tmp_path, cli):
    r = cli("analyze", DATA / "rig", "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    df = pd.read_csv(tmp_path / "o" / "records.csv")
    assert len(df) == 28 and not df["drift"].any()
    assert (tmp_path / "o" / "records.png").stat().st_size > 10_000
    assert "synthetic" in r.stdout


def test_analyze_one_record(tmp_path, cli):
    r = cli("analyze", DATA / "rig" / "a1mm_f2hz.csv", "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    cycles = pd.read_csv(tmp_path / "o" / "cycles.csv")
    assert list(cycles["cycle"]) == [1, 2, 3]
    assert "no drift" in r.stdout


@pytest.mark.parametrize("content, message", [
    ("time_s,displacement_mm\n0,0\n0.1,1\n0.2,0\n", "missing"),
    ("time_s,displacement_mm,force_n\n0,0,1\n0.1,nan,2\n0.2,0,3\n0.3,1,4\n", "NaN"),
])
def test_analyze_bad_record_exits_2(tmp_path, content, message, cli):
    bad = tmp_path / "bad.csv"
    bad.write_text(content)
    r = cli("analyze", bad, "--out", tmp_path / "o")
    assert r.exit_code == 2
    assert "bad.csv" in r.stderr and message.lower() in r.stderr.lower()
    assert "Traceback" not in r.stderr + r.stdout
    assert not (tmp_path / "o").exists()


def test_fit_dma_fragment_is_accepted_by_the_configuration(tmp_path, cli):
    r = cli("fit", "dma", DATA / "dma" / "bellows_dma.csv", "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    frag = tomllib.loads((tmp_path / "o" / "maxwell.toml").read_text())
    model = build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), frag))
    kinds = sorted(e.kind for e in model.elements)
    assert kinds == ["maxwell", "spring"]


def test_fit_pleat_with_dma(tmp_path, cli):
    r = cli("fit", "pleat", DATA / "pleat", "--dma", DATA / "dma" / "bellows_dma.csv", "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    frag = tomllib.loads((tmp_path / "o" / "bellows.toml").read_text())
    model = build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), frag))
    assert sorted(e.kind for e in model.elements) == ["masing", "maxwell", "spring"]
    assert (tmp_path / "o" / "pleat_fit.png").exists()


def test_fit_lfd_unknown_parameter_exits_2(tmp_path, cli):
    r = cli("fit", "lfd", ROOT / "examples" / "lfd_2chamber.toml", DATA / "rig", "--param", "discharge_coeficient",
            "--out", tmp_path / "o")
    assert r.exit_code == 2
    assert "discharge_coeficient" in r.stderr and "did you mean 'discharge_coefficient'" in r.stderr
    assert not (tmp_path / "o").exists()


def test_fit_lfd_calibrates_and_writes_figure8(tmp_path, cli):
    # Plumbing of the command (the physics of the calibration is tested in test_calibration.py): gas only,
    # discharge coefficient alone, on the 12 records at 5 Hz and above. Without the bellows' stiffness the
    # gas-only model settles at a larger alpha than the generating 0.85 (about 1.09).
    r = cli("fit", "lfd", ROOT / "examples" / "lfd_2chamber.toml", DATA / "rig", "--param", "discharge_coefficient",
            "--fmin", 4, "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    out = tmp_path / "o"
    assert {p.name for p in out.iterdir()} == {"calibrated.toml", "calibration.csv", "figure8.png"}
    frag = tomllib.loads((out / "calibrated.toml").read_text())
    alpha = frag["valve"]["discharge_coefficient"]
    assert 0.85 < alpha < 1.3
    assert f"{alpha:.5g}" in r.stdout
    table = pd.read_csv(out / "calibration.csv")
    assert table["fitted"].sum() == 12
