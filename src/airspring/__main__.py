"""``python -m airspring``: the ``airspring`` command line (:mod:`airspring.cli`)."""

from .cli import app

if __name__ == "__main__":
    app(prog_name="airspring")
