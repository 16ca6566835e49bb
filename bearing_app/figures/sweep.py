"""Figures of clearance sweeps (notebooks 03 and 04): the quantifiers against RIC, one column
per damping law (constant left, variable right, as in the paper's Figs. 5–8) over translucent
C2/CN/C3/C4 bands, and maps of a quantity over clearance × another parameter (speed, load, Δτ)
for the operating-point exploration.

Each function returns a ``matplotlib.figure.Figure``; nothing is shown or saved unless asked
(:func:`save`). The numbers read off these curves are in :mod:`bearing_app.study.claims`.
"""

from __future__ import annotations

from ._mpl import pyplot  # first: without matplotlib, fails with the install hint

from collections.abc import Mapping, Sequence

import numpy as np

from ._style import class_bands, law_color, law_title, measure_label, save
from ..study.classes import CLEARANCE_CLASSES
from ..study.palette import PAPER_FIGURE_OF, PAPER_NINE

__all__ = ["fig_rqa_vs_clearance", "fig_map", "class_bands", "save"]


def fig_rqa_vs_clearance(result, measures: Sequence[str] = PAPER_NINE, *,
                         laws: Sequence[str] | None = None, replicate=None,
                         replicate_label: str = "second run (other window)",
                         title: str | None = None, panel_size=(4.3, 1.75)):
    """Quantifiers against RIC: one row per measure, one column per damping law.

    ``result`` (and ``replicate``) are :class:`~bearing_app.study.sweep.SweepResult` objects; the
    replicate, if given, is drawn as a thin grey line — where the two disagree, the curve's
    detail is noise of the finite window, not an effect of the clearance. Rows share their
    y-axis, so constant and variable damping compare directly. Failed points are gaps.
    """
    plt = pyplot()
    laws = list(result.laws if laws is None else laws)
    nr, nc = len(measures), len(laws)
    fig, axs = plt.subplots(nr, nc, figsize=(panel_size[0] * nc, panel_size[1] * nr + 0.6),
                            squeeze=False, sharex=True, sharey="row", layout="constrained")
    for j, law in enumerate(laws):
        for i, meas in enumerate(measures):
            ax = axs[i, j]
            class_bands(ax, labels=(i == 0))
            if replicate is not None and law in replicate.laws:
                xr, yr = replicate.curve(law, meas)
                ax.plot(xr, yr, color="0.45", lw=0.9, ls="-", alpha=0.9, zorder=2,
                        label=replicate_label)
            x, y = result.curve(law, meas)
            ax.plot(x, y, color=law_color(law), lw=1.3, marker="o", ms=2.2,
                    zorder=3, label="sweep")
            ax.grid(alpha=0.25)
            if j == 0:
                fig_no = PAPER_FIGURE_OF.get(meas)
                ax.set_ylabel((f"Fig. {fig_no}: " if fig_no else "") + measure_label(meas),
                              fontsize=8.5)
            if i == 0:
                ax.set_title(law_title(law), fontsize=9.5)
            if i == nr - 1:
                ax.set_xlabel("RIC [µm]")
    for ax in axs[0]:
        ax.set_xlim(0, max(51.0, float(np.nanmax(result.columns["ric_um"])) + 1))
    handles, labels = axs[0, -1].get_legend_handles_labels()
    fig.legend(handles[::-1], labels[::-1], loc="outside lower center", ncol=2, fontsize=8,
               frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def fig_map(frame, measures: Sequence[str], *, y: str, y_label: str | None = None,
            laws: Sequence[str] | None = None, hlines: Mapping[str, float] | None = None,
            mark: float | None = None, cmaps: Mapping[str, str] | None = None,
            panel_size=(4.2, 2.5), title: str | None = None, log_measures: Sequence[str] = (),
            log_y: bool = False):
    """Maps of measures over RIC (x) × ``y`` (a column of ``frame``, e.g. speed in rpm).

    ``frame`` is a pandas DataFrame of stacked sweep tables (``SweepResult.to_pandas()`` with a
    ``y`` column added). One row per measure, one column per law; each row shares its colour
    scale. ``hlines`` draws labelled horizontal lines (e.g. the limiting speed); ``mark`` draws
    a dashed line at the chosen value of ``y``; ``log_y`` puts ``y`` on a log axis (row edges
    at geometric midpoints).
    """
    plt = pyplot()
    laws = list(dict.fromkeys(frame["law"])) if laws is None else list(laws)
    ys = np.sort(frame[y].unique())
    xs = np.sort(frame["ric_um"].unique())
    nr, nc = len(measures), len(laws)
    fig, axs = plt.subplots(nr, nc, figsize=(panel_size[0] * nc + 0.8, panel_size[1] * nr + 0.5),
                            squeeze=False, sharex=True, sharey=True, layout="constrained")
    xe = _edges(xs)
    ye = np.exp(_edges(np.log(ys))) if log_y else _edges(ys)
    for i, meas in enumerate(measures):
        grids = [frame[frame["law"] == law].pivot_table(index=y, columns="ric_um", values=meas)
                 .reindex(index=ys, columns=xs).to_numpy() for law in laws]
        grids, norm = _row_scale(grids, meas in log_measures)
        cmap = (cmaps or {}).get(meas, "viridis")
        for j, (law, g) in enumerate(zip(laws, grids)):
            ax = axs[i, j]
            pm = ax.pcolormesh(xe, ye, np.ma.masked_invalid(g), cmap=cmap, norm=norm,
                               shading="flat")
            _decorate_map(ax, xe, ye, ys, hlines=hlines, mark=mark, log_y=log_y)
            if i == 0:
                ax.set_title(law_title(law), fontsize=9)
            if i == nr - 1:
                ax.set_xlabel("RIC [µm]")
            if j == 0:
                ax.set_ylabel(y_label or y, fontsize=8.5)
        _row_colorbar(fig, pm, list(axs[i]), meas, norm)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def _edges(v):
    """Cell edges around the centres ``v``: the midpoints, extended by half a step at the ends
    (± 0.5 for a single centre)."""
    v = np.asarray(v, float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def _row_scale(grids, logm: bool):
    """The colour scale shared by one row of maps: the 2–98 % range of the finite values (of the
    positive ones on a log scale, where values ≤ 0 are drawn at the floor). (grids, norm)."""
    from matplotlib.colors import LogNorm, Normalize
    allv = np.concatenate([g[np.isfinite(g) & ((g > 0) if logm else True)] for g in grids])
    if logm and allv.size:     # values ≤ 0 (e.g. 1 − DET = 0) are drawn at the floor
        grids = [np.where(np.isfinite(g) & (g <= 0), allv.min(), g) for g in grids]
    if allv.size:
        lo, hi = np.nanpercentile(allv, [2, 98])
        if hi <= lo:
            lo, hi = float(np.nanmin(allv)), float(np.nanmax(allv)) + 1e-12
    else:
        lo, hi = 0.0, 1.0
    if logm and lo > 0:
        return grids, LogNorm(lo, hi)
    return grids, Normalize(lo, hi)


def _decorate_map(ax, xe, ye, ys, *, hlines, mark, log_y: bool) -> None:
    """Limits, the class upper bounds (dotted), the labelled ``hlines``, the ``mark`` line and,
    with ``log_y``, one plain tick per row."""
    from matplotlib.ticker import NullLocator
    ax.set_xlim(xe[0], xe[-1])
    ax.set_ylim(ye[0], ye[-1])
    for c in CLEARANCE_CLASSES:
        ax.axvline(c.hi_um, color="white", lw=0.6, ls=":", alpha=0.8)
    for name, v in (hlines or {}).items():
        ax.axhline(v, color="red", lw=1.2)
        ax.text(xe[0] + 0.5, v, name, color="red", fontsize=7, va="bottom",
                bbox={"facecolor": "white", "alpha": 0.8, "pad": 1.0, "lw": 0})
    if mark is not None:
        ax.axhline(mark, color="white", lw=1.2, ls="--")
    if log_y:
        ax.set_yscale("log")
        ax.set_yticks(ys, [f"{v:g}" for v in ys])
        ax.yaxis.set_minor_locator(NullLocator())


def _row_colorbar(fig, pm, axes, meas: str, norm) -> None:
    """One colour bar for a row of maps; on a log scale, ticks at 1, 2, 5 × 10^k, plain numbers."""
    from matplotlib.colors import LogNorm
    cb = fig.colorbar(pm, ax=axes, pad=0.01, fraction=0.05, aspect=12)
    cb.set_label(measure_label(meas), fontsize=8)
    if isinstance(norm, LogNorm):   # ticks at 1, 2, 5 × 10^k, plain numbers
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
        cb.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        cb.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        cb.ax.yaxis.set_minor_formatter(NullFormatter())
        cb.ax.tick_params(which="both", labelsize=7)
