"""The examples in the docstrings of the kinds' modules run and say what they print."""
import doctest
import importlib

import pytest

MODULES = ["airspring.physics.valves", "airspring.physics.elements", "airspring.io.config",
           "airspring.analysis.linear"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0
