"""Every command that prints a table, on an 80- and a 60-column terminal (``COLUMNS``).

A table wider than the terminal is printed in blocks of columns, the key columns (what names a row)
repeated in each; nothing is cut. The check is exact: every whitespace-separated word of the output at
200 columns (where every table fits whole) is also a word of the narrow output (a number cut to
``1.2…`` or folded onto two lines would be a different word), no line is wider than the terminal, no
ellipsis appears, and the exit status is the same.
"""

import io
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
LFD = ROOT / "examples" / "lfd_2chamber.toml"
CAR = ROOT / "examples" / "quarter_car.toml"
DATA = ROOT / "tests" / "data"
WIDE = 200


@pytest.fixture(scope="module")
def road(tmp_path_factory):
    """A sine road: 5 mm, 2 m wavelength, 10 m (a short ride)."""
    x = np.arange(0.0, 10.0, 0.04)
    p = tmp_path_factory.mktemp("road") / "road.csv"
    p.write_text("distance_m,height_mm\n" + "".join(f"{a:.3f},{5 * np.sin(np.pi * a):.6f}\n" for a in x))
    return p


COMMANDS = {
    "check": ["check", LFD],
    "linear": ["linear", LFD],
    "harmonic": ["harmonic", LFD, "-a", "1", "-f", "17.5"],
    # the frequencies and amplitudes of a user's report: headers must keep their amplitude, numbers their digits
    "sweep": [
        "sweep",
        LFD,
        "-a",
        "1",
        "-a",
        "2",
        "-a",
        "3",
        "-f",
        "0.0125",
        "-f",
        "1.259",
        "-f",
        "79.43",
        "--workers",
        "1",
    ],
    "analyze directory": ["analyze", DATA / "rig"],
    "analyze file": ["analyze", DATA / "rig" / "a1mm_f5hz.csv"],
    "fit dma": ["fit", "dma", DATA / "dma" / "bellows_dma.csv"],
    "fit pleat": ["fit", "pleat", DATA / "pleat"],
    "fit lfd": ["fit", "lfd", LFD, DATA / "rig", "-p", "discharge_coefficient", "--fmin", "4"],
    "vehicle response": ["vehicle", "response", CAR, "-a", "1", "-f", "1", "-f", "17.5", "--workers", "1"],
    "vehicle ride": ["vehicle", "ride", CAR, "--road", "ROAD", "--speed", "50"],
    "vehicle optimize": [
        "vehicle",
        "optimize",
        CAR,
        "--vary",
        "valve[0].area=2mm^2:10mm^2",
        "--road",
        "ROAD",
        "--speed",
        "54",
        "--population",
        "3",
        "--generations",
        "1",
        "--judder-points",
        "2",
        "--workers",
        "1",
        "--out",
        "OUT",
    ],
}


def _run(cli, monkeypatch, args, columns):
    monkeypatch.setenv("COLUMNS", str(columns))
    return cli(*args)


def _words(text):
    """The words of ``text``, without the tables' header rules (whose length is the table's width) and the
    seconds a design search took (its table's title)."""
    text = re.sub(r"non-dominated,\s+\S+\s+s\b", "non-dominated, T s", text)
    return {w for w in text.split() if set(w) != {"─"}}


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_narrow_terminal_cuts_nothing(cli, monkeypatch, road, tmp_path, name):
    args = [{"ROAD": road, "OUT": tmp_path / "out"}.get(a, a) if isinstance(a, str) else a for a in COMMANDS[name]]
    wide = _run(cli, monkeypatch, args, WIDE)
    assert wide.exit_code in (0, 3), wide.stderr
    assert "…" not in wide.stdout
    for columns in (80, 60):
        r = _run(cli, monkeypatch, args, columns)
        assert r.exit_code == wide.exit_code, r.stderr
        assert "Traceback" not in r.stderr
        assert "…" not in r.stdout
        assert max(len(line.rstrip()) for line in r.stdout.splitlines()) <= columns
        missing = _words(wide.stdout) - _words(r.stdout)
        assert not missing, f"{name} at COLUMNS={columns} lost {sorted(missing)[:10]}"


