"""Helpers of the command line interface (:mod:`airspring.cli`): user errors, option checks,
number formatting, the model description of ``airspring check`` and all-or-nothing output.

Units at the edges: options and printed numbers are in mm, Hz, N, N/mm, J, bar; everything
handed to the library is SI.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Callable, Iterable, NoReturn

import typer

from ..io.errors import ConfigError

__all__ = [
    "USAGE_EXIT",
    "NOT_OK_EXIT",
    "UserError",
    "fail",
    "user_errors",
    "counting",
    "note",
    "positive",
    "finite",
    "distinct",
    "integration_text",
    "cycles_option",
    "protocol_text",
    "check_stroke",
    "admissible_amplitude",
    "num",
    "jsonable",
    "dumps",
    "console",
    "table",
    "describe_model",
    "check_out_dir",
    "check_out_file",
    "write_outputs",
]

#: exit status of every user mistake (the same as typer's own usage errors)
USAGE_EXIT = 2
#: exit status when results were computed and written or printed, but some are not converged, not
#: physically valid, or missing (a bad input among good ones): the reasons are printed beside them
NOT_OK_EXIT = 3


class UserError(Exception):
    """A mistake in the command line: reported as one ``error:`` line, exit status 2."""


def fail(message: str) -> NoReturn:
    raise UserError(message)


@contextlib.contextmanager
def user_errors():
    """Turn user mistakes into ``error: <message>`` on stderr and exit status 2, without a traceback.

    User mistakes are :class:`UserError` (options), :class:`~airspring.io.errors.ConfigError`
    (configuration), :class:`ValueError` (model validation, e.g. a chamber volume reaching
    zero inside the excitation range) and :class:`OSError` (files and directories, including
    :class:`FileNotFoundError`). Anything else is a bug and keeps its traceback.
    """
    try:
        yield
    except (UserError, ConfigError, ValueError, OSError) as exc:
        text = " ".join(str(exc).split()) or type(exc).__name__
        if (
            isinstance(exc, OSError)
            and not isinstance(exc, ConfigError)
            and exc.filename
            and str(exc.filename) not in text
        ):
            text = f"{exc.filename}: {text}"
        print(f"error: {text}", file=sys.stderr)
        raise typer.Exit(USAGE_EXIT) from None


@contextlib.contextmanager
def counting(label: str):
    """A transient spinner with a count on stderr (a terminal only); yields ``advance(k)`` to report ``k`` done."""
    from rich.console import Console
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    progress = Progress(
        SpinnerColumn(),
        TextColumn("{task.description}: {task.completed} model evaluations"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
        disable=not sys.stderr.isatty(),
    )
    with progress:
        task = progress.add_task(label, total=None)
        yield lambda k: progress.update(task, completed=k)


def note(message: str) -> None:
    """A progress or bookkeeping message (stderr; stdout carries the results)."""
    print(message, file=sys.stderr, flush=True)


# -- option checks ---------------------------------------------------------------------------


def positive(name: str, value: float, unit: str) -> float:
    if not (math.isfinite(value) and value > 0):
        fail(f"{name} = {value:g} {unit}: expected a positive finite value")
    return float(value)


def finite(name: str, value: float, unit: str) -> float:
    if not math.isfinite(value):
        fail(f"{name} = {value:g} {unit}: expected a finite value")
    return float(value)


def distinct(name: str, values: Iterable[float], unit: str) -> list[float]:
    out = []
    for v in values:
        if v in out:
            fail(f"{name} = {v:g} {unit} is given twice; expected distinct values")
        out.append(v)
    return out


def integration_text(text, solver) -> str:
    """The message of a failed integration, one line; where it ran out of steps, naming ``solver.max_steps``
    (``solver``: the model's :class:`~airspring.model.SolverOptions`)."""
    text = " ".join(str(text).split())
    return text.replace(
        "too many steps",
        f"too many steps (more than solver.max_steps = {solver.max_steps} steps "
        "in one integration; raise solver.max_steps in the configuration if the model needs them)",
        1,
    )


def cycles_option(cycles: int | None) -> int | None:
    if cycles is not None and cycles < 2:
        fail(f"--cycles = {cycles}: expected at least 2 cycles from rest")
    return cycles


def protocol_text(cycles: int | None) -> str:
    return "periodic steady state" if cycles is None else f"{cycles} cycles from rest (rig protocol)"


def check_stroke(model, amplitudes_mm: Iterable[float], offset_mm: float) -> None:
    """Fail early (ValueError) if a chamber volume reaches zero for an amplitude (mm) about the offset."""
    for a in amplitudes_mm:
        try:
            model.check_stroke((offset_mm - a) * 1e-3, (offset_mm + a) * 1e-3)
        except ValueError as exc:
            where = f"--amplitude = {a:g} mm" + (f", --offset = {offset_mm:g} mm" if offset_mm else "")
            raise ValueError(f"{where}: {exc}") from None


def admissible_amplitude(model, offset: float = 0.0, upper: float = 10.0) -> float:
    """Largest amplitude [m] about ``offset`` [m] at which no chamber volume vanishes (bisection to
    about 1e-15 m); ``inf`` if none vanishes within ``upper`` [m]."""

    def ok(a):
        try:
            model.check_stroke(offset - a, offset + a)
            return True
        except ValueError:
            return False

    if ok(upper):
        return math.inf
    lo, hi = 0.0, upper
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


# -- numbers ---------------------------------------------------------------------------------


def num(x, digits: int = 6) -> str:
    """A number for people: ``digits`` significant digits; None as ``n/a``."""
    if x is None:
        return "n/a"
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{digits}g}"


