"""The ``airspring`` command, built from its sub-command modules.

``model`` (check, linear), ``rig`` (harmonic, sweep, simulate), ``identify`` (analyze, fit ...),
``vehicle`` (vehicle response, vehicle ride, vehicle optimize), ``study`` (study sensitivity),
``road`` (iso8608, sine, bump), ``fmu`` (the FMU of a configuration).

Amplitudes in mm, frequencies in Hz, forces in N, stiffnesses in N/mm, energies in J, as
engineers write them; the library underneath works in SI. Results go to stdout, progress and
bookkeeping to stderr. Every user mistake prints one ``error: <message>`` line on stderr and
exits with status 2, and a command that fails writes no output files: everything is computed
first, then the ``--out`` directory is written in one go.
"""

from __future__ import annotations

import atexit
import gc

# A command's start-up creates about a million long-lived objects (typer, numba, scipy, pint): at the default
# threshold (700 allocations) the collector runs through them thousands of times, ~0.14 s of the 1.8 s of CPU
# of `airspring check` (benchmarks/README.md, warm command line); 50 000 leaves a collection every 50 000.
gc.set_threshold(50_000, 20, 20)
# A process that has loaded numba's compiled code spends 0.2-0.5 s in the final garbage collection
# at exit; frozen objects are left out of it.
atexit.register(gc.freeze)

from typing import Annotated  # noqa: E402

import typer  # noqa: E402

app = typer.Typer(
    name="airspring",
    add_completion=False,
    no_args_is_help=True,
    rich_markup_mode=None,
    help="Thermo-fluid-dynamic simulation of air spring air damping systems (LFD). "
    "Amplitudes in mm, frequencies in Hz; pressures absolute.",
)


def _version(value: bool):
    if value:
        from .. import __version__

        typer.echo(f"airspring {__version__}")
        raise typer.Exit()


@app.callback()
def main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
):
    """Thermo-fluid-dynamic simulation of air spring air damping systems (LFD)."""
    from .. import _notice

    _notice.enable()  # a first run's compilation of the kernels is said on stderr, once


# the sub-command modules, each with ``register(app)``; imported here, none imports this package back
from . import fmu, identify, model, rig, road, study, vehicle  # noqa: E402

for _module in (model, rig, identify, vehicle, study, road, fmu):
    _module.register(app)

__all__ = ["app", "main"]
