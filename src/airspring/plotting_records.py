"""Figure-6 style plot of a sweep of measured records (c_dyn and W_d over frequency, per amplitude).

Uses matplotlib's Agg canvas directly (no pyplot state, no display needed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .analysis.records import amplitude_classes

__all__ = ["plot_record_sweep", "plot_calibration"]


def plot_record_sweep(df: pd.DataFrame, path, title: str, synthetic: bool | None = None):
    """Dynamic stiffness [N/mm] and dissipated energy per cycle [J] over log frequency, one curve per amplitude.

    Parameters
    ----------
    df : pandas.DataFrame
        From :func:`airspring.analysis.records.analyze_directory`: columns ``amplitude_mm``
        (or ``amplitude_class_mm``), ``frequency_hz``, ``cdyn_n_per_mm``, ``wd_j``; optional
        ``cdyn_std_n_per_mm``, ``wd_std_j`` (error bars) and ``synthetic``.
    path : str or os.PathLike
        Image file to write.
    title : str
        Figure title. Must contain "synthetic" when the data are synthetic.
    synthetic : bool, optional
        Whether the data are synthetic; default: any true value in ``df["synthetic"]``.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        Synthetic data and a title without the word "synthetic"; missing columns.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if synthetic is None:
        synthetic = bool("synthetic" in df.columns and df["synthetic"].astype(bool).any())
    if synthetic and "synthetic" not in title.lower():
        raise ValueError(f"plot_record_sweep: the data are synthetic; say so in the title (got {title!r})")
    need = {"frequency_hz", "cdyn_n_per_mm", "wd_j"}
    missing = sorted(need - set(df.columns))
    if missing or not ({"amplitude_mm", "amplitude_class_mm"} & set(df.columns)):
        raise ValueError(f"plot_record_sweep: missing columns {missing or ['amplitude_mm']}")
    amp = (
        df["amplitude_class_mm"].to_numpy()
        if "amplitude_class_mm" in df.columns
        else amplitude_classes(df["amplitude_mm"].to_numpy())
    )
    fig = Figure(figsize=(7, 7), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for a in np.unique(amp):
        g = df[amp == a].sort_values("frequency_hz")
        label = f"{a:.3g} mm"
        ax1.errorbar(
            g["frequency_hz"],
            g["cdyn_n_per_mm"],
            yerr=g.get("cdyn_std_n_per_mm"),
            marker="o",
            ms=4,
            capsize=2,
            label=label,
        )
        ax2.errorbar(g["frequency_hz"], g["wd_j"], yerr=g.get("wd_std_j"), marker="o", ms=4, capsize=2, label=label)
    ax1.set_xscale("log")
    ax1.set_ylabel("dynamic stiffness c_dyn [N/mm]")
    ax2.set_ylabel("dissipated energy W_d [J]")
    ax2.set_xlabel("frequency [Hz]")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(title="amplitude")
    ax1.set_title(title)
    fig.savefig(Path(path), dpi=120)
    return fig


def plot_calibration(results, path=None, title=None, curves=None):
    """Figure 8 of the paper: measured and simulated c_dyn [N/mm] over log frequency, one panel per amplitude.

    Parameters
    ----------
    results : sequence of CalibrationResult
        Each drawn as a line (its ``label``); the measured points (markers) come from the first
        one's table. Simulated points at the records' frequencies are small dots; the model's
        curve comes from ``curves``.
    path : str or os.PathLike, optional
    title : str, optional
        Must say "synthetic" when the records' table says so.
    curves : sequence of pandas.DataFrame, optional
        Per result, the model on a dense frequency grid
        (:func:`~airspring.identification.calibration.simulated_curves`;
        :meth:`CalibrationResult.plot` passes them). Without them only the simulated points at the
        records' frequencies are drawn (no straight lines between them).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    if curves is None:
        curves = [None] * len(results)
    first = results[0].table
    amps = sorted(first["amplitude_mm"].unique())
    fig = Figure(figsize=(4.2 * len(amps), 4.4), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = [fig.add_subplot(1, len(amps), k + 1) for k in range(len(amps))]
    for ax, a in zip(axes, amps):
        meas = first[first["amplitude_mm"] == a].sort_values("frequency_hz")
        for k, (res, cv) in enumerate(zip(results, curves)):
            if cv is not None:
                g = cv[np.isclose(cv["amplitude_mm"], a)].sort_values("frequency_hz")
                ok = g["converged"].to_numpy(bool)
                ax.semilogx(
                    g["frequency_hz"][ok],
                    g["cdyn_n_per_mm"][ok],
                    "-",
                    color=f"C{k}",
                    label=res.label or f"model {k + 1}",
                )
            else:
                ax.semilogx([], [], ".", color=f"C{k}", label=res.label or f"model {k + 1}")
            t = res.table[res.table["amplitude_mm"] == a]
            fitted = t["fitted"].to_numpy(bool) if "fitted" in t else np.ones(len(t), bool)
            ax.semilogx(t["frequency_hz"][fitted], t["cdyn_simulated_n_per_mm"][fitted], ".", color=f"C{k}", ms=5)
            ax.semilogx(t["frequency_hz"][~fitted], t["cdyn_simulated_n_per_mm"][~fitted], "x", color=f"C{k}", ms=5)
        ax.semilogx(meas["frequency_hz"], meas["cdyn_measured_n_per_mm"], "ko", mfc="none", ms=7, label="measured")
        ax.set_title(f"amplitude {a:.3g} mm", fontsize=10)
        ax.set_xlabel("frequency in Hz")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("c_dyn in N/mm")
    axes[0].legend(fontsize=8, title="x: not fitted", title_fontsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    if path is not None:
        fig.savefig(Path(path), dpi=120)
    return fig
