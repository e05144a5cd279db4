"""The generated reference pages of the documentation site (docs/_ext/generate.py) against the code.

The pages are generated from the command line and the configuration reader, so these tests check
them against what a user meets independently of that generation: the options each command's own
``--help`` prints, and the keys of the bundled configuration files.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))
import generate  # noqa: E402

from airspring.cli import app  # noqa: E402
from airspring.io.quantities import load_toml  # noqa: E402


@pytest.fixture(scope="module")
def cli_page() -> str:
    return generate.cli_markdown()


@pytest.fixture(scope="module")
def config_page() -> str:
    return generate.configuration_markdown()


COMMANDS = [
    ["check"],
    ["linear"],
    ["harmonic"],
    ["sweep"],
    ["simulate"],
    ["analyze"],
    ["fmu"],
    ["fit", "dma"],
    ["fit", "pleat"],
    ["fit", "lfd"],
    ["fit", "figure8"],
    ["vehicle", "response"],
    ["vehicle", "ride"],
    ["vehicle", "optimize"],
    ["road", "iso8608"],
    ["road", "sine"],
    ["road", "bump"],
]


@pytest.mark.parametrize("command", COMMANDS, ids=" ".join)
def test_every_option_of_the_help_is_in_the_cli_reference(cli_page, command):
    """Each long option that ``airspring COMMAND --help`` prints appears in the command's section."""
    result = CliRunner().invoke(app, [*command, "--help"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    options = set(re.findall(r"(--[a-z][a-z0-9-]*)", result.output)) - {"--help"}
    assert options, result.output
    title = "## `airspring " + " ".join(command) + "`"
    assert title in cli_page
    section = cli_page.split(title, 1)[1].split("\n## `", 1)[0]
    missing = sorted(o for o in options if f"{o} " not in section and f"{o}`" not in section)
    assert not missing, f"airspring {' '.join(command)}: options of --help not in the reference: {missing}"


def test_every_command_has_a_section(cli_page):
    """The walk reaches every command, the sub-commands of the groups too."""
    sections = set(re.findall(r"^## `airspring ?([^`]*)`", cli_page, flags=re.M))
    assert {" ".join(c) for c in COMMANDS} | {"fit", "vehicle", "road", ""} <= sections, sections


def _keys(data: dict, prefix=""):
    """(section path, key) of every leaf key of a configuration, arrays of tables by their name."""
    for key, value in data.items():
        if isinstance(value, dict) and key not in ("displacement_area", "bearing_area", "schedule"):
            yield from _keys(value, f"{prefix}{key}.")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for table in value:
                yield from _keys(table, f"{prefix}{key}.")
        else:
            yield prefix.rstrip("."), key


CONFIGS = sorted(ROOT.glob("examples/*.toml")) + [ROOT / "tests" / "data" / "truth.toml"]


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_every_key_of_the_bundled_configurations_is_documented(config_page, path):
    """Every key of a bundled configuration has a row in the configuration reference (its section's
    table, or the table of its kind)."""
    data = load_toml(path)
    data.pop("noise", None)  # truth.toml's note on the noise levels, not a model key
    missing = []
    for section, key in _keys(data):
        if section == "" and key == "name":
            assert "## `name`" in config_page
            continue
        if f"| `{key}` |" not in config_page:
            missing.append(f"{section}.{key}")
    assert not missing, f"{path.name}: keys without a row in the configuration reference: {missing}"


def test_configuration_defaults_are_the_readers(config_page):
    """The defaults shown are those the reader applies (a model built from a minimal file): the ones
    a user leaves out of examples/lfd_2chamber.toml's [gas], [ambient] and [heat_transfer]."""
    from airspring.io.config import build_model

    model = build_model(generate._MINIMAL)
    assert f"| `kappa` | – (a number) | `{model.gas.kappa:g}` |" in config_page
    assert f"| `pressure` | `Pa` | `{model.ambient_pressure:g}` |" in config_page
    assert model.ambient_pressure == 1e5 and model.gas.kappa == 1.4  # air at standard conditions
