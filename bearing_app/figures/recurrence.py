"""Figures of the signal and its recurrences (notebook 02): the vertical acceleration at two
(or more) clearances (paper Fig. 3), their recurrence plots (Fig. 4), and a teaching figure of
the delay embedding and the fixed-rate threshold ε.

Each function returns a ``matplotlib.figure.Figure``; nothing is shown or saved unless asked
(:func:`save`).
"""

from __future__ import annotations

from ._mpl import pyplot  # first: without matplotlib, fails with the install hint

from collections.abc import Mapping, Sequence

import numpy as np

from ._style import save
from ..dynamics.params import Bearing
from ..recurrence.matrix import block_density

__all__ = ["fig3_time_series", "fig4_recurrence_plots", "fig_embedding", "save"]


def fig3_time_series(trajectories: Mapping, *, bearing: Bearing | None = None, sharey: bool = False,
                     contacts: bool = True, figsize=None):
    """Vertical acceleration of each trajectory (``{label: Trajectory}``), in m/s² over ms.

    With ``contacts`` a thin panel under each trace shows how many balls touch (0 = the shaft
    floats in the clearance). Titles give RMS and peak so that amplitudes compare even when the
    y-axes differ (``sharey=False``, the default, as the amplitudes differ by an order of
    magnitude).
    """
    plt = pyplot()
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
            _contacts_panel(axs[1, j], t_ms, tr, first=(j == 0))
        axs[-1, j].set_xlabel("time in the analysed window [ms]")
    fig.tight_layout()
    return fig


def _contacts_panel(axc, t_ms, tr, *, first: bool) -> None:
    """The number of balls in contact over time, and the fraction of samples with none."""
    axc.step(t_ms, tr.contacts, where="mid", lw=0.7, color="#444444")
    top = max(3, int(np.max(tr.contacts)))
    axc.set_ylim(-0.3, top + 0.5)
    axc.set_yticks(range(0, top + 1))
    axc.set_ylabel("balls in\ncontact" if first else "", fontsize=8)
    axc.text(0.99, 0.95, f"no contact: {100 * tr.contact_loss_fraction:.0f} % of samples",
             transform=axc.transAxes, ha="right", va="top", fontsize=7)
    axc.grid(alpha=0.3)


def fig4_recurrence_plots(results: Mapping, *, max_px: int = 750, figsize=None,
                          info: Sequence[str] = ("DET", "L", "LAM", "TT")):
    """Recurrence plots of ``{label: RQAResult}`` (the result's ``recurrence`` is drawn).

    A plot larger than ``max_px`` is block-averaged (the shade is the fraction of recurrent
    pairs in the block), so that no recurrence point disappears in the down-sampling.
    """
    plt = pyplot()
    from matplotlib.colors import LinearSegmentedColormap
    cmap = LinearSegmentedColormap.from_list("rp", ["#ffffff", "#1f4e9c", "#0b1f45"])
    n = len(results)
    figsize = figsize or (4.6 * n, 4.9)
    fig, axs = plt.subplots(1, n, figsize=figsize, squeeze=False)
    for j, (label, res) in enumerate(results.items()):
        rm = res.recurrence
        img, f = block_density(rm, max_px)
        ax = axs[0, j]
        ext = (0.5, rm.n + 0.5, 0.5, rm.n + 0.5)
        ax.imshow(img, origin="lower", cmap=cmap, vmin=0.0, vmax=0.6 if f > 1 else 1.0,
                  interpolation="nearest", extent=ext)
        stats = ", ".join(f"{k} {res[k]:.3g}" for k in info)
        ax.set_title(f"{label}\nε = {res.eps:.3g} (RR {100 * res['RR']:.1f} %); {stats}",
                     fontsize=8.5)
        ax.set_xlabel("i (embedded vector)")
        ax.set_ylabel("j" if j == 0 else "")
    fig.tight_layout()
    return fig


def fig_embedding(x, *, m: int = 5, tau: int = 5, rate: float = 0.05, dt: float | None = None,
                  start: int = 0, length: int = 120, seed: int = 0, figsize=(10.5, 3.6)):
    """Left: a stretch of the z-scored series with the m delayed samples of one vector v_i.
    Right: the distribution of distances ‖v_i − v_j‖ with the fixed-rate threshold ε (the
    ``rate`` quantile; computed exactly by :func:`bearing_app.recurrence.measures`, here from a sample of pairs
    for the picture)."""
    plt = pyplot()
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
