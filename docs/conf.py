"""Sphinx configuration of the airspring documentation site (``docs/build`` builds it into ``site/``).

The user guide is the markdown in this folder (MyST); the command-line and configuration
references are generated from the CLI and the registered kinds when the site is built
(``docs/_ext/generate.py``); the API reference is autosummary over ``airspring.__all__`` with
numpydoc; the gallery (``docs/gallery/*.py``) is run by sphinx-gallery at every build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(DOCS / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import airspring  # noqa: E402

project = "airspring"
author = "airspring developers"
copyright = "airspring developers"  # noqa: A001  (Sphinx's configuration name)
release = version = airspring.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
    "generate",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "gallery", "auto_gallery/*.ipynb"]
templates_path = ["_templates"]

# -- MyST: the markdown user guide -------------------------------------------------------------
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
# links in the guide to repository files outside docs/ (examples/, tests/, src/, README.md) are
# plain references to the repository, not pages of the site
suppress_warnings = ["myst.xref_missing", "myst.header"]

# -- API reference: autosummary + numpydoc ---------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True}
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types (and the units)
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks = set()  # docstring coverage is tested by the test suite, not by the build

# -- gallery --------------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": ["gallery"],
    "gallery_dirs": ["auto_gallery"],
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("scrapers.figure_scraper",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "reset_modules": (),
    "capture_repr": (),
    "show_memory": False,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "example_extensions": {".py"},
}

# -- HTML ---------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"airspring {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_static_path = []
html_show_sourcelink = False
html_copy_source = False


# -- a dataclass's fields are its Parameters, documented once --------------------------------------
def _dataclass_fields() -> set:
    import dataclasses

    names = set()
    for name in airspring.__all__:
        obj = getattr(airspring, name)
        if isinstance(obj, type) and dataclasses.is_dataclass(obj):
            names.update(f.name for f in dataclasses.fields(obj))
    return names


_FIELDS = _dataclass_fields()


def _skip_fields(app, what, name, obj, skip, options):
    """Leave out a class's data members that are dataclass fields (their Parameters entry says it)."""
    if what == "class" and name in _FIELDS and not (callable(obj) or isinstance(obj, property)):
        return True
    return None


def setup(app):
    app.connect("autodoc-skip-member", _skip_fields)
