"""Figures of the paper from result objects (display options only here).

Computation stays in SI elsewhere; these functions convert to the engineering units of the
paper's axes (mm, N/mm, J, Hz). Figures are built on matplotlib's object API
(:class:`matplotlib.figure.Figure` with an Agg canvas for saving): importing airspring never
selects a backend, and no pyplot state is touched, so the caller's interactive session keeps its own.
A returned figure can be shown in a notebook as it is, or saved with ``fig.savefig``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["new_figure", "plot_loop", "plot_sweep", "plot_history", "plot_duty", "plot_temperatures"]


def new_figure(nrows=1, ncols=1, figsize=(7, 5), **subplot_kw):
    """A :class:`~matplotlib.figure.Figure` with an Agg canvas and its axes (``Figure.subplots``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(nrows, ncols, **subplot_kw)


def _few_x_ticks(*axes, nbins: int = 6) -> None:
    """At most ``nbins`` intervals on the x axes of a half-width panel: labels such as ``-0.75`` do not run
    into each other (matplotlib's default chooses up to 9 for the panel's width, not the labels')."""
    from matplotlib.ticker import MaxNLocator

    for ax in axes:
        ax.xaxis.set_major_locator(MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10]))


def _finish(fig, path):
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def plot_loop(result, path=None, title=None):
    """Figure 5: force and displacement over time (left) and the force-displacement hysteresis (right)."""
    fig, (a1, a2) = new_figure(1, 2, figsize=(10, 4))
    t = result.time
    a1.plot(t, result.force, color="C3", label="force")
    a1.set_xlabel("time in s")
    a1.set_ylabel("force in N", color="C3")
    b1 = a1.twinx()
    b1.plot(t, result.z * 1e3, color="C0", label="displacement")
    b1.set_ylabel("displacement in mm", color="C0")
    zz = np.append(result.z, result.z[0]) * 1e3
    a2.plot(zz, np.append(result.force, result.force[0]), color="C3", label="total")
    if np.any(result.force_elements != 0):
        a2.plot(zz, np.append(result.force_gas, result.force_gas[0]), color="C0", lw=0.8, label="gas")
        a2.legend()
    a2.set_xlabel("displacement in mm")
    a2.set_ylabel("force in N")
    _few_x_ticks(a1, a2)
    status = "periodic steady state" if result.protocol == "periodic" else "cycles from rest"
    conv = "converged" if result.converged else "NOT converged"
    a2.set_title(
        f"c_dyn = {result.cdyn * 1e-3:.4g} N/mm, W_d = {result.wd:.4g} J, δ = {np.degrees(result.loss_angle):.3g}°",
        fontsize=9,
    )
    fig.suptitle(title or f"{result.amplitude * 1e3:g} mm at {result.frequency:g} Hz ({status}, {conv})", fontsize=10)
    return _finish(fig, path)


def plot_sweep(table, path=None, by="amplitude_mm", title=None, label_fmt=None):
    """Figure 6: c_dyn [N/mm] and W_d [J] over log frequency, one curve per value of ``by``.

    Points that did not converge are drawn as open circles.
    """
    fig, (a1, a2) = new_figure(2, 1, figsize=(7, 7), sharex=True)
    for k, (val, g) in enumerate(table.groupby(by, sort=False)):
        g = g.sort_values("frequency_hz")
        lab = label_fmt(val) if label_fmt else (f"{val:g} mm" if by == "amplitude_mm" else f"{by} = {val}")
        ok = g["converged"].astype(bool)
        a1.semilogx(g["frequency_hz"], g["cdyn_n_per_mm"], "-", color=f"C{k}", label=lab)
        a2.semilogx(g["frequency_hz"], g["wd_j"], "-", color=f"C{k}", label=lab)
        if (~ok).any():
            a1.semilogx(g["frequency_hz"][~ok], g["cdyn_n_per_mm"][~ok], "o", mfc="none", color=f"C{k}")
            a2.semilogx(g["frequency_hz"][~ok], g["wd_j"][~ok], "o", mfc="none", color=f"C{k}")
    a1.set_ylabel("c_dyn in N/mm")
    a2.set_ylabel("W_d in J")
    a2.set_xlabel("frequency in Hz")
    a1.legend()
    for a in (a1, a2):
        a.grid(True, which="both", alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    return _finish(fig, path)


def plot_temperatures(ax, result) -> None:
    """Mean gas temperature per chamber, the walls that store heat dashed, over ``result.time`` in minutes
    (a :class:`~airspring.analysis.duty.DutyResult` or :class:`~airspring.vehicle.duty.DriveResult`), the
    validity bound where it was crossed."""
    minutes = result.time / 60.0
    for k, name in enumerate(result.chamber_names):
        ax.plot(minutes, result.mean_temperature[:, k] - 273.15, label=f"gas {name}")
    for k in result.walls:
        ax.plot(minutes, result.wall_temperature[:, k] - 273.15, ls="--", label=f"wall {result.chamber_names[k]}")
    if not result.valid:
        ax.axhline(result.max_temperature - 273.15, color="k", lw=0.8, ls=":", label="bound")
    ax.set_xlabel("time in min")
    ax.set_ylabel("mean temperature in degC")
    ax.legend(fontsize=8)


def plot_duty(result, path=None, title=None):
    """A long run from rest (:class:`~airspring.analysis.duty.DutyResult`): gas and wall temperatures (left),
    c_dyn and W_d (right) over time."""
    fig, (a1, a2) = new_figure(1, 2, figsize=(10, 4))
    minutes = result.time / 60.0
    plot_temperatures(a1, result)
    a2.plot(minutes, result.cdyn * 1e-3, color="C3")
    a2.set_xlabel("time in min")
    a2.set_ylabel("c_dyn in N/mm", color="C3")
    b2 = a2.twinx()
    b2.plot(minutes, result.wd, color="C0")
    b2.set_ylabel("W_d in J", color="C0")
    if title:
        fig.suptitle(title, fontsize=10)
    return _finish(fig, path)


def plot_history(result, path=None, title=None):
    """Force and displacement over time (left) and force over displacement (right) of a displacement history."""
    fig, (a1, a2) = new_figure(1, 2, figsize=(10, 4))
    a1.plot(result.time, result.force, color="C3")
    a1.set_xlabel("time in s")
    a1.set_ylabel("force in N", color="C3")
    b1 = a1.twinx()
    b1.plot(result.time, result.z * 1e3, color="C0")
    b1.set_ylabel("displacement in mm", color="C0")
    a2.plot(result.z * 1e3, result.force, color="C3")
    a2.set_xlabel("displacement in mm")
    a2.set_ylabel("force in N")
    _few_x_ticks(a1, a2)
    if title:
        fig.suptitle(title, fontsize=10)
    return _finish(fig, path)
