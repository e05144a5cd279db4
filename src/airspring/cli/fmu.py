"""``airspring fmu``: the configured LFD as an FMI 2.0 or 3.0 co-simulation FMU (docs/fmu.md)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .options import Config, _opt, load_model, out_path
from .support import check_out_file, fail, note, user_errors

__all__ = ["fmu", "register"]


def register(app: typer.Typer) -> None:
    """Add ``fmu`` to ``app``."""
    app.command()(fmu)


def fmu(
    config: Config,
    out: Annotated[Path, _opt("--out", "-o", metavar="FILE.fmu", parser=out_path, help="The FMU file to write.")],
    fmi: Annotated[
        int,
        _opt(
            "--fmi",
            metavar="2|3",
            help="FMI version: 2 (FMI 2.0, pythonfmu) or 3 (FMI 3.0, pythonfmu3); co-simulation.",
            show_default=True,
        ),
    ] = 2,
    inputs: Annotated[
        str,
        _opt(
            "--inputs",
            metavar="compression|attachments",
            help="compression: inputs z, zdot; attachments: x_top, v_top, x_bottom, "
            "v_bottom (the two ends of the spring).",
            show_default=True,
        ),
    ] = "compression",
    area_input: Annotated[
        Optional[list[int]],
        _opt(
            "--area-input",
            metavar="K",
            help="Make the open area of orifice valve K (its index) an input valveK_area [m^2], for a host's "
            "controller; repeatable. Its start value is the configured area.",
        ),
    ] = None,
):
    """Build an FMI co-simulation FMU of the LFD: inputs z [m], zdot [m/s] (or the two attachments); outputs F [N].

    The FMU runs in a Python with airspring installed (docs/fmu.md). Tunable parameters: valve
    areas and discharge coefficients, heat-transfer coefficient; before initialization also the
    initial pressure or the levelled load. With --area-input K the area of orifice valve K is an input.
    """
    with user_errors():
        if fmi not in (2, 3):
            fail(f"--fmi {fmi}: expected 2 (FMI 2.0) or 3 (FMI 3.0)")
        from ..fmu.core import INPUT_KINDS

        if inputs not in INPUT_KINDS:
            fail(f"--inputs {inputs}: expected one of {', '.join(INPUT_KINDS)}")
        if out.suffix != ".fmu":
            fail(f"--out {out}: expected a file name ending in .fmu")
        check_out_file(out, "lfd.fmu")
        model = load_model(config, rig=True)
        from ..fmu.core import area_input_problem

        for k in area_input or ():
            problem = area_input_problem(model, k)
            if problem:
                fail(f"--area-input {k}: {problem}")
        import importlib.util

        from ..fmu import FMI_VERSIONS, build_fmu

        package = FMI_VERSIONS[fmi].package
        if importlib.util.find_spec(package) is None:
            fail(f"--fmi {fmi} needs the package {package}; install it with: pip install 'airspring[fmu]'")
        note(f"building the FMU of {model.name!r} ...")
        path = build_fmu(model, out, fmi=fmi, inputs=inputs, area_inputs=tuple(area_input or ()))
        note(f"wrote {path}")
