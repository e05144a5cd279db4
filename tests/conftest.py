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


# -- no skipped test -----------------------------------------------------------------------------
# A clone of the repository alone must run every test: a skip would hide missing data or a missing
# dependency, so any skip fails the session (the README's test command and .ci/run alike).
_skipped = []


def pytest_runtest_logreport(report):
    if report.skipped and not hasattr(report, "wasxfail"):
        _skipped.append(report.nodeid)


def pytest_sessionfinish(session, exitstatus):
    if _skipped and exitstatus == 0:
        session.exitstatus = 1


def pytest_terminal_summary(terminalreporter):
    if _skipped:
        terminalreporter.write_line(f"FAILED: {len(_skipped)} skipped test(s); this project runs every test "
                                    f"(a skip hides missing data or a missing dependency): "
                                    + ", ".join(_skipped[:5]), red=True)
