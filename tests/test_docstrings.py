"""Every public callable of the flat namespace ``airspring`` documents every parameter (numpydoc).

Like python-control's ``docstrings_test.py``: the signature of each function (a class: its constructor) is
compared with the names its docstring documents in a numpydoc ``Parameters`` section (for a class also
``Attributes``, its own or its base classes': a dataclass's fields are its constructor's parameters);
``a, b : float`` documents both and ``**kw`` is documented as ``**kw``. Every public callable also carries
type hints (PEP 484) on its parameters and, a function, on its result. The names listed in ``UNDOCUMENTED``
are known gaps; the test fails when one of them is documented, so that the entry goes with the gap.

Every public function returning something documents it in a ``Returns`` section; every public callable
also has an ``Examples`` section with at least one ``>>>`` line: the examples run as
doctests (``pytest --doctest-modules``), so what they show is checked. ``NO_EXAMPLE`` lists known gaps the
same way as ``UNDOCUMENTED``.
"""

import inspect
import warnings

import pytest
from numpydoc.docscrape import NumpyDocString

import airspring

#: public callable -> parameters its docstring does not document yet (none today: a gap found is listed here,
#: and the test fails once it is documented, so that the entry goes with the gap).
UNDOCUMENTED: dict[str, set[str]] = {}

#: public callables without an ``Examples`` section yet (none today); the test fails once one gains an example.
NO_EXAMPLE: set[str] = set()

NAMES = sorted(n for n in airspring.__all__ if callable(getattr(airspring, n)))


def _target(obj):
    """What the user calls: the function, or the class (its ``__init__``'s parameters)."""
    return obj


def _parameters(obj) -> list[inspect.Parameter]:
    sig = inspect.signature(_target(obj))
    return [p for name, p in sig.parameters.items() if name not in ("self", "cls")]


def _documented(obj) -> set[str]:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a section numpydoc cannot read fails the test
        doc = NumpyDocString(inspect.getdoc(obj) or "")
    sections = ["Parameters", "Other Parameters"] + (["Attributes"] if inspect.isclass(obj) else [])
    names = set()
    for section in sections:
        for entry in doc[section]:
            names.update(n.strip() for n in entry.name.split(","))
    if inspect.isclass(obj):  # a subclass's fields may be documented by its bases
        for base in obj.__mro__[1:]:
            if base.__module__.startswith("airspring"):
                names |= _documented(base)
    return names


def _written(p: inspect.Parameter) -> str:
    return {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name


def test_the_flat_namespace_has_callables():
    assert {"characterize", "sweep", "LFD", "ride", "optimize"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_every_parameter_is_documented(name):
    obj = getattr(airspring, name)
    documented = _documented(obj)
    missing = {_written(p) for p in _parameters(obj)} - documented
    missing = {m for m in missing if m.lstrip("*") not in documented}  # "kw" for "**kw" is accepted too
    known = UNDOCUMENTED.get(name, set())
    assert missing <= known, f"{name}: parameters not in the docstring's Parameters section: {sorted(missing - known)}"
    assert known <= missing, f"{name}: now documented, remove from UNDOCUMENTED: {sorted(known - missing)}"
    extra = documented - {p.name for p in _parameters(obj)} - {_written(p) for p in _parameters(obj)}
    if not inspect.isclass(obj):  # a class may document attributes that are no parameters
        assert not extra, f"{name}: the docstring documents parameters it does not have: {sorted(extra)}"


@pytest.mark.parametrize("name", NAMES)
def test_every_parameter_has_a_type_hint(name):
    obj = getattr(airspring, name)
    bare = [p.name for p in _parameters(obj) if p.annotation is inspect.Parameter.empty]
    assert not bare, f"{name}: parameters without a type hint: {bare}"
    if not inspect.isclass(obj):
        assert inspect.signature(obj).return_annotation is not inspect.Signature.empty, f"{name}: no return hint"


def _examples(obj) -> str:
    """The text of the docstring's ``Examples`` section (empty if it has none)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return "\n".join(NumpyDocString(inspect.getdoc(obj) or "")["Examples"])


@pytest.mark.parametrize("name", NAMES)
def test_every_callable_has_an_example(name):
    has = any(line.lstrip().startswith(">>> ") for line in _examples(getattr(airspring, name)).splitlines())
    if name in NO_EXAMPLE:
        assert not has, f"{name}: now has an example, remove it from NO_EXAMPLE"
    else:
        assert has, f"{name}: no Examples section with a '>>>' line in its docstring"


@pytest.mark.parametrize("name", [n for n in NAMES if not inspect.isclass(getattr(airspring, n))])
def test_every_function_documents_what_it_returns(name):
    obj = getattr(airspring, name)
    if inspect.signature(obj).return_annotation in (None, "None"):
        return  # a function returning nothing has nothing to document
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        doc = NumpyDocString(inspect.getdoc(obj) or "")
    assert doc["Returns"] or doc["Yields"], f"{name}: no Returns section in its docstring"


def test_the_example_check_sees_a_missing_example():
    def f(a: float) -> float:
        """Double.

        Parameters
        ----------
        a : float
            [m].

        Notes
        -----
        >>> f(1.0)  # an example outside the Examples section does not count
        2.0
        """
        return 2 * a

    def g(a: float) -> float:
        """Double.

        Examples
        --------
        >>> g(1.0)  # [m]
        2.0
        """
        return 2 * a

    assert ">>>" not in _examples(f) and _examples(g).startswith(">>> g(1.0)")


def test_the_check_sees_a_missing_parameter():
    def f(a: float, b: float) -> float:
        """Sum.

        Parameters
        ----------
        a : float
            [m].
        """
        return a + b

    assert _documented(f) == {"a"}
    assert {p.name for p in _parameters(f)} - _documented(f) == {"b"}
