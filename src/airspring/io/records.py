"""Reading measured records: force-displacement time series and DMA tables (CSV).

Two formats, both comma-separated with one header line of column names; lines starting
with ``#`` (before or after the header) are comments, blank lines are skipped, extra
columns are ignored:

* a **record** (test rig, double rolling pleat test): ``time_s, displacement_mm, force_n``;
* a **DMA table** (dynamic mechanical analysis of the bellows rubber):
  ``frequency_hz, storage_stiffness_n_per_mm, loss_angle_deg``.

Everything is returned in SI units (s, m, N, Hz, N/m, rad). Conventions as in
:mod:`airspring.analysis.loops`: displacement is compression (``z > 0`` shortens the spring),
force positive when it pushes back. Problems raise :class:`RecordError`, whose message names
the file and what is wrong with it (a binary or non-UTF-8 file included).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "RecordError",
    "Record",
    "DmaRecord",
    "read_record",
    "read_dma",
    "read_displacement",
    "RECORD_COLUMNS",
    "DMA_COLUMNS",
]

#: Required columns of a force-displacement record.
RECORD_COLUMNS = ("time_s", "displacement_mm", "force_n")
#: Required columns of a DMA table.
DMA_COLUMNS = ("frequency_hz", "storage_stiffness_n_per_mm", "loss_angle_deg")


class RecordError(ValueError):
    """A measured record that cannot be read or analysed; the message names the file and the problem."""


@dataclass(frozen=True, eq=False)
class Record:
    """A force-displacement record.

    Attributes
    ----------
    time : ndarray
        Time [s], strictly increasing.
    displacement : ndarray
        Compression ``z`` [m].
    force : ndarray
        Force [N].
    path : pathlib.Path or None
        The file it was read from (None for a record built in memory).
    header : str
        The comment lines of the file (without the leading ``#``), joined by newlines.
    """

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    path: Path | None = None
    header: str = ""

    @property
    def name(self) -> str:
        """The file name, or ``"<record>"`` for a record built in memory."""
        return self.path.name if self.path is not None else "<record>"

    @property
    def synthetic(self) -> bool:
        """True when the header says the data are synthetic."""
        return "synthetic" in self.header.lower()

    def __len__(self) -> int:
        return len(self.time)


@dataclass(frozen=True, eq=False)
class DmaRecord:
    """A DMA table: ``frequency`` [Hz], ``storage_stiffness`` K' [N/m], ``loss_angle`` delta [rad].

    ``loss_stiffness`` is :math:`K'' = K' \\tan\\delta` [N/m].
    """

    frequency: np.ndarray
    storage_stiffness: np.ndarray
    loss_angle: np.ndarray
    path: Path | None = None
    header: str = ""

    @property
    def loss_stiffness(self) -> np.ndarray:
        """Loss stiffness :math:`K'' = K'\\tan\\delta` [N/m]."""
        return self.storage_stiffness * np.tan(self.loss_angle)

    @property
    def synthetic(self) -> bool:
        """True when the header says the data are synthetic."""
        return "synthetic" in self.header.lower()


def _read_table(path, required, min_rows=3):
    """Read the required numeric columns of a CSV file -> (dict name -> ndarray, header text)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise RecordError(f"{path}: cannot be read ({exc.strerror or exc})") from exc
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise RecordError(
            f"{path}: not a text (CSV) file: byte 0x{raw[exc.start]:02x} at offset {exc.start} is not "
            f"UTF-8 text (a binary file?); expected comma-separated columns "
            f"{', '.join(required)}"
        ) from None
    if "\x00" in text:
        raise RecordError(
            f"{path}: not a text (CSV) file: it contains NUL bytes (a binary file?); expected "
            f"comma-separated columns {', '.join(required)}"
        )
    comments, names, rows = [], None, []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            comments.append(stripped[1:].strip())
            continue
        fields = [f.strip() for f in next(csv.reader([stripped]))]
        if names is None:
            names = fields
            missing = [c for c in required if c not in names]
            if missing:
                raise RecordError(
                    f"{path}: missing column(s) {', '.join(missing)}; "
                    f"found {', '.join(names) or 'none'} "
                    f"(expected {', '.join(required)})"
                )
            index = [names.index(c) for c in required]
            continue
        rows.append((lineno, fields))
    if names is None:
        raise RecordError(f"{path}: no header line with the columns {', '.join(required)}")
    if len(rows) < min_rows:
        raise RecordError(f"{path}: {len(rows)} data row(s); at least {min_rows} are needed")
    data = np.empty((len(rows), len(required)))
    for r, (lineno, fields) in enumerate(rows):
        if len(fields) != len(names):
            raise RecordError(
                f"{path}: row {r + 1} (line {lineno}) has {len(fields)} fields; the header has {len(names)}"
            )
        for c, i in enumerate(index):
            try:
                value = float(fields[i])
            except ValueError:
                value = None
            if value is None or not math.isfinite(value):
                raise RecordError(
                    f"{path}: row {r + 1} (line {lineno}): column {required[c]} = "
                    f"{fields[i]!r} is not a finite number (NaN, empty or non-numeric)"
                )
            data[r, c] = value
    return {name: data[:, c] for c, name in enumerate(required)}, "\n".join(comments)


def _increasing_time(path, t):
    """``t`` if strictly increasing, else a RecordError naming the row."""
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        r = int(bad[0]) + 2
        raise RecordError(
            f"{path}: time not strictly increasing at row {r} (t = {t[r - 2]:.9g} s, then {t[r - 1]:.9g} s)"
        )
    return t


def read_record(path: str | os.PathLike[str]) -> Record:
    """Read a force-displacement record ``time_s, displacement_mm, force_n``.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file; ``#`` comment lines allowed.

    Returns
    -------
    Record
        Time [s], displacement [m], force [N].

    Raises
    ------
    RecordError
        Missing column (names the missing and the found ones), NaN or non-numeric value
        (names the row), fewer than 3 rows, time not strictly increasing.

    Examples
    --------
    >>> import airspring as asp
    >>> rec = asp.read_record("tests/data/rig/a1mm_f2hz.csv")      # synthetic: 3 cycles, 200 samples each
    >>> dt = float(rec.time[1] - rec.time[0])
    >>> len(rec.time), round(float(rec.displacement.max()) * 1e3, 2), round(dt * 1e3, 4)   # samples, mm, ms
    (600, 1.0, 2.5)
    """
    path = Path(path)
    cols, header = _read_table(path, RECORD_COLUMNS)
    t = _increasing_time(path, cols["time_s"])
    return Record(time=t, displacement=cols["displacement_mm"] * 1e-3, force=cols["force_n"], path=path, header=header)


def read_displacement(path):
    """Read a displacement history ``time_s, displacement_mm`` (other columns ignored).

    Returns
    -------
    (time [s], displacement [m]) : tuple of ndarray

    Raises
    ------
    RecordError
        As :func:`read_record`.
    """
    path = Path(path)
    cols, _ = _read_table(path, ("time_s", "displacement_mm"))
    t = _increasing_time(path, cols["time_s"])
    if len(t) < 4:
        raise RecordError(f"{path}: {len(t)} rows; a displacement history needs at least 4")
    return t, cols["displacement_mm"] * 1e-3


def read_dma(path: str | os.PathLike[str]) -> DmaRecord:
    """Read a DMA table ``frequency_hz, storage_stiffness_n_per_mm, loss_angle_deg``.

    Parameters
    ----------
    path : str or os.PathLike
        CSV file; ``#`` comment lines allowed.

    Returns
    -------
    DmaRecord
        Frequency [Hz], storage stiffness [N/m], loss angle [rad], sorted by frequency.

    Raises
    ------
    RecordError
        Missing column, NaN or non-numeric value, fewer than 3 rows, a frequency or storage
        stiffness that is not positive, a loss angle outside [0, 90) deg, repeated frequencies.

    Examples
    --------
    >>> import numpy as np
    >>> import airspring as asp
    >>> dma = asp.read_dma("tests/data/dma/bellows_dma.csv")      # synthetic DMA table
    >>> f, k, delta = float(dma.frequency[0]), float(dma.storage_stiffness[0]), float(np.degrees(dma.loss_angle[0]))
    >>> f, round(k, 1), round(delta, 4)                                     # Hz, N/m (the file: 9.2615 N/mm), deg
    (0.1, 9261.5, 8.5814)
    """
    path = Path(path)
    cols, header = _read_table(path, DMA_COLUMNS)
    f, k, d = cols["frequency_hz"], cols["storage_stiffness_n_per_mm"], cols["loss_angle_deg"]
    for name, ok, what in (
        ("frequency_hz", f > 0, "positive"),
        ("storage_stiffness_n_per_mm", k > 0, "positive"),
        ("loss_angle_deg", (d >= 0) & (d < 90), "in [0, 90)"),
    ):
        if not np.all(ok):
            r = int(np.flatnonzero(~ok)[0]) + 1
            raise RecordError(f"{path}: row {r}: {name} = {cols[name][r - 1]:g}; expected {what}")
    order = np.argsort(f, kind="stable")
    if np.any(np.diff(f[order]) == 0):
        raise RecordError(f"{path}: repeated frequencies")
    return DmaRecord(
        frequency=f[order], storage_stiffness=k[order] * 1e3, loss_angle=np.deg2rad(d[order]), path=path, header=header
    )
