"""Options shared by the sub-commands (engineering units), and loading a configuration."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .support import distinct, positive

__all__ = ["Config", "Amplitudes", "Cycles", "Out", "DEFAULT_AMPLITUDES_MM", "amplitudes", "load_model"]


def _opt(*names, metavar, help, **kw):
    """A typer option with a metavar in engineering units and no default shown."""
    return typer.Option(*names, metavar=metavar, help=help, show_default=kw.pop("show_default", False), **kw)


Config = Annotated[Path, typer.Argument(metavar="CONFIG", show_default=False,
                                        help="TOML configuration of the LFD (see examples/lfd_2chamber.toml).")]
Amplitudes = Annotated[Optional[list[float]], _opt("--amplitude", "-a", metavar="MM",
                                                    help="Amplitude in mm (repeatable).")]
Cycles = Annotated[Optional[int], _opt("--cycles", metavar="N",
                                       help="Rig protocol: N cycles from rest (default: the periodic steady state).")]
Out = Annotated[Optional[Path], _opt("--out", "-o", metavar="DIR", help="Directory for the output files.")]
#: amplitudes of ``check`` and ``linear`` when none is given [mm]
DEFAULT_AMPLITUDES_MM = (1.0, 2.0, 3.0)


def load_model(config: Path):
    from ..io.config import load_config
    return load_config(config)


def amplitudes(values, default=None) -> list[float]:
    values = list(values or default or [])
    return distinct("--amplitude", [positive("--amplitude", a, "mm") for a in values], "mm")
