"""Fixtures: the reference configuration, the synthetic test data, the command line."""

from pathlib import Path

import pytest


@pytest.fixture
def reference_config_path() -> Path:
    """``examples/lfd_2chamber.toml`` of this repository."""
    return Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml"


@pytest.fixture
def data_dir() -> Path:
    """``tests/data``: the synthetic records, DMA table and pleat tests (tests/data/README.md)."""
    return Path(__file__).resolve().parent / "data"


@pytest.fixture
def cli():
    """Run the ``airspring`` command in-process: ``cli(*args)`` -> click Result (stdout and stderr apart)."""
    from typer.testing import CliRunner

    from airspring.cli import app

    def run(*args):
        try:  # click < 8.2 mixes stderr into stdout unless told not to
            runner = CliRunner(mix_stderr=False)
        except TypeError:
            runner = CliRunner()
        return runner.invoke(app, [str(a) for a in args], catch_exceptions=False)

    return run


@pytest.fixture(autouse=True, scope="session")
def _compile_notice_said():
    """The compile notice counts as said in the test process: the in-process commands' stderr is asserted line
    by line, whichever test happens to compile first (the notice's own tests set its state themselves)."""
    from airspring import _notice

    _notice._state["said"] = True
    yield


@pytest.fixture
def road_csv(tmp_path):
    """A synthetic road: a 1 - cos bump of 5 mm over 20 m (distance_m, height_mm)."""
    import numpy as np

    x = np.arange(0.0, 20.0, 0.05)
    h = 2.5 * (1 - np.cos(2 * np.pi * np.clip((x - 5) / 0.8, 0, 1)))
    p = tmp_path / "road.csv"
    p.write_text("distance_m,height_mm\n" + "".join(f"{a:.3f},{b:.5f}\n" for a, b in zip(x, h)))
    return p
