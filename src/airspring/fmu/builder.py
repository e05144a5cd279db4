"""Build the FMU of an LFD configuration: FMI 2.0 with pythonfmu, FMI 3.0 with pythonfmu3 (co-simulation).

The FMU holds the configuration (``resources/lfd.toml``, written from the loaded model in SI so
it reads back exactly), a short script that names the slave class
(:class:`~airspring.fmu.fmi2.LFDSlave` or :class:`~airspring.fmu.fmi3.LFDSlave3`), the builder's
Python package and its binary. The binary runs the slave in the Python of the host process (or,
in a host that is not Python, in the Python its ``libpython`` comes from), which must have
airspring (and numpy, numba, ...) installed: docs/fmu.md.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

from .core import CONFIG_RESOURCE, INPUT_KINDS, area_input_problem

__all__ = ["build_fmu", "MODEL_IDENTIFIER", "FMI_VERSIONS"]

#: modelIdentifier of the FMU (the name of its binary)
MODEL_IDENTIFIER = "AirspringLFD"


@dataclass(frozen=True)
class _Version:
    """One FMI version: the builder package, the slave class, the script module's name, the builder's options."""

    label: str
    package: str
    slave: str
    module: str
    base: str
    options: tuple

    def script(self, inputs: str, area_inputs: tuple = ()) -> str:
        return (
            f'"""airspring LFD force element ({self.label} co-simulation, built by {self.package})."""\n'
            f"from {self.package} import {self.base}\n"
            f"from airspring.fmu.{self.slave.rsplit('.', 1)[0]} "
            f"import {self.slave.rsplit('.', 1)[1]}, pin_module\n\n"
            f"pin_module(__name__)\n\n\n"
            f"class {MODEL_IDENTIFIER}({self.slave.rsplit('.', 1)[1]}, {self.base}):\n"
            f'    """The LFD of resources/{CONFIG_RESOURCE}."""\n\n'
            f"    inputs = {inputs!r}\n" + (f"    area_inputs = {tuple(area_inputs)!r}\n" if area_inputs else "")
        )

    def build(self, script: Path, folder: Path, project_files: list) -> Path:
        """Build into ``folder`` (both builders name the file after the model identifier); returns the file."""
        import importlib

        builder = importlib.import_module(self.package).FmuBuilder
        builder.build_FMU(script, dest=folder, project_files=project_files, **dict(self.options))
        return folder / f"{MODEL_IDENTIFIER}.fmu"


#: the FMI versions ``build_fmu`` can write (registry: version -> how)
FMI_VERSIONS = {
    2: _Version(
        "FMI 2.0",
        "pythonfmu",
        "fmi2.LFDSlave",
        "airspring_lfd_fmi2",
        "Fmi2Slave",
        (
            ("canGetAndSetFMUstate", True),
            ("canSerializeFMUstate", True),
            ("canHandleVariableCommunicationStepSize", True),
        ),
    ),
    3: _Version(
        "FMI 3.0",
        "pythonfmu3",
        "fmi3.LFDSlave3",
        "airspring_lfd_fmi3",
        "Fmi3Slave",
        (
            ("canGetAndSetFMUState", True),
            ("canSerializeFMUState", True),
            ("canHandleVariableCommunicationStepSize", True),
        ),
    ),
}


def build_fmu(model, out, fmi: int = 2, inputs: str = "compression", area_inputs=()) -> Path:
    """Write the co-simulation FMU of ``model`` to ``out`` (a ``.fmu`` path); returns the path.

    Parameters
    ----------
    model : LFD
        The configured LFD (:func:`~airspring.io.config.load_config`).
    out : str or Path
        The FMU file to write; written whole or not at all (built in a temporary directory, then
        moved into place).
    fmi : int
        FMI version: 2 (pythonfmu) or 3 (pythonfmu3).
    inputs : str
        ``"compression"``: inputs ``z``, ``zdot``; ``"attachments"``: the displacements and
        velocities of the two attachments (:data:`~airspring.fmu.core.INPUT_KINDS`).
    area_inputs : sequence of int
        Orifice valves (indices) whose open area is an input ``valve<k>_area`` [m^2] (a host's controller
        drives it; its start value is the configured area).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from airspring import load_config
    >>> path = build_fmu(load_config("examples/lfd_2chamber.toml"), pathlib.Path(tempfile.mkdtemp()) / "lfd.fmu")
    >>> path.suffix
    '.fmu'
    """
    from ..io.config import model_to_toml

    if fmi not in FMI_VERSIONS:
        raise ValueError(f"fmi = {fmi}: expected one of {sorted(FMI_VERSIONS)} (FMI 2.0 or 3.0 co-simulation)")
    if inputs not in INPUT_KINDS:
        raise ValueError(f"inputs = {inputs!r}: expected one of {sorted(INPUT_KINDS)}")
    area_inputs = tuple(dict.fromkeys(area_inputs))  # each valve once, in the order given
    for k in area_inputs:
        problem = area_input_problem(model, k)
        if problem:
            raise ValueError(f"area_inputs: {k!r}: {problem}")
    other = sorted({model.heat_law(i).kind for i in range(model.n_chambers)} - {"constant"})
    if other:  # the runtime loads no scipy (a C host): the conduction law's realization is fitted with it
        raise ValueError(
            f"heat_transfer kind = {other[0]!r}: the FMU runs the constant heat-transfer law only; "
            f'expected kind = "constant" in the configuration of an FMU'
        )
    version = FMI_VERSIONS[fmi]
    out = Path(out)
    if out.suffix != ".fmu":
        raise ValueError(f"{out}: expected a file name ending in .fmu")
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="airspring_fmu_") as tmp_name:
        tmp = Path(tmp_name)
        src, res = tmp / "src", tmp / "res"
        src.mkdir()
        res.mkdir()
        # the module name says all the script says: a process caches modules by name, and a host may
        # load FMUs of different versions or input kinds side by side (the configuration is a resource)
        areas = "".join(f"_area{k}" for k in area_inputs)
        script = src / f"{version.module}_{inputs}{areas}.py"
        script.write_text(version.script(inputs, area_inputs), encoding="utf-8")
        (res / CONFIG_RESOURCE).write_text(model_to_toml(model), encoding="utf-8")
        try:
            built = version.build(script, tmp / "fmu", [res / CONFIG_RESOURCE])
        finally:
            while str(src) in sys.path:
                sys.path.remove(str(src))
        partial = out.with_name(f".{out.name}.part")  # same directory: the rename is atomic
        try:
            shutil.copyfile(built, partial)
            os.replace(partial, out)
        except BaseException:
            partial.unlink(missing_ok=True)
            raise
    return out
