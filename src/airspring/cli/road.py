"""``airspring road``: road profile files (ISO 8608 random roads, sine roads, 1-cos bumps).

Every subcommand writes one CSV ``distance_m, height_mm`` (a ``#`` comment line saying what it
is), accepted wherever a road is (``airspring vehicle ride --road FILE.csv``); ``iso8608
--tracks 2`` writes ``distance_m, left_mm, right_mm`` (two tracks ``--track-width`` apart).
Lengths in m, heights and amplitudes in mm.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Annotated, Optional

import numpy as np
import typer

from ..vehicle.road import DEFAULT_TRACK_WIDTH, TRACK_NAMES
from .options import _opt, out_path
from .support import check_out_file, fail, finite, num, positive, user_errors

__all__ = ["register", "iso8608", "sine", "bump"]

group = typer.Typer(
    name="road",
    no_args_is_help=True,
    add_completion=False,
    rich_markup_mode=None,
    help="Write road profiles (CSV distance_m, height_mm): ISO 8608 random roads, sine roads, bumps.",
)

OutFile = Annotated[Path, _opt("--out", "-o", metavar="FILE.csv", parser=out_path, help="The road file to write.")]
Length = Annotated[float, _opt("--length", metavar="M", help="Length of the road in m.")]


def register(app: typer.Typer) -> None:
    """Add the ``road`` group to ``app``."""
    app.add_typer(group, name="road")


def _write(out: Path, road) -> None:
    """Write the road file at once (a temporary file renamed onto ``out``): no partial file.

    ``out`` was checked by :func:`~airspring.cli.support.check_out_file` before the road was made.
    """
    from ..vehicle.road import write_road

    target = check_out_file(out, "road.csv")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        os.close(fd)
    except OSError as exc:
        fail(f"--out {out}: the file cannot be written there ({exc.strerror or exc})")
    try:
        write_road(road, tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        fail(f"--out {out}: cannot write the road file ({exc.strerror or exc}); nothing was written")
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    x, h = road.samples()
    if np.ndim(h) == 1:
        typer.echo(
            f"{out}: {road.name}, {len(x)} samples over {num(road.length, 6)} m, "
            f"height rms {num(float(h.std()) * 1e3, 4)} mm, range {num(float(h.min()) * 1e3, 4)}.."
            f"{num(float(h.max()) * 1e3, 4)} mm"
        )
        return
    tracks = ", ".join(f"{name} rms {num(float(row.std()) * 1e3, 4)} mm" for name, row in zip(TRACK_NAMES, h))
    corr = float(np.corrcoef(h)[0, 1])
    typer.echo(
        f"{out}: {road.name}, {len(x)} samples over {num(road.length, 6)} m, {tracks}, "
        f"left/right correlation {num(corr, 3)}"
    )


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@group.command("iso8608")
def iso8608(
    road_class: Annotated[str, _opt("--class", metavar="A..H", help="ISO 8608 road class.")],
    length: Length,
    out: OutFile,
    step: Annotated[float, _opt("--step", metavar="M", help="Sample spacing in m (default 0.05).")] = 0.05,
    seed: Annotated[
        Optional[int], _opt("--seed", metavar="N", help="Random seed (the same seed gives the same road).")
    ] = None,
    tracks: Annotated[
        int,
        _opt(
            "--tracks",
            metavar="1|2",
            help="1 (distance_m, height_mm) or 2 tracks (distance_m, left_mm, "
            "right_mm) with the coherence of an isotropic road.",
        ),
    ] = 1,
    track_width: Annotated[
        Optional[float],
        _opt(
            "--track-width",
            metavar="M",
            help=f"Lateral distance of the two tracks in m (with --tracks 2; default {DEFAULT_TRACK_WIDTH:g}).",
        ),
    ] = None,
):
    """A random road of an ISO 8608 class: displacement PSD G_d(n0) (n/n0)^-2, n0 = 0.1 cycles/m.

    The spectrum is carried from 0.01 cycles/m (or 1/length, if higher) to 10 cycles/m (or the
    Nyquist frequency 1/(2 step), if lower). With --tracks 2 the left track is the one-track road
    of the same seed; the right track has the same PSD and the left/right coherence of an
    isotropic surface, 2 pi n B K1(2 pi n B) at the track width B (Kamash and Robson; Bogsjo).
    """
    with user_errors():
        positive("--length", length, "m")
        positive("--step", step, "m")
        if seed is not None and seed < 0:
            fail(f"--seed = {seed}: expected a non-negative integer")
        if tracks not in (1, 2):
            fail(f"--tracks = {tracks}: expected 1 (one track) or 2 (left and right)")
        if track_width is not None:
            positive("--track-width", track_width, "m")
            if tracks == 1:
                fail(f"--track-width = {track_width:g} m: only with --tracks 2 (a one-track road has no width)")
        from ..vehicle import road as roads

        samples = length / step + 1
        if samples > roads.MAX_ROAD_SAMPLES:
            fail(
                f"--length = {length:g} m at --step {step:g} m: {samples:.4g} samples, more than the bound "
                f"{roads.MAX_ROAD_SAMPLES:.3g}; give a shorter --length or a longer --step"
            )
        check_out_file(out, "road.csv")
        _write(
            out,
            roads.iso8608(
                road_class,
                length,
                step=step,
                seed=seed,
                tracks=tracks,
                track_width=DEFAULT_TRACK_WIDTH if track_width is None else track_width,
            ),
        )


@group.command("sine")
def sine(
    wavelength: Annotated[float, _opt("--wavelength", metavar="M", help="Wavelength in m.")],
    amplitude: Annotated[float, _opt("--amplitude", metavar="MM", help="Amplitude in mm.")],
    length: Length,
    out: OutFile,
):
    """A sine road h = a sin(2 pi x / wavelength), sampled at wavelength/50."""
    with user_errors():
        positive("--wavelength", wavelength, "m")
        positive("--amplitude", amplitude, "mm")
        positive("--length", length, "m")
        check_out_file(out, "road.csv")
        from ..vehicle import road as roads

        _write(out, roads.sine(wavelength, amplitude * 1e-3, length))


@group.command("bump")
def bump(
    length: Annotated[float, _opt("--length", metavar="M", help="Length of the obstacle in m.")],
    height: Annotated[float, _opt("--height", metavar="MM", help="Height in mm (negative: a pothole).")],
    out: OutFile,
    start: Annotated[float, _opt("--start", metavar="M", help="Flat road before it in m (default 5).")] = 5.0,
    run_out: Annotated[float, _opt("--run-out", metavar="M", help="Flat road after it in m (default 20).")] = 20.0,
    step: Annotated[
        Optional[float], _opt("--step", metavar="M", help="Sample spacing in m (default length/40).")
    ] = None,
):
    """A single 1-cos obstacle h = H/2 (1 - cos(2 pi (x - start)/length)) on a flat road."""
    with user_errors():
        positive("--length", length, "m")
        if finite("--height", height, "mm") == 0:
            fail("--height = 0 mm: expected a nonzero height")
        for name, v in (("--start", start), ("--run-out", run_out)):
            if not (finite(name, v, "m") >= 0):
                fail(f"{name} = {v:g} m: expected a non-negative length")
        if step is not None:
            positive("--step", step, "m")
        check_out_file(out, "road.csv")
        from ..vehicle import road as roads

        _write(out, roads.bump(length, height * 1e-3, start=start, run_out=run_out, step=step))
