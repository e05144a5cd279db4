"""``airspring analyze`` and ``airspring fit ...`` on the synthetic data of tests/data."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pandas as pd
import pytest

from airspring.io.config import build_model, load_toml, merge_fragment

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"  # synthetic (tests/data/README.md)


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


@pytest.mark.parametrize(
    "content, message",
    [
        ("time_s,displacement_mm\n0,0\n0.1,1\n0.2,0\n", "missing"),
        ("time_s,displacement_mm,force_n\n0,0,1\n0.1,nan,2\n0.2,0,3\n0.3,1,4\n", "NaN"),
    ],
)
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
    r = cli(
        "fit",
        "lfd",
        ROOT / "examples" / "lfd_2chamber.toml",
        DATA / "rig",
        "--param",
        "discharge_coeficient",
        "--out",
        tmp_path / "o",
    )
    assert r.exit_code == 2
    assert "discharge_coeficient" in r.stderr and "did you mean 'discharge_coefficient'" in r.stderr
    assert not (tmp_path / "o").exists()


def test_fit_lfd_calibrates_and_writes_figure8(tmp_path, cli):
    # Plumbing of the command (the physics of the calibration is tested in test_calibration.py): gas only,
    # discharge coefficient alone, on the 12 records at 5 Hz and above. Without the bellows' stiffness the
    # gas-only model wants a larger alpha than the generating 0.85 and ends on the bound 1: the results are
    # written, but the fit is not a good one (exit 3, test_fit_lfd_says_a_fit_on_its_bound_is_not_good).
    r = cli(
        "fit",
        "lfd",
        ROOT / "examples" / "lfd_2chamber.toml",
        DATA / "rig",
        "--param",
        "discharge_coefficient",
        "--fmin",
        4,
        "--out",
        tmp_path / "o",
    )
    assert r.exit_code == 3, r.stderr
    out = tmp_path / "o"
    assert {p.name for p in out.iterdir()} == {"calibrated.toml", "calibration.csv", "figure8.png"}
    # calibrated.toml is the complete model: a configuration that loads as it is
    model = build_model(tomllib.loads((out / "calibrated.toml").read_text()))
    alpha = model.valves[0].discharge_coefficient
    assert 0.85 < alpha < 1.3
    assert f"{alpha:.5g}" in r.stdout
    table = pd.read_csv(out / "calibration.csv")
    assert table["fitted"].sum() == 12


def test_fit_lfd_says_a_fit_on_its_bound_is_not_good(tmp_path, cli):
    # gas only against records of gas + bellows: alpha ends on its bound 1, the residuals are some 240 times
    # the records' noise (the c_dyn errors up to 8 % against standard errors near 0.06 %): not "converged",
    # exit 3, the bellows named as what is missing, and no interval beyond the bound
    r = cli(
        "fit",
        "lfd",
        ROOT / "examples" / "lfd_2chamber.toml",
        DATA / "rig",
        "--param",
        "discharge_coefficient",
        "--fmin",
        4,
    )
    assert r.exit_code == 3, r.stderr
    text = " ".join(r.stdout.split())  # the console wraps long lines
    assert "converged after" not in text and "NOT A GOOD FIT" in text
    assert "discharge_coefficient ended on its bound 1 (its largest physical value)" in text
    ratio = float(text.split("the residuals are ")[1].split(" times")[0])
    assert 100 < ratio < 1000
    assert "the configuration has no bellows elements" in r.stderr and "exit status 3" in r.stderr
    row = [line.split() for line in r.stdout.splitlines() if line.split()[:1] == ["discharge_coefficient"]][0]
    assert float(row[1]) == 1.0 and float(row[3]) <= 1.0  # value, low, high: the interval ends at the bound


def _truth_config(tmp_path):
    """The generating model of the rig records (reference configuration + truth.toml) as a configuration file."""
    from airspring.io.config import model_to_toml

    truth = tomllib.loads((DATA / "truth.toml").read_text())
    truth.pop("noise")
    model = build_model(merge_fragment(load_toml(ROOT / "examples" / "lfd_2chamber.toml"), truth))
    path = tmp_path / "truth.toml"
    path.write_text(model_to_toml(model))
    return path


def test_fit_lfd_with_the_generating_model_follows_the_records(tmp_path, cli):
    # the records' own model: alpha back at 0.85 inside its interval, residuals at the records' noise (the
    # ratio is about 1: 1.09 on these records; 2 would already say the model or the noise estimate is off)
    r = cli("fit", "lfd", _truth_config(tmp_path), DATA / "rig", "--param", "discharge_coefficient", "--fmin", 4)
    assert r.exit_code == 0, r.stderr
    text = " ".join(r.stdout.split())
    assert "converged after" in text and "NOT A GOOD FIT" not in text
    ratio = float(text.split("residuals ")[-1].split(" times")[0])
    assert 0.5 < ratio < 2
    row = [line.split() for line in r.stdout.splitlines() if line.split()[:1] == ["discharge_coefficient"]][0]
    assert float(row[2]) < 0.85 < float(row[3])


def test_fit_dma_three_rows_says_the_branches_are_limited(tmp_path, cli):
    # as a user met it: 3 rows are 6 numbers; no silent 7-parameter fit
    lines = (DATA / "dma" / "bellows_dma.csv").read_text().splitlines()
    short = tmp_path / "three.csv"
    short.write_text("\n".join(lines[:5]) + "\n")
    r = cli("fit", "dma", short, "--out", tmp_path / "o")
    assert r.exit_code == 0, r.stderr
    assert "1 branch (" in r.stdout
    assert "limited by the data" in r.stderr and "3 frequencies" in r.stderr
    frag = tomllib.loads((tmp_path / "o" / "maxwell.toml").read_text())
    assert len(frag["bellows"]["maxwell"]["stiffness"]) == 1


# -- bad input ---------------------------------------------------------------------------------


@pytest.mark.parametrize("command", [("analyze",), ("fit", "dma")])
def test_binary_file_is_named(tmp_path, cli, command):
    bad = tmp_path / "scope_dump.csv"
    bad.write_bytes(bytes(range(256)) * 8)
    r = cli(*command, bad, "--out", tmp_path / "o")
    assert r.exit_code == 2
    assert r.stderr.count("error:") == 1 and "scope_dump.csv" in r.stderr and "not a text" in r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    assert not (tmp_path / "o").exists()


def _directory_with_one_bad(tmp_path, source, names, bad_name="zz_broken.csv"):
    import shutil

    d = tmp_path / "records"
    d.mkdir()
    for n in names:
        shutil.copy(source / n, d / n)
    (d / bad_name).write_text("time_s,displacement_mm,force_n\n0,0,1\n0.1,oops,2\n0.2,0,3\n")
    return d


def test_analyze_directory_with_a_bad_record_writes_the_good_ones_and_exits_3(tmp_path, cli):
    d = _directory_with_one_bad(tmp_path, DATA / "rig", ["a1mm_f1hz.csv", "a1mm_f2hz.csv", "a3mm_f5hz.csv"])
    (d / "still.csv").write_text("time_s,displacement_mm,force_n\n" + "".join(f"{k * 0.01},0,5\n" for k in range(300)))
    r = cli("analyze", d, "--out", tmp_path / "o")
    assert r.exit_code == 3, r.stderr
    assert "zz_broken.csv" in r.stderr and "'oops'" in r.stderr
    assert "still.csv" in r.stderr and "no periodic excitation" in r.stderr
    assert "2 record(s) left out" in r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    df = pd.read_csv(tmp_path / "o" / "records.csv")
    assert sorted(df["file"]) == ["a1mm_f1hz.csv", "a1mm_f2hz.csv", "a3mm_f5hz.csv"]


def test_fit_pleat_with_a_bad_record_exits_3(tmp_path, cli):
    names = sorted(p.name for p in (DATA / "pleat").glob("*.csv"))
    d = _directory_with_one_bad(tmp_path, DATA / "pleat", names)
    r = cli("fit", "pleat", d, "--dma", DATA / "dma" / "bellows_dma.csv", "--out", tmp_path / "o")
    assert r.exit_code == 3, r.stderr
    assert "zz_broken.csv" in r.stderr and "1 record(s) left out" in r.stderr
    frag = tomllib.loads((tmp_path / "o" / "bellows.toml").read_text())
    assert sorted(frag["bellows"]) == ["masing", "maxwell", "spring"]


def test_fit_lfd_with_a_bad_record_exits_3(tmp_path, cli):
    d = _directory_with_one_bad(tmp_path, DATA / "rig", ["a1mm_f5hz.csv", "a1mm_f10hz.csv", "a1mm_f15hz.csv"])
    r = cli(
        "fit",
        "lfd",
        ROOT / "examples" / "lfd_2chamber.toml",
        d,
        "--param",
        "discharge_coefficient",
        "--out",
        tmp_path / "o",
    )
    assert r.exit_code == 3, r.stderr
    assert "zz_broken.csv" in r.stderr
    assert len(pd.read_csv(tmp_path / "o" / "calibration.csv")) == 3
    assert (tmp_path / "o" / "calibrated.toml").exists()


def test_analyze_notes_a_displacement_in_metres(tmp_path, cli):
    # a record whose displacement column holds metres: amplitude 0.001 "mm"; a note, not an error
    lines = (DATA / "rig" / "a1mm_f2hz.csv").read_text().splitlines()
    out = [lines[0], lines[1]]
    for line in lines[2:]:
        t, z, f = line.split(",")
        out.append(f"{t},{float(z) * 1e-3:.9g},{f}")
    p = tmp_path / "metres.csv"
    p.write_text("\n".join(out) + "\n")
    r = cli("analyze", p)
    assert r.exit_code == 0, r.stderr
    assert "note:" in r.stderr and "metres" in r.stderr
    # and a force in kN
    out = [lines[0], lines[1]] + [
        f"{ln.split(',')[0]},{ln.split(',')[1]},{float(ln.split(',')[2]) * 1e-3:.9g}" for ln in lines[2:]
    ]
    p.write_text("\n".join(out) + "\n")
    r = cli("analyze", p)
    assert r.exit_code == 0 and "kN" in r.stderr
    r = cli("analyze", DATA / "rig" / "a1mm_f2hz.csv")
    assert "note:" not in r.stderr


def test_fit_figure8_writes_a_complete_model_that_check_accepts(tmp_path, cli):
    # the bellows identified from the DMA and the pleat tests are in calibrated.toml, and
    # `airspring check` accepts it; Figure 8 is drawn from a dense frequency grid
    out = tmp_path / "o"
    r = cli(
        "fit",
        "figure8",
        ROOT / "examples" / "lfd_2chamber.toml",
        "--rig",
        DATA / "rig",
        "--dma",
        DATA / "dma" / "bellows_dma.csv",
        "--pleat",
        DATA / "pleat",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    assert {p.name for p in out.iterdir()} == {
        "figure8.png",
        "calibration_bellows.csv",
        "calibration_coulomb.csv",
        "calibrated.toml",
    }
    assert "intervals include the identified bellows' uncertainty" in r.stdout
    model = build_model(tomllib.loads((out / "calibrated.toml").read_text()))
    assert sorted(e.kind for e in model.elements) == ["masing", "maxwell", "spring"]
    check = cli("check", out / "calibrated.toml")
    assert check.exit_code == 0 and "configuration OK" in check.stdout
    assert (out / "figure8.png").stat().st_size > 20_000


def test_fit_lfd_compare_heat_laws_prefers_the_law_that_made_the_records(tmp_path, cli):
    # the synthetic records come from the constant law (h = 12 W/(m^2 K)); at 0.1 and 0.3 Hz, where the heat
    # transfer shapes c_dyn, the constant law fits them to their noise and conduction cannot (its transition
    # spreads over decades): the constant law ranks first by a wide AICc margin (147 on all 28 records)
    import pandas as pd

    r = cli(
        "fit",
        "lfd",
        _truth_config(tmp_path),
        DATA / "rig",
        "--param",
        "discharge_coefficient",
        "--fmax",
        0.3,
        "--compare-heat-laws",
        "--out",
        tmp_path / "out",
    )
    assert r.exit_code == 0, r.stderr
    assert "better: the constant law" in " ".join(r.stdout.split())
    laws = pd.read_csv(tmp_path / "out" / "heat_laws.csv")
    assert list(laws["law"]) == ["constant", "conduction"] and list(laws.columns) == [
        "law",
        "parameter",
        "value",
        "rss",
        "equations",
        "aicc",
        "converged",
    ]
    assert laws["aicc"][1] - laws["aicc"][0] > 10  # "very strong" evidence on the AICc scale
    assert 10.0 < laws["value"][0] < 14.0  # h back near the 12 W/(m^2 K) that made the records