def jsonable(value):
    """Plain JSON values: numpy scalars and arrays to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist"):  # numpy scalar or array
        return jsonable(value.tolist())
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return str(value)


def dumps(data: dict) -> str:
    return json.dumps(jsonable(data), indent=2, allow_nan=False)


# -- rich output -----------------------------------------------------------------------------


def console():
    """A rich console on stdout: no markup or highlighting of data.

    Its width is ``COLUMNS`` when that is set (as a terminal sets it, or a test), else the
    terminal's, else 160 columns when stdout is not a terminal (a pipe or a file).
    """
    from rich.console import Console

    columns = os.environ.get("COLUMNS", "").strip()
    width = int(columns) if columns.isdigit() and int(columns) > 0 else (None if sys.stdout.isatty() else 160)
    return Console(highlight=False, markup=False, emoji=False, width=width)


#: narrowest a text column is wrapped to [characters] (its widest word, where that is wider)
_TEXT_MIN = 16


class _FittedTable:
    """A table that fits the console: whole when it does, its text columns wrapped where that is enough,
    else in blocks of columns with the key columns in each.

    Numbers (right-aligned columns) are never cut or wrapped: a block gets as many columns as fit at
    their full width, beside text columns at least :data:`_TEXT_MIN` characters (or their widest word)
    wide. Only a block of one column group that is still too wide folds its numbers onto a second line
    (``overflow="fold"``), every digit kept. No column is dropped.
    """

    def __init__(self, columns, rows, right, key, group):
        from rich.cells import cell_len

        self.columns = list(columns)
        self.rows = [[str(c) for c in r] for r in rows]
        self.right = set(right)
        self.key = min(key, len(self.columns))
        self.group = max(1, group)
        cells = [[c, *(r[k] for r in self.rows)] for k, c in enumerate(self.columns)]
        self._max = [max(cell_len(line) for v in col for line in v.splitlines() or [""]) for col in cells]
        self._word = [max([cell_len(w) for v in col for w in v.split()] or [0]) for col in cells]

    def _table(self, picked, widths=None, fits=True):
        from rich import box
        from rich.table import Table
        from rich.text import Text

        widths = widths or {}
        t = Table(box=box.SIMPLE_HEAD, pad_edge=False)
        for k in picked:
            number = k in self.right
            t.add_column(
                self.columns[k],
                justify="right" if number else "left",
                no_wrap=number and fits,
                overflow="fold",
                width=widths.get(k),
            )
        for r in self.rows:
            t.add_row(*[Text(r[k]) for k in picked])
        return t

    def _widths(self, console, options, picked):
        """Widths of the text columns that make ``picked`` fit the console (``{}``: it fits as it is), or None
        where it cannot fit without cutting a number or wrapping a text column below its least width."""
        from rich.measure import Measurement

        natural = Measurement.get(console, options.update(max_width=1 << 20), self._table(picked)).maximum
        if natural <= options.max_width:
            return {}
        text = sorted((k for k in picked if k not in self.right), key=lambda k: self._max[k])
        spare = options.max_width - natural + sum(self._max[k] for k in text)  # for the text columns
        given = {}
        for n, k in enumerate(text):  # the narrow ones whole, the others an equal share of what is left
            given[k] = min(self._max[k], (spare - sum(given.values())) // (len(text) - n))
        if not text or any(given[k] < min(self._max[k], max(self._word[k], _TEXT_MIN)) for k in text):
            return None
        return given

    def blocks(self, console, options) -> list:
        """The column indices of each block at the console's width (one block when the table fits)."""
        every = list(range(len(self.columns)))
        fits = lambda picked: self._widths(console, options, picked) is not None  # noqa: E731
        if fits(every):
            return [every]
        keys, rest = every[: self.key], every[self.key :]
        groups = [rest[i : i + self.group] for i in range(0, len(rest), self.group)]
        out: list[list] = []
        for g in groups:
            if out and fits(out[-1] + g):
                out[-1] = out[-1] + g
            else:
                out.append(keys + g)
        return out or [every]

    def __rich_console__(self, console, options):
        for picked in self.blocks(console, options):  # each table has a blank line above and below
            widths = self._widths(console, options, picked)
            yield self._table(picked, fits=False) if widths is None else self._table(picked, widths)


