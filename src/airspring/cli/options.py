"""Options shared by the sub-commands (engineering units), and loading a configuration."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer

from .support import distinct, fail, note, num, positive

__all__ = [
    "Config",
    "Amplitudes",
    "Cycles",
    "Out",
    "Fmin",
    "Fmax",
    "Points",
    "Frequencies",
    "Workers",
    "Executor",
    "Scheduler",
    "DEFAULT_AMPLITUDES_MM",
    "MAX_POINTS",
    "SCHEDULER_WAIT_S",
    "amplitudes",
    "load_model",
    "frequencies",
    "dask_executor",
    "workers_option",
    "executor_option",
    "out_path",
    "seat_point",
    "load_design",
    "vary_options",
    "JudderAmplitude",
    "JudderPoints",
]


def _opt(*names, metavar, help, **kw):
    """A typer option with a metavar in engineering units and no default shown."""
    return typer.Option(*names, metavar=metavar, help=help, show_default=kw.pop("show_default", False), **kw)


Config = Annotated[
    Path,
    typer.Argument(
        metavar="CONFIG", show_default=False, help="TOML configuration of the LFD (see examples/lfd_2chamber.toml)."
    ),
]
Amplitudes = Annotated[
    Optional[list[float]], _opt("--amplitude", "-a", metavar="MM", help="Amplitude in mm (repeatable).")
]
Cycles = Annotated[
    Optional[int],
    _opt("--cycles", metavar="N", help="Rig protocol: N cycles from rest (default: the periodic steady state)."),
]


def out_path(value) -> Path:
    """The value of an ``--out`` option as a Path; an empty one is a usage error (exit status 2) naming it.

    (A Path of ``""`` would be ``.``: ``--out ''`` would write into the working directory.)
    """
    if isinstance(value, Path):
        return value
    if not str(value).strip():
        raise typer.BadParameter(f"got {str(value)!r}; expected a path (an empty one names no directory or file)")
    return Path(value)


Out = Annotated[
    Optional[Path], _opt("--out", "-o", metavar="DIR", parser=out_path, help="Directory for the output files.")
]
Fmin = Annotated[Optional[float], _opt("--fmin", metavar="HZ", help="Lowest frequency in Hz.")]
Fmax = Annotated[Optional[float], _opt("--fmax", metavar="HZ", help="Highest frequency in Hz (included).")]
Points = Annotated[Optional[int], _opt("--points", metavar="N", help="Log-spaced frequencies from fmin to fmax.")]
Frequencies = Annotated[
    Optional[list[float]],
    _opt("--frequency", "-f", metavar="HZ", help="Frequency in Hz (repeatable; instead of --fmin/--fmax/--points)."),
]
Workers = Annotated[
    Optional[str],
    _opt(
        "--workers",
        metavar="N",
        help="Local workers: processes, or threads with --executor threads (default: all cores).",
    ),
]
Executor = Annotated[
    Optional[str],
    _opt(
        "--executor",
        metavar="threads|processes",
        help="What the local workers are: processes (default) or threads (the "
        "compiled kernels release the GIL, nothing to start).",
    ),
]
Scheduler = Annotated[
    Optional[str], _opt("--scheduler", metavar="ADDRESS", help="Address of a dask.distributed scheduler to run on.")
]
JudderAmplitude = Annotated[
    float,
    _opt(
        "--judder-amplitude",
        metavar="MM",
        help="Road amplitude of judder (the largest wheel-load ratio over 5-30 Hz) in mm (default 0.3).",
    ),
]
JudderPoints = Annotated[
    int, _opt("--judder-points", metavar="N", help="Log-spaced frequencies over 5-30 Hz of judder (default 11).")
]
#: most frequencies of a ``--fmin --fmax --points`` grid
MAX_POINTS = 10_000
#: amplitudes of ``check`` and ``linear`` when none is given [mm]
DEFAULT_AMPLITUDES_MM = (1.0, 2.0, 3.0)


def load_model(config: Path, rig: bool = False):
    """The LFD of ``config``; ``rig``: for the test rig, whose prescribed stroke measures no body, so a
    ``[control]`` or ``[level_control]`` table is refused (ConfigError naming it)."""
    from ..io.errors import ConfigError
    from ..vehicle.config import load_config

    model = load_config(config)
    if rig and model.controls:
        raise ConfigError(
            f"{config}: a valve controller switches on the body's and the wheel's velocities, which the "
            "rig's prescribed stroke does not have; expected a vehicle command (airspring vehicle ride "
            "or response) or no [control] table",
            key="control",
        )
    if rig and model.level_control is not None:
        raise ConfigError(
            f"{config}: a level controller holds the height of a body, which the rig's prescribed stroke does not "
            "have; expected a vehicle command (airspring vehicle ride) or no [level_control] table",
            key="level_control",
        )
    return model


def load_design(config: Path) -> dict:
    """The parsed configuration of a design study (the file's stem as its name when it has none)."""
    from ..io.quantities import load_toml

    data = load_toml(config)
    if isinstance(data, dict) and "name" not in data:
        data = {"name": Path(config).stem, **data}
    return data


def vary_options(vary, data: dict) -> list:
    """The ``--vary PATH=LOW:HIGH`` options read against the configuration ``data`` (DesignVariable each).

    A path the configuration has not, bad bounds or a path varied twice fail naming the option.
    """
    from ..io.errors import ConfigError
    from ..vehicle.design import parse_vary

    if not vary:
        fail("missing --vary: give at least one PATH=LOW:HIGH, e.g. valve[0].area=1mm^2:20mm^2")
    variables: list = []
    for text in vary:
        try:
            v = parse_vary(text, data)
        except ConfigError as exc:
            fail(f"--vary {text}: {exc}")
        if any(v.path == w.path for w in variables):
            fail(f"--vary {text}: {v.path} is varied twice")
        variables.append(v)
    return variables


def amplitudes(values, default=None) -> list[float]:
    values = list(values or default or [])
    return distinct("--amplitude", [positive("--amplitude", a, "mm") for a in values], "mm")


def frequencies(frequency, fmin, fmax, points) -> list[float]:
    """The frequencies [Hz] of ``--frequency`` (repeatable) or of a log grid ``--fmin --fmax --points``."""
    grid = {"--fmin": fmin, "--fmax": fmax, "--points": points}
    given = [k for k, v in grid.items() if v is not None]
    if frequency and given:
        fail(f"give either --frequency or --fmin/--fmax/--points, not both (got --frequency and {given[0]})")
    if frequency:
        return distinct("--frequency", [positive("--frequency", f, "Hz") for f in frequency], "Hz")
    if not given:
        fail("missing frequencies: give --fmin HZ --fmax HZ --points N, or --frequency HZ (repeatable)")
    missing = [k for k in grid if grid[k] is None]
    if missing:
        fail(f"missing {', '.join(missing)}: a frequency grid needs --fmin, --fmax and --points")
    lo, hi = positive("--fmin", fmin, "Hz"), positive("--fmax", fmax, "Hz")
    if not lo < hi:
        fail(f"--fmin = {lo:g} Hz, --fmax = {hi:g} Hz: expected fmin < fmax")
    if points < 2:
        fail(f"--points = {points}: expected at least 2 points")
    if points > MAX_POINTS:
        fail(
            f"--points = {points}: expected at most {MAX_POINTS} points (each is a periodic state to solve, "
            f"~0.1-1 s per core); split the range into several runs"
        )
    import numpy as np

    return [float(x) for x in np.logspace(np.log10(lo), np.log10(hi), points)]


#: how long ``--scheduler`` waits for a first worker at a scheduler that has none [s]
SCHEDULER_WAIT_S = 30.0


def dask_executor(stack, address: str | None):
    """A ``concurrent.futures`` executor on the dask scheduler at ``address`` (closed with ``stack``); None for None.

    A scheduler without workers is given :data:`SCHEDULER_WAIT_S` for one to join (said on stderr),
    then it is a user error naming ``--scheduler``; so is an empty address.
    """
    if address is None:
        return None
    if not address.strip():
        fail(f"--scheduler {address!r}: expected the address of a dask scheduler (like tcp://host:8786)")
    try:
        from dask.distributed import Client
    except ImportError:
        fail("--scheduler needs dask.distributed, which is not installed: pip install 'airspring[dask]'")
    note(f"connecting to the dask scheduler at {address} ...")
    try:
        client = stack.enter_context(Client(address))
    except (OSError, ValueError) as exc:
        fail(f"--scheduler {address}: cannot connect to the dask scheduler ({exc})")
    if not client.scheduler_info().get("workers"):
        note(f"the dask scheduler at {address} has no workers; waiting up to {num(SCHEDULER_WAIT_S)} s for one ...")
        try:
            client.wait_for_workers(1, timeout=SCHEDULER_WAIT_S)
        except (TimeoutError, OSError) as exc:
            fail(
                f"--scheduler {address}: no dask worker joined the scheduler within {num(SCHEDULER_WAIT_S)} s "
                f"({type(exc).__name__}); start workers (dask worker {address}) or drop --scheduler"
            )
    return client.get_executor()


def workers_option(workers: str | int | None, scheduler: str | None = None) -> int | None:
    """``--workers`` as a whole number, at least 1 when given, and not with ``--scheduler`` (the scheduler's cluster
    has its own workers; one rule for every command that takes both). Read here, not by the option parser, so that
    ``--workers 1.5`` is one ``error:`` line like every other mistake."""
    if workers is None:
        return None
    text = str(workers).strip()
    try:
        n = int(text)
    except ValueError:
        fail(f"--workers = {text!r}: expected a whole number of workers (at least 1)")
    if n < 1:
        fail(f"--workers = {n}: expected at least 1")
    if scheduler:
        fail(
            f"--workers = {n} and --scheduler {scheduler}: give one of them (--workers starts local workers; "
            "with --scheduler the dask cluster's workers compute)"
        )
    return n


def executor_option(executor: str | None, scheduler: str | None = None) -> str | None:
    """``--executor``: one of :data:`~airspring.analysis.sweep.LOCAL_EXECUTORS` (None: the default, processes), not
    with ``--scheduler``."""
    if executor is None:
        return None
    kinds = ("threads", "processes")  # airspring.analysis.sweep.LOCAL_EXECUTORS (not imported: start-up)
    if executor not in kinds:
        fail(f"--executor = {executor!r}: expected {' or '.join(kinds)}")
    if scheduler:
        fail(
            f"--executor {executor} and --scheduler {scheduler}: give one of them (--executor chooses local "
            "workers; with --scheduler the dask cluster's workers compute)"
        )
    return executor


def seat_point(text: str | None) -> tuple:
    """``--seat X,Y`` [m] -> (X, Y); (0, 0) when not given."""
    if text is None:
        return 0.0, 0.0
    parts = str(text).split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        fail(f"--seat = {text!r}: expected X,Y in metres from the centre of gravity (X ahead, Y left), like 0.3,0.4")
    if not (math.isfinite(x) and math.isfinite(y)):
        fail(f"--seat = {text!r}: expected finite X,Y in metres")
    return x, y
