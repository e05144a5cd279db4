"""Public names imported on first use (PEP 562): the flat namespaces of the package and its sub-packages."""

from __future__ import annotations

import importlib

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict, namespace: dict):
    """``(__getattr__, __dir__)`` of a module whose public names (``exports``: name -> module, relative to
    ``package``) are imported on first use and kept in ``namespace`` (the module's globals)."""

    def __getattr__(name):
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__
