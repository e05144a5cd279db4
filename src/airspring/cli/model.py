"""``airspring check`` and ``airspring linear``: validate a configuration, the linear theory."""

from __future__ import annotations

from typing import Annotated

import typer

from .options import DEFAULT_AMPLITUDES_MM, Amplitudes, Config, amplitudes, load_model
from .support import admissible_amplitude, console, describe_model, dumps, fail, note, num, table, user_errors

__all__ = ["check", "linear", "register"]


def register(app: typer.Typer) -> None:
    """Add ``check`` and ``linear`` to ``app``."""
    app.command()(check)
    app.command()(linear)


def _linear_summary(model, amplitudes_mm):
    """:func:`~airspring.analysis.linear.linear_summary`; an amplitude beyond the linear theory is an
    error that names the option, why, the largest amplitude with a linear theory and what still works."""
    from ..analysis.linear import DescribingFunctionRangeError, linear_summary

    try:
        return linear_summary(model, [a * 1e-3 for a in amplitudes_mm])
    except DescribingFunctionRangeError as exc:
        if exc.amplitude is None:
            raise
        stroke = admissible_amplitude(model)
        where = (
            "; its stroke has no limit from the chamber volumes"
            if stroke == float("inf")
            else f", up to the stroke at which a chamber volume vanishes ({num(stroke * 1e3, 4)} mm)"
        )
        fail(
            f"--amplitude = {num(exc.amplitude * 1e3)} mm: {exc.reason} (a limit set by gas.kappa = "
            f"{num(model.gas.kappa)}, the initial pressure and the chambers); give a smaller --amplitude for the "
            f"linear "
            f"theory, or simulate this amplitude with the nonlinear `airspring harmonic`, which has no such "
            f"limit{where}"
        )


def _summary_for(model, amplitude):
    """(amplitudes [mm], linear summary) for ``--amplitude`` as given, or for the defaults that apply.

    Given amplitudes are checked against the linear theory's range (an error naming ``--amplitude``);
    one beyond the stroke at which a chamber volume vanishes gets a note. Without ``--amplitude`` the defaults
    :data:`DEFAULT_AMPLITUDES_MM` are used, those beyond either range left out, and a note on
    stderr says which defaults were used and which were left out and why.
    """
    if amplitude:
        amps = amplitudes(amplitude)
        lin = _linear_summary(model, amps)
        stroke = admissible_amplitude(model)
        for a in (a for a in amps if a * 1e-3 >= stroke):
            note(
                f"note: --amplitude = {num(a)} mm lies beyond the stroke at which a chamber volume vanishes "
                f"({num(stroke * 1e3, 4)} mm): the linear theory's figures there describe no motion the LFD can make"
            )
        return amps, lin
    from ..analysis.linear import DescribingFunctionRangeError, linear_summary

    stroke = admissible_amplitude(model)
    amps = [a for a in DEFAULT_AMPLITUDES_MM if a * 1e-3 < stroke]
    dropped = [
        f"{num(a)} mm (beyond the stroke at which a chamber volume vanishes, {num(stroke * 1e3, 4)} mm)"
        for a in DEFAULT_AMPLITUDES_MM
        if a not in amps
    ]
    while True:
        try:
            lin = linear_summary(model, [a * 1e-3 for a in amps])
            break
        except DescribingFunctionRangeError as exc:
            if exc.amplitude is None:
                raise
            at_mm = exc.amplitude * 1e3
            bad = min(amps, key=lambda a: abs(a - at_mm))
            amps.remove(bad)
            dropped.append(f"{num(bad)} mm ({exc.reason.split(':')[-1].strip()})")
    text = f"no --amplitude given: the default amplitudes {', '.join(num(a) for a in DEFAULT_AMPLITUDES_MM)} mm"
    if dropped:
        note(f"note: {text}; left out: {'; '.join(dropped)}")
    return amps, lin


# -- check -----------------------------------------------------------------------------------


def check(config: Config, amplitude: Amplitudes = None):
    """Validate a configuration and print the model with its linear-theory figures.

    f0_equivalent (nonlinear valves) is given for each --amplitude (default 1, 2, 3 mm: those
    inside the stroke range and the linear theory; a note names any left out). A given
    --amplitude beyond the stroke range gets a note.
    """
    with user_errors():
        amplitudes(amplitude)
        model = load_model(config)
        amps, lin = _summary_for(model, amplitude)
        out = console()
        for part in describe_model(model, str(config), lin, amps):
            out.print(part)
        out.print("configuration OK")


# -- linear ----------------------------------------------------------------------------------


def linear(
    config: Config,
    amplitude: Amplitudes = None,
    json_: Annotated[bool, typer.Option("--json", help="Print one JSON object (keys carry units).")] = False,
):
    """Linear theory: c0, c_inf, tau, f0 and W_d,max per amplitude (default 1, 2, 3 mm).

    tau and f0 are those of the linearized valve (small-amplitude laminar limit); f0_equivalent
    is the amplitude-dependent tuning frequency of a nonlinear valve (describing function).
    """
    with user_errors():
        amplitudes(amplitude)
        model = load_model(config, rig=True)
        amps, lin = _summary_for(model, amplitude)
        data = {
            "model": model.name,
            "config": str(config),
            "c0_n_per_mm": lin["c0"] * 1e-3,
            "c_inf_n_per_mm": lin["c_inf"] * 1e-3,
            "tau_s": lin["tau"],
            "f0_hz": lin["f0"],
            "relaxation_frequencies_hz": lin["relaxation_frequencies"],
            "amplitude_mm": amps,
            "wd_max_j": lin["wd_max"],
            "f0_equivalent_hz": lin["f0_equivalent"],
            "chamber_groups": lin["groups"],
            "closed_chambers": lin["closed_chambers"],
        }
        if json_:
            typer.echo(dumps(data))
            return
        small = "linearized valve, small-amplitude laminar limit"
        c0_note = (
            "eq. (1) per group of joined chambers ("
            + " | ".join(" + ".join(g) for g in lin["groups"])
            + "), adiabatic, gas only"
            if len(lin["groups"]) > 1
            else "eq. (1), adiabatic, gas only"
        )
        rows = [
            ["c0 (valve open)", num(data["c0_n_per_mm"]), "N/mm", c0_note],
            ["c_inf (valve closed)", num(data["c_inf_n_per_mm"]), "N/mm", "eq. (5), adiabatic, gas only"],
            ["tau", num(data["tau_s"]), "s", small],
            ["f0", num(data["f0_hz"]), "Hz", small],
        ]
        out = console()
        out.print(table(f"Linear theory of {model.name}", ["quantity", "value", "unit", "note"], rows, right=(1,)))
        how = (
            "Zener value (pi/2)(c_inf - c0) a^2, eq. (6)"
            if model.n_chambers == 2 and model.valves
            else "pi a^2 max Im K of the adiabatic network"
        )
        f0e = lin["f0_equivalent"] or [None] * len(amps)
        out.print(
            table(
                "Per amplitude",
                ["amplitude mm", "W_d,max J", "f0_equivalent Hz"],
                [[num(a), num(w), num(f)] for a, w, f in zip(amps, lin["wd_max"], f0e)],
                right=(0, 1, 2),
            )
        )
        out.print(f"W_d,max: {how}; f0_equivalent: describing function of the nonlinear valve (adiabatic)")