def table(title: str | None, columns: Iterable[str], rows: Iterable[Iterable], right=(), key: int = 1, group: int = 1):
    """A rich table of plain text cells (values as given, never read as markup) that fits the console.

    Parameters
    ----------
    title : str or None
        A line above the table.
    columns : iterable of str
        Column headers (with their units).
    rows : iterable of iterables
        The cells, shown as text.
    right : iterable of int
        Right-aligned columns (numbers): never wrapped, never cut.
    key : int
        The first ``key`` columns name a row: when the table is wider than the console it is printed
        in blocks of columns, each with the key columns first.
    group : int
        The other columns come in groups of ``group`` that stay in one block (e.g. c_dyn and W_d of
        one amplitude).
    """
    from rich.console import Group
    from rich.text import Text

    t = _FittedTable(columns, rows, right, key, group)
    return t if title is None else Group(Text(title), t)


# -- the model description of ``airspring check`` ---------------------------------------------

#: SI unit of a valve or element field (as its kind states it) -> (display unit, factor from SI)
_DISPLAY = {
    "m^2": ("mm^2", 1e6),
    "Pa": ("bar", 1e-5),
    "m^2/Pa": ("mm^2/bar", 1e11),
    "kg/(s*Pa)": ("kg/(s Pa)", 1.0),
    "": ("", 1.0),
    "N/m": ("N/mm", 1e-3),
    "N": ("N", 1.0),
    "s": ("s", 1.0),
    "m": ("mm", 1e3),
}


