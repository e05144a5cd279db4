"""Shared fixtures: the reference configuration and the shared project directory."""
from pathlib import Path

import pytest


@pytest.fixture
def reference_config_path() -> Path:
    """``examples/lfd_2chamber.toml`` of this repository."""
    return Path(__file__).resolve().parents[1] / "examples" / "lfd_2chamber.toml"


@pytest.fixture
def shared_dir() -> Path:
    """The ``../shared`` directory next to the repository root."""
    return Path(__file__).resolve().parents[1].parent / "shared"
