"""What the figure modules share: colours and labels (from :mod:`bearing_app.study.palette`,
the app's too), the clearance-class bands and saving to PNG."""

from __future__ import annotations

from ._mpl import pyplot  # noqa: F401  (first: without matplotlib, fails with the install hint)

import os

from ..study.classes import CLEARANCE_CLASSES
from ..study.palette import CLASS_COLORS, LAW_COLORS, LAW_TITLES, MEASURE_LABELS

__all__ = ["class_bands", "save", "law_color", "law_title", "measure_label"]


def law_name(label: str) -> str:
    """The law of a sweep label: ``"stepped#2"`` → ``"stepped"``."""
    return str(label).split("#")[0]


def law_color(label: str) -> str:
    """The law's colour (black for a law without one)."""
    return LAW_COLORS.get(law_name(label), "k")


def law_title(label: str) -> str:
    """A panel title for the law of ``label`` (the label itself for a law without one)."""
    return LAW_TITLES.get(law_name(label), label)


def measure_label(measure: str) -> str:
    """The axis label of a measure or statistic (its name if it has none)."""
    return MEASURE_LABELS.get(measure, measure)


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
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight", facecolor="white")
    return str(path)
