"""Matplotlib versions of the paper's figures, drawn from package results, and the summary
statistics the notebooks use to say which of the paper's claims hold.

Figures (each function returns a ``matplotlib.figure.Figure``; nothing is shown or saved unless
asked, see :func:`save`):

* :func:`fig2_damping` — the damping laws c̃(RIC) over the clearance classes (paper Fig. 2);
* :func:`fig3_time_series` — vertical acceleration at two (or more) clearances (Fig. 3);
* :func:`fig4_recurrence_plots` — their recurrence plots (Fig. 4);
* :func:`fig_rqa_vs_clearance` — quantifiers against RIC, one column per damping law (constant
  left, variable right, as in Figs. 5–8), translucent C2/CN/C3/C4 bands, optionally a second
  run ("replicate") of the same sweep to show the noise floor;
* :func:`fig_map` — maps of a quantity over clearance × another parameter (speed, load, Δτ),
  for the operating-point exploration;
* :func:`fig_hertz_contact`, :func:`fig_embedding` — teaching figures for the notebooks (the
  contact law and the loaded zone; delay vectors and the fixed-rate threshold ε).

The statistics (pure_zones, replicate_agreement, level_changes, roughness, contrast,
decision_scores, sweep_from_frame) are computed in the core, :mod:`bearing_app.study.claims`, and
re-exported here; colours and labels come from :mod:`bearing_app.study.palette`.

matplotlib is imported when a figure is drawn, not by ``import bearing_app`` (it is an optional
dependency: the ``test`` and ``notebooks`` extras).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ..study.classes import CLEARANCE_CLASSES
from ..study.claims import (contrast, decision_scores, level_changes, pure_zones,  # noqa: F401
                            replicate_agreement, roughness, sweep_from_frame)
from ..study.palette import (CLASS_COLORS, LAW_COLORS, LAW_TITLES, MEASURE_LABELS,  # noqa: F401
                             PAPER_FIGURE_OF, PAPER_NINE)
from ..dynamics.damping import as_law
from ..dynamics.params import Bearing
from ..dynamics.units import scales

__all__ = [
    "CLASS_COLORS", "LAW_COLORS", "PAPER_NINE", "PAPER_FIGURE_OF",
    "class_bands", "fig2_damping", "fig3_time_series", "fig4_recurrence_plots",
    "fig_rqa_vs_clearance", "fig_map", "fig_hertz_contact", "fig_embedding", "save",
    "pure_zones", "replicate_agreement", "level_changes", "roughness", "contrast",
    "decision_scores", "sweep_from_frame",
]


def _mpl():
    import matplotlib
    import matplotlib.pyplot as plt
    return matplotlib, plt


# ----------------------------------------------------------------------------------------------
# Building blocks
# ----------------------------------------------------------------------------------------------


def class_bands(ax, *, alpha: float = 0.12, labels: bool = True, fontsize: float = 7.0):
    """Shade the C2/CN/C3/C4 clearance ranges (they overlap) on an axis whose x is RIC in µm."""
    import matplotlib.transforms as mtransforms
    trans = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    for k, c in enumerate(CLEARANCE_CLASSES):
        ax.axvspan(c.lo_um, c.hi_um, color=CLASS_COLORS[c.name], alpha=alpha, lw=0, zorder=0)
        if labels:
            ax.text(0.5 * (c.lo_um + c.hi_um), 0.97 - 0.075 * (k % 2), c.name, transform=trans,
                    ha="center", va="top", fontsize=fontsize, color=CLASS_COLORS[c.name],
                    fontweight="bold", zorder=5)


def save(fig, path, *, dpi: int = 90) -> str:
    """Save ``fig`` as PNG (modest dpi, tight box) and return the path."""
    import os
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight", facecolor="white")
    return str(path)


def _law_name(label: str) -> str:
    return str(label).split("#")[0]


# ----------------------------------------------------------------------------------------------
# Fig. 2: damping laws
# ----------------------------------------------------------------------------------------------


def fig2_damping(laws: Sequence = ("constant", "stepped", "linear"), *, ric_max_um: float = 50.0,
                 bearing: Bearing | None = None, figsize=(7.0, 3.6)):
    """c̃(RIC) of each law over the clearance classes; right axis in N·s/m (c = c̃·m·ω0)."""
    _, plt = _mpl()
    c0 = scales(Bearing() if bearing is None else bearing).c0
    r = np.linspace(0.0, ric_max_um, 2001)
    fig, ax = plt.subplots(figsize=figsize)
    class_bands(ax)
    for law in laws:
        law = as_law(law)
        ax.plot(r, law.curve(r), color=LAW_COLORS.get(law.name, "k"), lw=2,
                label=law.describe())
    ax.set_xlim(0, ric_max_um)
    ax.set_ylim(0, 0.115)
    ax.set_xlabel("radial internal clearance RIC [µm]")
    ax.set_ylabel("damping c̃ (dimensionless)")
    sec = ax.secondary_yaxis("right", functions=(lambda c: c * c0, lambda c: c / c0))
    sec.set_ylabel("damping c [N·s/m]")
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.88), fontsize=7, framealpha=0.9)
    ax.set_title("Damping coefficient versus RIC (paper Fig. 2)", fontsize=10)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------------------------
# Fig. 3: time series
# ----------------------------------------------------------------------------------------------


def fig3_time_series(trajectories: Mapping, *, bearing: Bearing | None = None, sharey: bool = False,
                     contacts: bool = True, figsize=None):
    """Vertical acceleration of each trajectory (``{label: Trajectory}``), in m/s² over ms.

    With ``contacts`` a thin panel under each trace shows how many balls touch (0 = the shaft
    floats in the clearance). Titles give RMS and peak so that amplitudes compare even when the
    y-axes differ (``sharey=False``, the default, as the amplitudes differ by an order of
    magnitude).
    """
    _, plt = _mpl()
    n = len(trajectories)
    figsize = figsize or (5.2 * n, 3.9 if contacts else 2.9)
    rows = 2 if contacts else 1
    fig, axs = plt.subplots(rows, n, figsize=figsize, squeeze=False, sharex="col",
                            sharey="row" if sharey else False,
                            gridspec_kw={"height_ratios": [3, 1] if contacts else [1]})
    for j, (label, tr) in enumerate(trajectories.items()):
        ph = tr.physical(bearing)
        t_ms = (ph["t_s"] - ph["t_s"][0]) * 1e3
        a = ph["ax_m_s2"]
        ax = axs[0, j]
        ax.plot(t_ms, a, lw=0.7, color="#1f4e9c")
        rms = float(np.sqrt(np.mean(a * a)))
        ax.set_title(f"{label}\nRMS {rms:.3g} m/s², peak {np.max(np.abs(a)):.3g} m/s²",
                     fontsize=9)
        ax.set_ylabel("vertical acceleration ẍ [m/s²]\n(+ = load direction)" if j == 0 else "")
        ax.grid(alpha=0.3)
        if contacts:
            axc = axs[1, j]
            axc.step(t_ms, tr.contacts, where="mid", lw=0.7, color="#444444")
            top = max(3, int(np.max(tr.contacts)))
            axc.set_ylim(-0.3, top + 0.5)
            axc.set_yticks(range(0, top + 1))
            axc.set_ylabel("balls in\ncontact" if j == 0 else "", fontsize=8)
            axc.text(0.99, 0.95, f"no contact: {100 * tr.contact_loss_fraction:.0f} % of samples",
                     transform=axc.transAxes, ha="right", va="top", fontsize=7)
            axc.grid(alpha=0.3)
        axs[-1, j].set_xlabel("time in the analysed window [ms]")
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------------------------
# Fig. 4: recurrence plots
# ----------------------------------------------------------------------------------------------


def _block_density(m: np.ndarray, max_px: int) -> tuple[np.ndarray, int]:
    n = m.shape[0]
    f = max(1, math.ceil(n / max_px))
    if f == 1:
        return m.astype(float), 1
    k = math.ceil(n / f)
    pad = np.zeros((k * f, k * f))
    pad[:n, :n] = m
    dens = pad.reshape(k, f, k, f).mean(axis=(1, 3))
    return dens, f


def fig4_recurrence_plots(results: Mapping, *, max_px: int = 750, figsize=None,
                          info: Sequence[str] = ("DET", "L", "LAM", "TT")):
    """Recurrence plots of ``{label: RQAResult}`` (the result's ``recurrence`` is drawn).

    A plot larger than ``max_px`` is block-averaged (the shade is the fraction of recurrent
    pairs in the block), so that no recurrence point disappears in the down-sampling.
    """
    _, plt = _mpl()
    from matplotlib.colors import LinearSegmentedColormap
    cmap = LinearSegmentedColormap.from_list("rp", ["#ffffff", "#1f4e9c", "#0b1f45"])
    n = len(results)
    figsize = figsize or (4.6 * n, 4.9)
    fig, axs = plt.subplots(1, n, figsize=figsize, squeeze=False)
    for j, (label, res) in enumerate(results.items()):
        rm = res.recurrence
        m = np.asarray(rm.matrix)
        img, f = _block_density(m, max_px)
        ax = axs[0, j]
        ext = (0.5, m.shape[0] + 0.5, 0.5, m.shape[0] + 0.5)
        ax.imshow(img, origin="lower", cmap=cmap, vmin=0.0, vmax=0.6 if f > 1 else 1.0,
                  interpolation="nearest", extent=ext)
        stats = ", ".join(f"{k} {res[k]:.3g}" for k in info)
        ax.set_title(f"{label}\nε = {res.eps:.3g} (RR {100 * res['RR']:.1f} %); {stats}",
                     fontsize=8.5)
        ax.set_xlabel("i (embedded vector)")
        ax.set_ylabel("j" if j == 0 else "")
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------------------------
# Figs. 5–8: quantifiers against RIC
# ----------------------------------------------------------------------------------------------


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
    _, plt = _mpl()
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
            ax.plot(x, y, color=LAW_COLORS.get(_law_name(law), "k"), lw=1.3, marker="o", ms=2.2,
                    zorder=3, label="sweep")
            ax.grid(alpha=0.25)
            if j == 0:
                fig_no = PAPER_FIGURE_OF.get(meas)
                ax.set_ylabel((f"Fig. {fig_no}: " if fig_no else "") + MEASURE_LABELS.get(meas, meas),
                              fontsize=8.5)
            if i == 0:
                ax.set_title(LAW_TITLES.get(_law_name(law), law), fontsize=9.5)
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


# ----------------------------------------------------------------------------------------------
# Exploration maps
# ----------------------------------------------------------------------------------------------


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
    _, plt = _mpl()
    from matplotlib.colors import LogNorm, Normalize
    laws = list(dict.fromkeys(frame["law"])) if laws is None else list(laws)
    ys = np.sort(frame[y].unique())
    xs = np.sort(frame["ric_um"].unique())
    nr, nc = len(measures), len(laws)
    fig, axs = plt.subplots(nr, nc, figsize=(panel_size[0] * nc + 0.8, panel_size[1] * nr + 0.5),
                            squeeze=False, sharex=True, sharey=True, layout="constrained")

    def edges(v):
        v = np.asarray(v, float)
        if v.size == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])

    for i, meas in enumerate(measures):
        grids = []
        for law in laws:
            sub = frame[frame["law"] == law].pivot_table(index=y, columns="ric_um", values=meas)
            grids.append(sub.reindex(index=ys, columns=xs).to_numpy())
        logm = meas in log_measures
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
            norm = LogNorm(lo, hi)
        else:
            norm = Normalize(lo, hi)
        cmap = (cmaps or {}).get(meas, "viridis")
        for j, (law, g) in enumerate(zip(laws, grids)):
            ax = axs[i, j]
            xe = edges(xs)
            ye = np.exp(edges(np.log(ys))) if log_y else edges(ys)
            pm = ax.pcolormesh(xe, ye, np.ma.masked_invalid(g), cmap=cmap, norm=norm,
                               shading="flat")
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
                ax.yaxis.set_minor_locator(__import__("matplotlib").ticker.NullLocator())
            if i == 0:
                ax.set_title(LAW_TITLES.get(_law_name(law), law), fontsize=9)
            if i == nr - 1:
                ax.set_xlabel("RIC [µm]")
            if j == 0:
                ax.set_ylabel(y_label or y, fontsize=8.5)
        cb = fig.colorbar(pm, ax=list(axs[i]), pad=0.01, fraction=0.05, aspect=12)
        cb.set_label(MEASURE_LABELS.get(meas, meas), fontsize=8)
        if isinstance(norm, LogNorm):   # ticks at 1, 2, 5 × 10^k, plain numbers
            from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
            cb.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            cb.ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            cb.ax.yaxis.set_minor_formatter(NullFormatter())
            cb.ax.tick_params(which="both", labelsize=7)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


# ----------------------------------------------------------------------------------------------
# Teaching figures: contact law, embedding and threshold
# ----------------------------------------------------------------------------------------------


def fig_hertz_contact(trajectory, *, sample: int = 0, bearing: Bearing | None = None,
                      delta_max_um: float = 12.0, figsize=(10.0, 4.0)):
    """Left: the Hertz law Q = K_b·δ^(3/2) in engineering units, with the rotor weight marked.
    Right: the balls of ``trajectory`` at one sample — angular position, deflection δ̃_i and
    force (docs/model.md §2), so the loaded zone and the balls out of contact are visible."""
    _, plt = _mpl()
    from ..dynamics.model import contact_deflections
    b = Bearing() if bearing is None else bearing
    s = scales(b)
    fig = plt.figure(figsize=figsize)
    ax = fig.add_subplot(1, 2, 1)
    d_um = np.linspace(0.0, delta_max_um, 400)
    q = b.k_b * (d_um * 1e-6) ** 1.5
    ax.plot(d_um, q, color="#1f4e9c", lw=2, label="Q = K_b·δ^(3/2)")
    w = b.mass_kg * 9.81
    ax.axhline(w, color="0.4", ls="--", lw=1)
    ax.text(0.2, w, f" rotor weight {w:.0f} N", va="bottom", fontsize=8, color="0.3")
    ax.set_xlabel("contact deflection δ [µm]")
    ax.set_ylabel("ball force Q [N]")
    ax.set_title(f"Hertz contact, K_b = {b.k_b:.3g} N/m^1.5\n"
                 f"(force scale F0 = K_b·x0^1.5 = {s.f0:.0f} N at δ = x0 = {b.x0_um:g} µm)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    p = trajectory.params
    k = int(sample)
    t, x, y = float(trajectory.t[k]), float(trajectory.x[k]), float(trajectory.y[k])
    dl = contact_deflections(p, t, x, y)
    psi = 2 * np.pi * np.arange(p.z) / p.z + p.cage_speed * t
    axp = fig.add_subplot(1, 2, 2, projection="polar")
    axp.set_theta_zero_location("S")      # x (vertical, load direction) points down
    force = b.k_b * (np.clip(dl, 0, None) * b.x0_um * 1e-6) ** 1.5
    fmax = max(float(force.max()), 1e-9)
    for i in range(p.z):
        on = dl[i] > 0
        axp.plot([psi[i], psi[i]], [0, 1], color="0.85", lw=0.8)
        axp.scatter([psi[i]], [1.0], s=60 + 240 * force[i] / fmax,
                    color="#e41a1c" if on else "white", edgecolors="k", zorder=3)
        axp.text(psi[i], 1.28, f"{force[i]:.0f} N" if on else f"gap {-dl[i] * b.x0_um:.1f} µm",
                 ha="center", va="center", fontsize=7)
    axp.set_rmax(1.45)
    axp.set_yticks([])
    axp.set_xticks(np.deg2rad([0, 90, 180, 270]))
    axp.set_xticklabels(["+x (down, load)", "+y", "−x", "−y"], fontsize=7)
    axp.set_title(f"balls at τ = {t:.1f}: RIC {p.ric * b.x0_um:g} µm, shaft at "
                  f"x = {x * b.x0_um:.1f} µm, y = {y * b.x0_um:.1f} µm\n"
                  "red: in contact (size ∝ force), white: out of contact", fontsize=8.5)
    fig.tight_layout()
    return fig


def fig_embedding(x, *, m: int = 5, tau: int = 5, rate: float = 0.05, dt: float | None = None,
                  start: int = 0, length: int = 120, seed: int = 0, figsize=(10.5, 3.6)):
    """Left: a stretch of the z-scored series with the m delayed samples of one vector v_i.
    Right: the distribution of distances ‖v_i − v_j‖ with the fixed-rate threshold ε (the
    ``rate`` quantile; computed exactly by :func:`bearing_app.recurrence.measures`, here from a sample of pairs
    for the picture)."""
    _, plt = _mpl()
    from ..recurrence.embedding import embed
    from ..recurrence.measures import rqa
    from ..recurrence.thresholds import FixedRecurrenceRate
    x = np.asarray(x, float)
    z = (x - x.mean()) / x.std()
    v = embed(z, m, tau)
    res = rqa(x, m=m, tau=tau, threshold=FixedRecurrenceRate(rate))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=figsize, gridspec_kw={"width_ratios": [1.4, 1]})
    seg = np.arange(start, min(start + length, z.size))
    tt = seg * dt if dt else seg
    a1.plot(tt, z[seg], color="0.3", lw=1)
    i0 = start + 10
    idx = i0 + tau * np.arange(m)
    a1.plot((idx * dt) if dt else idx, z[idx], "o", color="#e41a1c", ms=6,
            label=f"v_i = (x_i, x_(i+τ), …, x_(i+(m−1)τ)), m = {m}, τ = {tau}")
    a1.set_xlabel("time (dimensionless τ)" if dt else "sample")
    a1.set_ylabel("z-scored X″")
    a1.legend(fontsize=7.5, loc="upper right")
    a1.set_title(f"delay embedding: one vector spans (m−1)τ = {(m - 1) * tau} samples"
                 + (f" = {(m - 1) * tau * dt:g} time units" if dt else ""), fontsize=9)
    rng = np.random.default_rng(seed)
    n = v.shape[0]
    i = rng.integers(0, n, 40000)
    j = rng.integers(0, n, 40000)
    keep = np.abs(i - j) >= 1
    d = np.linalg.norm(v[i[keep]] - v[j[keep]], axis=1)
    a2.hist(d, bins=80, color="#9ecae1", edgecolor="none", density=True)
    a2.axvline(res.eps, color="#e41a1c", lw=1.5)
    a2.text(res.eps, a2.get_ylim()[1] * 0.9, f" ε = {res.eps:.3g}\n ({100 * rate:g} % of pairs\n closer)",
            color="#e41a1c", fontsize=8, va="top")
    a2.set_xlabel("distance ‖v_i − v_j‖ (Euclidean)")
    a2.set_ylabel("density of pairs")
    a2.set_title("fixed recurrence rate: ε is a quantile", fontsize=9)
    fig.tight_layout()
    return fig