def _field_text(name, value, si_unit=None) -> str:
    """``name value unit`` in display units, from the SI unit the field's kind states (SI if none is known)."""
    si_unit = si_unit if isinstance(si_unit, str) else None
    unit, factor = _DISPLAY.get(si_unit, (f"{si_unit} (SI)" if si_unit else "(SI)", 1.0))
    if value is None:
        return f"{name} default"
    if isinstance(value, str):
        return f"{name} {value}"
    if isinstance(value, (tuple, list)):
        shown = "[" + ", ".join(num(v * factor, 4) for v in value) + "]"
    else:
        shown = num(float(value) * factor, 6)
    return f"{name} {shown}{' ' + unit if unit else ''}"


def _component_text(obj, skip=("between",)) -> str:
    parts = []
    for f in dataclasses.fields(obj):
        if f.name in skip:
            continue
        value = getattr(obj, f.name)
        if f.name == "schedule":
            if value is not None:
                t, a = value
                parts.append(
                    f"schedule of {len(t)} points, {num(min(a) * 1e6, 4)}..{num(max(a) * 1e6, 4)} "
                    f"mm^2 over {num(t[0], 4)}..{num(t[-1], 4)} s"
                )
            continue
        parts.append(_field_text(f.name, value, getattr(obj, "units", {}).get(f.name)))
    return ", ".join(parts)


def _area_text(area_table) -> str:
    value = num(float(area_table(0.0)) * 1e4, 6)
    return value if len(area_table.z) == 1 else f"{value} at z = 0 (table, {len(area_table.z)} knots)"


def _heat_text(model) -> str:
    """The heat-transfer laws of ``airspring check``: the LFD's, then each chamber's own law and wall."""

    def law_text(law):
        if law.kind == "constant":
            return f"{num(law.coefficient)} W/(m^2 K)"
        return f"{law.kind} ({_component_text(law, skip=())})"

    from ..physics.heat import ConstantHeatTransfer

    base = model.heat_transfer or ConstantHeatTransfer(model.heat_transfer_coefficient)
    parts = [law_text(base)]
    for c in model.chambers:
        own = [f"law {law_text(c.heat_transfer)}"] if c.heat_transfer is not None else []
        if c.wall is not None:
            own.append(
                f"wall storing {num(c.wall.heat_capacity)} J/K, {num(c.wall.outer_coefficient)} W/(m^2 K) "
                "to the ambient"
            )
        if own:
            parts.append(f"{c.name}: " + ", ".join(own))
    return "; ".join(parts)


