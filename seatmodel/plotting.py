"""Plots of transmissibility curves and ISO 2631-1 comfort tables (matplotlib, imported lazily).

Figures are built on ``matplotlib.figure.Figure`` with the Agg canvas, without pyplot: no
global state, no GUI, no ``plt.show()``, safe in scripts, tests and the CLI. Every function
returns the Figure and saves it when ``path`` is given (format from the file suffix).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["plot_transmissibility", "plot_transmissibility_grid", "plot_comfort_bars"]


def _new_figure(figsize: tuple[float, float]) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Any, path: Any) -> None:
    if path is not None:
        fig.savefig(path, dpi=120)


def plot_transmissibility(curves: Mapping[str, tuple[Any, Any, Any]], *,
                          reference: Mapping[str, tuple[Any, Any, Any]] | None = None,
                          f_range: tuple[float, float] = (0.1, 12.0), log_f: bool = False,
                          title: str | None = None, ylabel: str = "|H| (-)",
                          coherence_min: float | None = None, path: Any = None) -> Any:
    """Magnitude, unwrapped phase and coherence of several frequency responses.

    Three stacked panels sharing the frequency axis; each model is one colour in all three.

    Parameters
    ----------
    curves : mapping label -> (f, H, coherence)
        ``f`` in Hz, ``H`` complex (e.g. from :func:`seatmodel.analysis.transmissibility`),
        ``coherence`` in [0, 1] or None.
    reference : mapping label -> (f, lower, upper), optional
        Reference corridors (e.g. measured ranges) shaded on the magnitude panel.
    f_range : (float, float)
        Frequency axis limits in Hz.
    log_f : bool
        Logarithmic frequency axis.
    title, ylabel : str
        Figure title and magnitude label (units of H).
    coherence_min : float, optional
        If given, draw it as a dashed line on the coherence panel.
    path : str or path-like, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        Empty ``curves`` or arrays of different lengths.
    """
    from seatmodel.analysis import phase_deg

    if not curves:
        raise ValueError("curves must contain at least one (f, H, coherence) entry")
    fig = _new_figure((8.0, 8.0))
    ax_m, ax_p, ax_c = fig.subplots(3, 1, sharex=True)
    if reference:
        for i, (label, (fr, lo, hi)) in enumerate(reference.items()):
            fr, lo, hi = (np.asarray(v, dtype=float) for v in (fr, lo, hi))
            if not (fr.shape == lo.shape == hi.shape):
                raise ValueError(f"reference {label!r}: f, lower, upper differ in shape")
            ax_m.fill_between(fr, lo, hi, color=f"C{7 + i % 3}", alpha=0.25, label=label)
    for i, (label, (f, h, coh)) in enumerate(curves.items()):
        f = np.asarray(f, dtype=float)
        h = np.asarray(h)
        if h.shape != f.shape:
            raise ValueError(f"curve {label!r}: f and H differ in shape ({f.shape}, {h.shape})")
        sel = (f >= f_range[0]) & (f <= f_range[1])
        color = f"C{i % 7}"
        ax_m.plot(f[sel], np.abs(h[sel]), color=color, label=label)
        ax_p.plot(f[sel], phase_deg(h[sel]), color=color)
        if coh is not None:
            coh = np.asarray(coh, dtype=float)
            if coh.shape != f.shape:
                raise ValueError(f"curve {label!r}: coherence has shape {coh.shape}, f {f.shape}")
            ax_c.plot(f[sel], coh[sel], color=color)
    if coherence_min is not None:
        ax_c.axhline(coherence_min, color="k", ls="--", lw=0.8)
    ax_m.set_ylabel(ylabel)
    ax_p.set_ylabel("phase (deg)")
    ax_c.set_ylabel("coherence (-)")
    ax_c.set_ylim(0.0, 1.05)
    ax_c.set_xlabel("frequency (Hz)")
    ax_c.set_xlim(*f_range)
    for ax in (ax_m, ax_p, ax_c):
        ax.grid(True, alpha=0.3)
        if log_f:
            ax.set_xscale("log")
    ax_m.legend(fontsize="small")
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return fig


def plot_comfort_bars(table: Any, *, title: str | None = None, path: Any = None) -> Any:
    """Bar chart of the k-weighted values of an ISO 2631-1 comfort table.

    One bar per axis row (``k * a_w``) and per total (``a_v``, overall ``a_v``) of a
    :class:`seatmodel.iso2631.ComfortTable` (or a sequence of its row dicts), with the
    lower bounds of the Annex C comfort categories as horizontal lines. Values in m/s2.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        No plottable rows.
    """
    from seatmodel.iso2631 import COMFORT_REACTIONS

    rows = table.as_dicts() if hasattr(table, "as_dicts") else [dict(r) for r in table]
    rows = [r for r in rows if r.get("quantity") in ("axis", "a_v", "overall a_v")
            and np.isfinite(r.get("k_a_w", np.nan))]
    if not rows:
        raise ValueError("table has no rows with a finite k_a_w value to plot")
    labels = [f"{r['position']} {r['axis']}".strip() if r["quantity"] == "axis"
              else f"{r['position']} {r['quantity']}" for r in rows]
    values = [float(r["k_a_w"]) for r in rows]
    colors = ["C0" if r["quantity"] == "axis" else "C3" for r in rows]
    fig = _new_figure((max(6.0, 0.45 * len(rows) + 2.0), 4.5))
    ax = fig.subplots()
    ax.bar(np.arange(len(rows)), values, color=colors)
    ax.set_xticks(np.arange(len(rows)), labels, rotation=60, ha="right", fontsize="small")
    top = max(values) * 1.15
    for label, lo, _hi in COMFORT_REACTIONS[1:]:
        if lo <= top:
            ax.axhline(lo, color="0.4", ls=":", lw=0.8)
            ax.text(len(rows) - 0.5, lo, label, ha="right", va="bottom", fontsize="x-small")
    ax.set_ylabel("k a_w, a_v (m/s2)")
    ax.set_ylim(0.0, top if top > 0 else 1.0)
    ax.grid(True, axis="y", alpha=0.3)
    if title:
        ax.set_title(title)
    _save(fig, path)
    return fig


#: Rows and columns of :func:`plot_transmissibility_grid`.
GRID_ROWS = ("pelvis", "trunk", "head", "knee_l")
GRID_COLUMNS = (("a_x", "x"), ("a_y", "y"), ("a_z", "z"),
                ("alpha_x", "roll"), ("alpha_y", "pitch"), ("alpha_z", "yaw"))


def plot_transmissibility_grid(curves: Mapping[str, Mapping[str, tuple[Any, Any, Any]]], *,
                               reference: Mapping[str, tuple[Any, Any, Any]] | None = None,
                               f_range: tuple[float, float] = (0.1, 12.0),
                               title: str | None = None, path: Any = None) -> Any:
    """Transmissibility magnitudes of several models, one panel per body point and axis.

    Rows: pelvis, trunk, head, knee; columns: translations x, y, z in (m/s2)/(m/s2) and
    rotations (angular acceleration) roll, pitch, yaw in (rad/s2)/(m/s2): the layout of the
    seed paper's Figs 2-4 for one excitation axis.

    Parameters
    ----------
    curves : mapping model label -> mapping output name -> (f, H, coherence)
        Output names as in the contract (``"head.a_x"``, ``"trunk.alpha_y"``); missing
        entries leave a panel empty.
    reference : mapping output name -> (f, lower, upper), optional
        Corridors shaded in the matching panels.
    """
    if not curves:
        raise ValueError("curves must contain at least one model")
    fig = _new_figure((15.0, 9.5))
    axes = fig.subplots(len(GRID_ROWS), len(GRID_COLUMNS), sharex=True)
    colours = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple"]
    for i, seg in enumerate(GRID_ROWS):
        for j, (quantity, label) in enumerate(GRID_COLUMNS):
            ax = axes[i][j]
            name = f"{seg}.{quantity}"
            drawn = False
            if reference and name in reference:
                f, lo, hi = (np.asarray(v) for v in reference[name])
                ax.fill_between(f, lo, hi, color="0.85", label="reference")
            for k, (model, outs) in enumerate(curves.items()):
                if name not in outs:
                    continue
                f, h, _ = outs[name]
                f = np.asarray(f)
                band = (f >= f_range[0]) & (f <= f_range[1])
                ax.plot(f[band], np.abs(np.asarray(h)[band]), color=colours[k % len(colours)],
                        label=model, lw=1.2)
                drawn = True
            if not drawn:
                ax.set_axis_off()
                continue
            ax.set_xlim(*f_range)
            ax.grid(True, alpha=0.3)
            if i == 0 or (seg == "knee_l" and j < 3):
                ax.set_title(label)
            if j == 0:
                ax.set_ylabel(f"{seg}\n|H| (-)")
            elif j == 3:
                ax.set_ylabel("|H| (rad/m)")
            if i == len(GRID_ROWS) - 1 or (j >= 3 and seg == "head"):
                ax.set_xlabel("frequency (Hz)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside upper right", ncols=len(labels))
    if title:
        fig.suptitle(title)
    _save(fig, path)
    return fig
