"""Build the FMU of an LFD configuration with pythonfmu (FMI 2.0 co-simulation).

The FMU holds the configuration (``resources/lfd.toml``, written from the loaded model in SI so
it reads back exactly), a three-line script that names the slave class
(:class:`~airspring.fmu.slave.LFDSlave`), pythonfmu's Python package and its binary. The binary
runs the slave in the Python of the host process (or, in a host that is not Python, in the Python
its ``libpython`` comes from), which must have airspring (and numpy, numba, ...) installed:
docs/fmu.md.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

from .slave import CONFIG_RESOURCE

__all__ = ["build_fmu", "MODEL_IDENTIFIER"]

#: modelIdentifier of the FMU (the name of its binary)
MODEL_IDENTIFIER = "AirspringLFD"
_SCRIPT = f'''"""airspring LFD force element (FMI 2.0 co-simulation, built by pythonfmu)."""
from airspring.fmu.slave import LFDSlave, pin_module

pin_module(__name__)


class {MODEL_IDENTIFIER}(LFDSlave):
    """The LFD of resources/{CONFIG_RESOURCE}."""
'''


def build_fmu(model, out, fmi: int = 2) -> Path:
    """Write the FMU of ``model`` to ``out`` (a ``.fmu`` path); returns the path.

    Parameters
    ----------
    model : LFD
        The configured LFD (:func:`~airspring.io.config.load_config`).
    out : str or Path
        The FMU file to write; written whole or not at all (built in a temporary directory, then
        moved into place).
    fmi : int
        FMI version; 2 (pythonfmu).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from airspring import load_config
    >>> path = build_fmu(load_config("examples/lfd_2chamber.toml"), pathlib.Path(tempfile.mkdtemp()) / "lfd.fmu")
    >>> path.suffix
    '.fmu'
    """
    from pythonfmu import FmuBuilder

    from ..io.config import model_to_toml
    if fmi != 2:
        raise ValueError(f"fmi = {fmi}: expected 2 (FMI 2.0 co-simulation)")
    out = Path(out)
    if out.suffix != ".fmu":
        raise ValueError(f"{out}: expected a file name ending in .fmu")
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="airspring_fmu_") as tmp:
        tmp = Path(tmp)
        src, res = tmp / "src", tmp / "res"
        src.mkdir()
        res.mkdir()
        script = src / "airspring_lfd_fmu.py"
        script.write_text(_SCRIPT, encoding="utf-8")
        (res / CONFIG_RESOURCE).write_text(model_to_toml(model), encoding="utf-8")
        built = tmp / f"{MODEL_IDENTIFIER}.fmu"
        try:
            FmuBuilder.build_FMU(script, dest=built, project_files=[res / CONFIG_RESOURCE],
                                 canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                                 canHandleVariableCommunicationStepSize=True)
        finally:
            if str(src) in sys.path:
                sys.path.remove(str(src))
        partial = out.with_name(f".{out.name}.part")   # same directory: the rename is atomic
        try:
            shutil.copyfile(built, partial)
            os.replace(partial, out)
        except BaseException:
            partial.unlink(missing_ok=True)
            raise
    return out