def describe_model(model, config: str, lin: dict, amplitudes_mm: list[float]) -> list:
    """Renderables for ``airspring check``: model data and its linear-theory figures."""
    from rich.text import Text

    k2c = 273.15
    names = model.chamber_names
    head = Text(
        f"{model.name}  ({config})\n"
        f"gas: kappa {num(model.gas.kappa)}, R {num(model.gas.gas_constant)} J/(kg K); "
        f"ambient {num(model.ambient_pressure * 1e-5)} bar (absolute), "
        f"{num(model.ambient_temperature)} K ({num(model.ambient_temperature - k2c, 4)} degC); "
        f"wall heat transfer {_heat_text(model)}\n"
        f"initial: {num(model.initial_pressure * 1e-5)} bar (absolute), "
        f"{num(model.initial_temperature)} K ({num(model.initial_temperature - k2c, 4)} degC) at z = 0"
    )
    chambers = table(
        "Chambers",
        ["name", "volume L", "displacement area cm^2", "bearing area cm^2", "wall area cm^2"],
        [
            [
                c.name,
                num(c.volume * 1e3),
                _area_text(c.displacement_area),
                _area_text(c.bearing_area),
                num(c.wall_area * 1e4),
            ]
            for c in model.chambers
        ],
        right=(1, 2, 3, 4),
    )
    valves = (
        table(
            "Valves",
            ["#", "kind", "between", "parameters"],
            [
                [k, v.kind, " - ".join(names[b] for b in v.between), _component_text(v)]
                for k, v in enumerate(model.valves)
            ],
        )
        if model.valves
        else Text("Valves: none")
    )
    controls = (
        [
            table(
                "Valve controllers (on a vehicle; the linear theory below is of the valves' own areas)",
                ["valve", "kind", "parameters"],
                [[c.valve, c.kind, _component_text(c, skip=("valve",))] for c in model.controls],
            )
        ]
        if getattr(model, "controls", ())
        else []
    )
    elements = (
        table(
            "Bellows elements",
            ["#", "kind", "parameters"],
            [[k, e.kind, _component_text(e, skip=())] for k, e in enumerate(model.elements)],
        )
        if model.elements
        else Text("Bellows elements: none")
    )
    per_group = len(lin["groups"]) > 1
    rows = [
        ["static force at z = 0", num(model.static_force(0.0)), "N", "gas, sum (p0 - pa) A_T"],
        [
            "c0 (valve open)",
            num(lin["c0"] * 1e-3),
            "N/mm",
            "eq. (1) per group of joined chambers, adiabatic, gas only"
            if per_group
            else "eq. (1), adiabatic, gas only",
        ],
        ["c_inf (valve closed)", num(lin["c_inf"] * 1e-3), "N/mm", "eq. (5), adiabatic, gas only"],
    ]
    small = "linearized valve: small-amplitude laminar-limit value"
    if lin["tau"] is not None:
        rows += [["tau", num(lin["tau"]), "s", small], ["f0 = 1/(2 pi tau)", num(lin["f0"]), "Hz", small]]
    else:
        rows += [["tau, f0", "n/a", "", "Zener formulas need two chambers joined by a valve"]]
    for a, f in zip(amplitudes_mm, lin["f0_equivalent"] or []):
        rows.append(
            [f"f0_equivalent at {num(a)} mm", num(f), "Hz", "describing function of the nonlinear valve, adiabatic"]
        )
    rows.append(
        [
            "relaxation frequencies",
            ", ".join(num(f, 4) for f in lin["relaxation_frequencies"]) or "none",
            "Hz",
            "linearized gas network (valves, wall heat)",
        ]
    )
    linear = table("Linear theory", ["quantity", "value", "unit", "note"], rows, right=(1,))
    return [head, chambers, valves, *controls, elements, *_groups_text(lin), linear]


def _groups_text(lin) -> list:
    """A note on chambers joined to nothing (closed chambers) and on how c0 treats the groups."""
    from rich.text import Text

    if len(lin["groups"]) < 2:
        return []
    groups = " | ".join(" + ".join(g) for g in lin["groups"])
    closed = "".join(
        f"closed chamber {name!r}: joined to no other chamber by a valve, so it stays closed at "
        "every frequency (a legitimate design; the simulation treats it the same way)\n"
        for name in lin["closed_chambers"]
    )
    return [
        Text(
            f"{closed}chamber groups joined by valves: {groups}; c0 is the sum of the groups' "
            "open-valve stiffnesses, c_inf that of every chamber closed"
        )
    ]


# -- all-or-nothing output -------------------------------------------------------------------


def _tmp_prefix(target: Path) -> str:
    """Prefix of the temporary directory :func:`write_outputs` writes into, next to ``target``."""
    return f".{target.name or 'out'}.tmp-"


