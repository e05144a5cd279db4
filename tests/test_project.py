"""The project's metadata has one source: the version is ``airspring.__version__``, which the packaging metadata
reads, ``airspring --version`` prints, and the changelog and the citation file name."""

import re
import tomllib
from pathlib import Path

import airspring

ROOT = Path(__file__).resolve().parents[1]


def test_the_packaging_metadata_reads_the_version_from_the_package():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert "version" not in project["project"], "a second, static version in pyproject.toml"
    assert "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "airspring.__version__"}
    assert re.fullmatch(r"\d+\.\d+\.\d+", airspring.__version__)


def test_version_option_prints_the_package_version(cli):
    r = cli("--version")
    assert r.exit_code == 0
    assert r.stdout == f"airspring {airspring.__version__}\n"


def test_changelog_and_citation_name_the_version():
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    releases = re.findall(r"^## (\S+)", changelog, re.M)
    assert releases[0] == "Unreleased"
    assert releases[1] == airspring.__version__, "the latest release in CHANGELOG.md is not the package's version"
    citation = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.search(rf"^version: {re.escape(airspring.__version__)}$", citation, re.M)
    # the paper the model implements is the preferred citation
    assert "The dynamic performance of air spring air damping systems by means of small excitations" in citation
    assert re.search(r"^preferred-citation:\n  type: conference-paper$", citation, re.M)
