"""``airspring road``: the road files and their bad input."""

import numpy as np
import pytest

from airspring.vehicle.road import iso8608, read_road


def test_road_iso8608_file_is_the_library_road(cli, tmp_path):
    out = tmp_path / "c.csv"
    r = cli("road", "iso8608", "--class", "C", "--length", "60", "--step", "0.1", "--seed", "5", "--out", out)
    assert r.exit_code == 0, r.stderr
    assert "ISO 8608 class C, seed 5" in r.stdout
    back, lib = read_road(out), iso8608("C", 60.0, step=0.1, seed=5)
    assert np.allclose(back.elevation, lib.elevation, rtol=1e-8, atol=1e-14)  # 9 digits in the file


def test_road_sine_and_bump(cli, tmp_path):
    r = cli("road", "sine", "--wavelength", "2", "--amplitude", "1.5", "--length", "10", "--out", tmp_path / "s.csv")
    assert r.exit_code == 0, r.stderr
    road = read_road(tmp_path / "s.csv")
    assert road.height(0.5) == pytest.approx(1.5e-3, rel=1e-6)  # a quarter wavelength
    r = cli(
        "road",
        "bump",
        "--length",
        "0.4",
        "--height",
        "25",
        "--start",
        "1",
        "--run-out",
        "2",
        "--out",
        tmp_path / "b.csv",
    )
    assert r.exit_code == 0, r.stderr
    road = read_road(tmp_path / "b.csv")
    assert road.length == pytest.approx(3.4) and road.height(1.2) == pytest.approx(0.025, rel=1e-6)


@pytest.mark.parametrize(
    "args,match",
    [
        (["iso8608", "--class", "K", "--length", "10"], "road class 'K'"),
        (["iso8608", "--class", "A", "--length", "-5"], "--length = -5 m"),
        (["iso8608", "--class", "A", "--length", "10", "--step", "0"], "--step = 0 m"),
        (["iso8608", "--class", "A", "--length", "10", "--seed", "-1"], "--seed = -1"),
        (["sine", "--wavelength", "0", "--amplitude", "1", "--length", "10"], "--wavelength = 0 m"),
        (["bump", "--length", "1", "--height", "0"], "--height = 0 mm"),
        (["bump", "--length", "1", "--height", "10", "--start", "-1"], "--start = -1 m"),
    ],
)
def test_road_bad_input(cli, tmp_path, args, match):
    out = tmp_path / "r.csv"
    r = cli("road", *args, "--out", out)
    assert r.exit_code == 2
    assert r.stderr.startswith("error: ") and match in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_road_out_is_a_directory(cli, tmp_path):
    r = cli("road", "sine", "--wavelength", "1", "--amplitude", "1", "--length", "5", "--out", tmp_path)
    assert r.exit_code == 2 and "is a directory" in r.stderr


def test_road_file_in_a_new_directory(cli, tmp_path):
    """--out names a file whose directories do not exist yet: they are made, as --out DIR does elsewhere."""
    target = tmp_path / "new" / "sub" / "road.csv"
    r = cli("road", "sine", "--wavelength", "5", "--amplitude", "1", "--length", "20", "--out", target)
    assert r.exit_code == 0, r.stderr
    assert target.read_text().count("\n") > 50


def test_road_file_below_a_file_is_an_error(cli, tmp_path):
    (tmp_path / "afile").write_text("x")
    r = cli(
        "road",
        "sine",
        "--wavelength",
        "5",
        "--amplitude",
        "1",
        "--length",
        "20",
        "--out",
        tmp_path / "afile" / "road.csv",
    )
    assert r.exit_code == 2 and "is not a directory" in r.stderr


def test_road_iso8608_two_tracks_file_is_the_library_road(cli, tmp_path):
    out = tmp_path / "two.csv"
    r = cli(
        "road",
        "iso8608",
        "--class",
        "C",
        "--length",
        "60",
        "--step",
        "0.1",
        "--seed",
        "5",
        "--tracks",
        "2",
        "--track-width",
        "1.5",
        "--out",
        out,
    )
    assert r.exit_code == 0, r.stderr
    assert "two tracks 1.5 m apart" in r.stdout and "left rms" in r.stdout and "right rms" in r.stdout
    assert out.read_text().splitlines()[1] == "distance_m,left_mm,right_mm"
    back, lib = read_road(out), iso8608("C", 60.0, step=0.1, seed=5, tracks=2, track_width=1.5)
    assert back.n_tracks == 2
    assert np.allclose(back.elevation, lib.elevation, rtol=1e-8, atol=1e-14)  # 9 digits in the file
    # the left track is the one-track road of the same seed; the default width is 1.6 m
    one = read_road(_write(cli, tmp_path / "one.csv", "--tracks", "1"))
    assert one.n_tracks == 1 and np.allclose(one.elevation, back.elevation[0], rtol=1e-8, atol=1e-14)
    default = read_road(_write(cli, tmp_path / "d.csv", "--tracks", "2"))
    assert np.allclose(
        default.elevation, iso8608("C", 60.0, step=0.1, seed=5, tracks=2).elevation, rtol=1e-8, atol=1e-14
    )


def _write(cli, out, *args):
    r = cli("road", "iso8608", "--class", "C", "--length", "60", "--step", "0.1", "--seed", "5", *args, "--out", out)
    assert r.exit_code == 0, r.stderr
    return out


@pytest.mark.parametrize(
    "args,match",
    [
        (["--tracks", "3"], "--tracks = 3: expected 1 (one track) or 2"),
        (["--tracks", "0"], "--tracks = 0: expected 1 (one track) or 2"),
        (["--tracks", "2", "--track-width", "0"], "--track-width = 0 m"),
        (["--tracks", "2", "--track-width", "-1.6"], "--track-width = -1.6 m"),
        (["--tracks", "2", "--track-width", "nan"], "--track-width = nan m"),
        (["--track-width", "1.6"], "--track-width = 1.6 m: only with --tracks 2"),
    ],
)
def test_road_two_tracks_bad_input(cli, tmp_path, args, match):
    out = tmp_path / "r.csv"
    r = cli("road", "iso8608", "--class", "C", "--length", "10", *args, "--out", out)
    assert r.exit_code == 2
    assert r.stderr.startswith("error: ") and match in r.stderr and "Traceback" not in r.stderr
    assert r.stderr.count("\n") <= 1
    assert not out.exists() and list(tmp_path.iterdir()) == []