def check_out_dir(out: Path | None, names: Iterable[str] = ()) -> None:
    """Fail before any computation if ``out`` cannot become the output directory, naming ``out`` as given.

    Creates what :func:`write_outputs` will create (the missing parents, the temporary directory
    next to ``out`` with a file in it, and ``out`` itself if it is missing), writes a file into an
    existing ``out`` (a read-only directory fails here), and checks that none of the file ``names``
    to be written is a directory there; then removes all of it: afterwards the file system is as
    it was.
    """
    if out is None:
        return
    p = Path(os.path.abspath(out))
    made = []
    try:
        if p.exists() and not p.is_dir():
            fail(f"--out {out}: exists and is not a directory")
        for name in names:
            if (p / name).is_dir():
                fail(
                    f"--out {out}: {name} there is a directory; expected a regular file or none (the output "
                    f"file {name} replaces it)"
                )
        if p.is_dir():
            fd, probe_in = tempfile.mkstemp(prefix=_tmp_prefix(p), dir=p)
            os.close(fd)
            os.unlink(probe_in)
        missing = [q for q in (p, *p.parents) if not q.exists()]
        top = p.parents[len(missing) - 1] if missing else p
        if not top.is_dir():
            fail(f"--out {out}: {top} is not a directory")
        for q in reversed(missing[1:]):  # the parents, outermost first
            q.mkdir()
            made.append(q)
        tmp = Path(tempfile.mkdtemp(prefix=_tmp_prefix(p), dir=p.parent))
        made.append(tmp)
        probe = tmp / "probe"
        probe.write_bytes(b"")
        probe.unlink()
        if not p.exists():
            p.mkdir()
            made.append(p)
    except OSError as exc:
        fail(f"--out {out}: the output directory cannot be created or written ({exc.strerror or exc})")
    finally:
        for q in reversed(made):  # directories only, innermost first
            shutil.rmtree(q, ignore_errors=True)


def check_out_file(out: Path, example: str) -> Path:
    """Fail before any computation if the single output file ``out`` cannot be written, naming ``--out``.

    ``out`` must not be a directory nor lie below a regular file; its missing parent directories
    are created (as :func:`write_outputs` does for ``--out DIR``), and a temporary file is made
    and removed next to it (a read-only directory fails here). ``example`` is a file name for
    the message (``road.csv``). Returns ``out`` as an absolute path.
    """
    target = Path(os.path.abspath(out))
    if target.is_dir():
        fail(f"--out {out}: is a directory; expected a file name like {example}")
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                fail(f"--out {out}: {parent} is not a directory")
            break
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        fail(f"--out {out}: the file cannot be written there ({exc.strerror or exc})")
    return target


def write_outputs(out: Path, writers: dict[str, Callable[[Path], object]]) -> list[Path]:
    """Write every file of ``writers`` (name -> function(path)) into ``out``, all or nothing.

    The files are written into a fresh temporary directory next to ``out``, which is then
    renamed to ``out`` (or, if ``out`` exists, whose files replace those of the same name).
    On any failure the temporary directory is removed and ``out`` is left as it was; a file-system
    error is a user error naming ``out`` as given (never the temporary path).
    """
    target = Path(os.path.abspath(out))
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=_tmp_prefix(target), dir=target.parent))
    except OSError as exc:
        fail(f"--out {out}: the output directory cannot be created ({exc.strerror or exc})")
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)
        for name, write in writers.items():
            write(tmp / name)
        if target.is_dir():
            _replace_all(tmp, target, list(writers))
        else:
            os.rename(tmp, target)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        fail(f"--out {out}: cannot write the output files ({exc.strerror or exc}); nothing was written")
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [Path(out) / name for name in writers]


def _replace_all(tmp: Path, target: Path, names: list[str]) -> None:
    """Move the files ``names`` from ``tmp`` into the existing directory ``target``, all or none.

    The files of those names already in ``target`` are first moved aside into ``tmp/.old``; if any
    move fails, everything moved is put back, so ``target`` is as it was, and the OSError is raised.
    """
    old = tmp / ".old"
    old.mkdir()
    aside, placed = [], []
    try:
        for name in names:
            if (target / name).is_dir():
                raise IsADirectoryError(21, f"{name} is a directory", str(target / name))
            if os.path.lexists(target / name):
                os.replace(target / name, old / name)
                aside.append(name)
        for name in names:
            os.replace(tmp / name, target / name)
            placed.append(name)
    except OSError:
        for name in placed:
            with contextlib.suppress(OSError):
                os.replace(target / name, tmp / name)
        for name in aside:
            with contextlib.suppress(OSError):
                os.replace(old / name, target / name)
        raise
    shutil.rmtree(tmp, ignore_errors=True)
