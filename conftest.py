"""Repository-wide pytest set-up: docstring examples run from the repository root, and no test may skip."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent


@pytest.fixture(autouse=True)
def _doctests_from_the_repository_root(request, monkeypatch):
    """Docstring examples name the repository's files (``examples/lfd_2chamber.toml``): run them from its root."""
    from _pytest.doctest import DoctestItem
    if isinstance(request.node, DoctestItem):
        monkeypatch.chdir(ROOT)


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