def test_sweep_prints_one_block_per_amplitude_at_60_columns(cli, monkeypatch):
    # f Hz + c_dyn + W_d of one amplitude is 38 columns wide, of two 73: at 60 columns each amplitude is a
    # block of its own, its two columns together, the frequency column first in each
    r = _run(cli, monkeypatch, COMMANDS["sweep"], 60)
    assert r.exit_code in (0, 3), r.stderr
    heads = [line.split() for line in r.stdout.splitlines() if line.strip().startswith("f Hz")]
    assert heads == [["f", "Hz", "c_dyn", "N/mm", f"{a}", "mm", "W_d", "J", f"{a}", "mm"] for a in (1, 2, 3)]
    for f in ("0.0125", "1.259", "79.43"):
        assert len(re.findall(rf"^\s*{re.escape(f)}\s", r.stdout, flags=re.M)) == 3


def test_response_keeps_its_flag_column(cli, monkeypatch):
    # the converged/valid column comes in a block with the road amplitude and the frequency (and the energy
    # balance beside it), never dropped
    r = _run(cli, monkeypatch, COMMANDS["vehicle response"], 60)
    assert r.exit_code in (0, 3), r.stderr
    lines = r.stdout.splitlines()
    head = [k for k, line in enumerate(lines) if "converged, valid" in line]
    assert len(head) == 1 and lines[head[0]].split()[:4] == ["road", "mm", "f", "Hz"]
    at = lines[head[0]].index("converged, valid")  # a text column: its cells start under its header
    flags = [line[at:].split()[0] for line in lines[head[0] + 2 : head[0] + 4]]
    assert all(f in ("yes", "NO") for f in flags) and len(flags) == 2


def test_a_table_too_wide_for_one_column_folds_its_numbers():
    # a single number longer than the terminal: folded onto two lines, every digit kept, in order
    from rich.console import Console

    from airspring.cli.support import table

    digits = "1234567890" * 7
    c = Console(width=40, record=True, highlight=False, markup=False, file=io.StringIO())
    c.print(table(None, ["key", "value"], [["a", digits]], right=(1,)))
    text = c.export_text()
    assert "…" not in text
    assert "".join(re.findall(r"\d+", text.replace("a ", ""))) == digits


def _render(width, *args, **kw):
    from rich.console import Console

    from airspring.cli.support import table

    c = Console(width=width, record=True, highlight=False, markup=False, file=io.StringIO())
    c.print(table(None, *args, **kw))
    return c.export_text()


def test_text_columns_wrap_before_the_table_is_split():
    # two 57-character text columns beside a number, at 70 columns: each text column can have 20 characters
    # (at least 16), so the table stays one block, the number whole on the row's first line, the text wrapped;
    # at 60 columns they would get 14 and the table is split instead
    note = "a note of several words that is too long for the terminal"
    text = _render(70, ["quantity", "value", "note", "more"], [["c_inf", "456.9612345", note, note]], right=(1,))
    lines = [line.rstrip() for line in text.splitlines() if line.strip()]
    assert lines[0].split() == ["quantity", "value", "note", "more"]
    assert lines[2].split()[:2] == ["c_inf", "456.9612345"]
    assert max(len(line) for line in lines) <= 70
    words = " ".join(text.split())
    assert words.count("456.9612345") == 1 and all(w in text.split() for w in note.split())
    assert (
        len(
            [
                h
                for h in _render(
                    60, ["quantity", "value", "note", "more"], [["c_inf", "456.9612345", note, note]], right=(1,)
                ).splitlines()
                if h.split()[:1] == ["quantity"]
            ]
        )
        == 2
    )


def test_groups_stay_together_and_keys_repeat():
    # key = 2 columns repeated in each block; group = 2 columns never split across blocks
    cols = ["a mm", "f Hz"] + [f"{q} {k}" for k in range(4) for q in ("c_dyn N/mm", "W_d J")]
    row = ["1", "2"] + [f"{k}.{k}{k}{k}{k}" for k in range(8)]
    text = _render(60, cols, [row], right=range(10), key=2, group=2)
    heads = [line.split() for line in text.splitlines() if line.strip().startswith("a mm")]
    assert len(heads) > 1
    for h in heads:
        assert h[:4] == ["a", "mm", "f", "Hz"]
        # after the keys: whole pairs "c_dyn N/mm k W_d J k"
        pairs = h[4:]
        assert len(pairs) % 6 == 0
        for i in range(0, len(pairs), 6):
            assert pairs[i] == "c_dyn" and pairs[i + 3] == "W_d" and pairs[i + 2] == pairs[i + 5]
