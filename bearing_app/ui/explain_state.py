"""What a measure counts, and the selection linking the recurrence plot and the trace: the
state and the computations behind :mod:`.explain_view` (param and numpy; no panel, no bokeh).

* :class:`ExplainState` — the measure whose structures are drawn ("none": nothing) and the
  selection, as half-open vector ranges: columns i0..i1 − 1 (the plot's x axis, i) and rows
  j0..j1 − 1 (y, j).
* :class:`MeasureStructures` — the structures one measure of one recurrence plot is computed
  from (:mod:`bearing_app.recurrence.structures`, the measures' own line passes), computed once
  and drawn as segments in plot coordinates for the whole plot or a zoomed-in window, at most
  :data:`MAX_DRAWN` of them (an evenly spaced subset beyond that, said in the caption).
* :func:`box_selection`, :func:`interval_selection`, :func:`selection_spans` — vector index
  ↔ time: vector i = (x_i, x_{i+τ}, …, x_{i+(m−1)τ}) is placed at the time of its first
  sample, t_i (docs/rqa.md §1), in the trace's own units.

Plot coordinates: R_rc is the cell x ∈ [c, c + 1], y ∈ [r, r + 1] of the image
(:mod:`.rp_figure`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import param

from ..recurrence.names import MEASURES
from ..recurrence.structures import line_segments, structure_of, triangle_sample

__all__ = ["CHOICES", "COLUMN_KINDS", "MAX_DRAWN", "TRIPLES", "ExplainState",
           "MeasureStructures", "box_selection",
           "interval_selection", "selection_spans"]

#: The choices of the measure buttons.
CHOICES = ("none", *MEASURES)
#: At most this many segments are drawn (the overview of N = 1500 has ~6 000 diagonal and
#: ~30 000 vertical lines; a few thousand already fill the 450-pixel plot).
MAX_DRAWN = 4000
#: Triples drawn for Clust and Trans.
TRIPLES = 40


class ExplainState(param.Parameterized):
    """The measure shown in the recurrence plot and the linked selection.

    :attr:`measure` is URL-visible like the app's controls (:class:`~.input_widgets.UrlSync`
    takes this state too, through :func:`.inputs.apply`: an unknown name is refused and said in
    :attr:`input_error`); the selection is not (it is a range of one point's vectors)."""

    measure = param.Selector(default="none", objects=list(CHOICES),
                             label="Measure shown in the recurrence plot")
    #: (i0, i1, j0, j1): columns i0..i1 − 1 and rows j0..j1 − 1 of the plot; None: nothing
    selection = param.Parameter(default=None, precedence=-1)
    #: What the last input of :attr:`measure` refused; "" when none.
    input_error = param.String(default="", precedence=-1)

    @classmethod
    def control_names(cls) -> list[str]:
        """The URL-visible parameters: the measure."""
        return ["measure"]


@dataclass
class Drawn:
    """Segments in plot coordinates: ``lines`` (the structures) and ``marked`` (emphasised:
    the longest line; the closed triangles; every other interval of a column), each
    {xa, ya, xb, yb} float32 (a segment from (xa, ya) to (xb, yb)); ``shown`` of ``available`` structures in the window are drawn,
    chosen as ``how`` says ("": all)."""

    lines: dict
    marked: dict
    shown: int
    available: int
    how: str = ""


def _empty() -> dict:
    z = np.zeros(0, dtype=np.float32)
    return {"xa": z, "ya": z, "xb": z, "yb": z}


@dataclass
class MeasureStructures:
    """The structures ``measure`` of ``rp`` counts (see the module docstring); ``facts`` are
    the numbers the caption says, counted from them."""

    rp: object
    measure: str
    lmin: int = 2
    vmin: int = 2
    kind: str = field(init=False)
    facts: dict = field(init=False)

    def __post_init__(self):
        self.kind = structure_of(self.measure, self.rp.convention)
        self.facts = {"K": self.rp.recurrence_count, "N": self.rp.n, "kind": self.kind,
                      "lmin": self.lmin, "vmin": self.vmin}
        self._lines = self._marked = np.zeros((0, 4), dtype=np.float32)
        getattr(self, f"_{self.kind}")()

    # --- the structures of each kind, as plot segments (x0, y0, x1, y1) ---------------------
    def _points(self):
        pass

    def _diagonal(self):
        seg = line_segments(self.rp, "diagonal", self.lmin)
        self._lines_from(seg, dx=0.0, diagonal=True)
        self._mark_longest(seg, diagonal=True)

    def _vertical(self):
        seg = line_segments(self.rp, "vertical", self.vmin)
        self._lines_from(seg, dx=0.5)
        self._mark_longest(seg)

    def _gaps(self):
        every = line_segments(self.rp, "gaps", 1)
        wide = every.length >= 2
        self.facts.update(steps=int((~wide).sum()), gap_sum=every.total, gap_count=len(every))
        self._lines_from(every, dx=0.5, dy=0.5, keep=wide)

    def _restarts(self):
        self._lines_from(line_segments(self.rp, "restarts", 1), dx=0.5, dy=0.5)

    def _rpde(self):
        seg = line_segments(self.rp, "rpde", 1)
        self.facts["t_max"] = int(seg.length.max(initial=0))
        self._lines_from(seg, dx=0.5, dy=0.5)

    def _white(self):
        self._lines_from(line_segments(self.rp, "white", 1), dx=0.5)

    def _triangles(self):
        t = triangle_sample(self.rp, TRIPLES, seed=0)
        if t is None:
            self.facts.update(count=0, closed=0)
            return
        v, u, w = (a.astype(np.float32) + 0.5 for a in (t.v, t.u, t.w))
        # the three recurrences of a triple: (v, u), (v, w) and (u, w), as cells (row, col)
        corners = [(u, v), (w, v), (w, u)]
        edges = np.concatenate([np.stack([*corners[a], *corners[(a + 1) % 3]], axis=1)
                                for a in range(3)])
        closed = np.tile(t.closed, 3)
        self._marked, self._lines = edges[closed], edges[~closed]
        self.facts.update(count=len(t), closed=int(t.closed.sum()))

    def _lines_from(self, seg, dx, dy=0.0, diagonal=False, keep=None):
        self.facts.update(count=len(seg), total=seg.total)
        row, col, length = seg.row, seg.col, seg.length
        if keep is not None:
            row, col, length = row[keep], col[keep], length[keep]
        x0 = col.astype(np.float32) + dx
        y0 = row.astype(np.float32) + dy
        ln = length.astype(np.float32)
        self._lines = np.stack([x0, y0, x0 + ln if diagonal else x0, y0 + ln], axis=1)
        self.facts["drawable"] = len(self._lines)

    def _mark_longest(self, seg, diagonal=False):
        if len(seg) == 0:
            return
        top = seg.length == seg.length.max()
        self.facts["longest"] = int(seg.length.max())
        self.facts["n_longest"] = int(top.sum())
        if self.measure in ("Lmax", "Vmax"):
            self._marked = self._lines[top]

    # --- drawing -----------------------------------------------------------------------------
    def draw(self, window=None, max_drawn: int = MAX_DRAWN, px: int = 450) -> Drawn:
        """The segments crossing ``window`` (x0, x1, y0, y1) or the whole plot (None), at most
        ``max_drawn`` of them: beyond that every k-th column of the plot's column structures,
        an evenly spaced subset of the diagonal lines. Successive intervals of a column
        (T1, T2, RTE) alternate between the two sets, so that each can be told apart, and
        the columns drawn are at least :data:`COLUMN_GAP_PX` apart on a plot ``px`` wide."""
        seg = _inside(self._lines, window)
        if self.kind in COLUMN_KINDS:
            width = self.rp.n if window is None else window[1] - window[0]
            lines, how = _thin(seg, max_drawn, True, math.ceil(width * COLUMN_GAP_PX / px))
        else:
            lines, how = _thin(seg, max_drawn, by_column=self.kind == "vertical")
        marked, _ = _thin(_inside(self._marked, window), max_drawn, by_column=False)
        if self.kind in COLUMN_KINDS:
            odd = _odd_in_column(lines)
            lines, marked = lines[~odd], lines[odd]
        shown = len(lines) + (len(marked) if self.kind in COLUMN_KINDS else 0)
        return Drawn(_columns(lines), _columns(marked), shown, len(seg), how)


#: The kinds whose structures are intervals stacked in a column, and the least distance of
#: two columns drawn of them, in pixels (their intervals tile the columns: closer columns
#: would merge into one patch).
COLUMN_KINDS = ("gaps", "restarts", "rpde", "white")
COLUMN_GAP_PX = 3


def _inside(seg: np.ndarray, window) -> np.ndarray:
    if window is None or len(seg) == 0:
        return seg
    x0, x1, y0, y1 = window
    lo_x, hi_x = np.minimum(seg[:, 0], seg[:, 2]), np.maximum(seg[:, 0], seg[:, 2])
    lo_y, hi_y = np.minimum(seg[:, 1], seg[:, 3]), np.maximum(seg[:, 1], seg[:, 3])
    return seg[(hi_x >= x0) & (lo_x <= x1) & (hi_y >= y0) & (lo_y <= y1)]


def _thin(seg: np.ndarray, max_drawn: int, by_column: bool, min_step: int = 1):
    """(at most max_drawn of the segments, every min_step-th column or more; how they were
    chosen: "" for all of them)."""
    n = len(seg)
    if n <= max_drawn and min_step <= 1:
        return seg, ""
    k = max(math.ceil(n / max_drawn), min_step)
    if by_column:
        cols = np.floor(seg[:, 0]).astype(np.int64)
        for step in range(k, k + 64):        # columns hold different numbers of structures
            kept = cols % step == 0
            if kept.sum() <= max_drawn:
                return seg[kept], f"every {_ordinal(step)} column"
    return seg[::k], "an evenly spaced subset"


def _ordinal(k: int) -> str:
    return f"{k}{'th' if 10 <= k % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(k % 10, 'th')}"


def _odd_in_column(seg: np.ndarray) -> np.ndarray:
    """True for the 2nd, 4th, … segment of each column (the passes list a column's in order)."""
    if len(seg) == 0:
        return np.zeros(0, dtype=bool)
    x = seg[:, 0]
    first = np.r_[True, x[1:] != x[:-1]]
    start = np.maximum.accumulate(np.where(first, np.arange(len(x)), 0))
    return (np.arange(len(x)) - start) % 2 == 1


def _columns(seg: np.ndarray) -> dict:
    if len(seg) == 0:
        return _empty()
    return {k: np.ascontiguousarray(seg[:, a]) for a, k in enumerate(("xa", "ya", "xb", "yb"))}


# --- vector index ↔ time ------------------------------------------------------------------------

def box_selection(x0: float, x1: float, y0: float, y1: float, n: int):
    """The vectors a box of the plot covers, (i0, i1, j0, j1) half-open and inside [0, n];
    None if it covers none in either direction."""
    def span(a, b):
        lo, hi = sorted((float(a), float(b)))
        lo, hi = max(0, math.floor(lo)), min(n, math.ceil(hi))
        return (lo, hi) if hi > lo else None

    cols, rows = span(x0, x1), span(y0, y1)
    return None if cols is None or rows is None else (*cols, *rows)


def interval_selection(t: np.ndarray, n: int, ta: float, tb: float):
    """The vectors whose first sample lies in [ta, tb] of the trace's time axis ``t`` (the
    first n samples start the n vectors), as (i0, i1, i0, i1); None if there is none."""
    lo, hi = sorted((float(ta), float(tb)))
    starts = np.asarray(t[:n], dtype=np.float64)
    i0, i1 = int(np.searchsorted(starts, lo, "left")), int(np.searchsorted(starts, hi, "right"))
    return (i0, i1, i0, i1) if i1 > i0 else None


def selection_spans(t: np.ndarray, selection) -> tuple[tuple[float, float], tuple[float, float]]:
    """The trace's time spans of the columns and of the rows of ``selection``: from the first
    sample of the first vector to that of the last, half a sample wider on each side."""
    t = np.asarray(t, dtype=np.float64)
    half = 0.5 * (t[1] - t[0]) if len(t) > 1 else 0.0
    i0, i1, j0, j1 = selection
    return ((t[i0] - half, t[i1 - 1] + half), (t[j0] - half, t[j1 - 1] + half))
