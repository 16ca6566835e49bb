"""What each measure counts, as structures of the recurrence plot (docs/rqa.md §2, §3;
docs/teaching.md).

* :func:`line_segments` — the diagonal lines, vertical lines, recurrence-time intervals or white
  runs of a :class:`~bearing_app.RecurrenceMatrix`, each as (row, column, length) of its first
  point. They come from the passes the measures use (:mod:`.lines`: the diagonal histogram's
  own pass, the column run finder of the vertical statistics), so counting them gives the
  measures' numbers: the lengths of the diagonal lines ≥ lmin sum to DET·K, the vertical
  ones ≥ vmin to LAM·K, the "gaps" to T1 × their count, and so on (tests/test_line_segments.py).
* :func:`triangle_sample` — a seeded sample of triples (v, u, w) of the recurrence network with
  u, w neighbours of v, and whether u and w are neighbours too (a closed triangle): what Clust
  and Trans count.
* :func:`structure_of` — which of these a measure is computed from, under a convention.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_int
from .conventions import Convention, as_convention
from .lines import (COLUMN_GAPS, COLUMN_RESTARTS, COLUMN_RPDE, COLUMN_VERTICAL, COLUMN_WHITE,
                    column_segments, diagonal_segments)
from .matrix import RecurrenceMatrix
from .names import MEASURES
from .network import _degrees

__all__ = ["KINDS", "Segments", "Triples", "line_segments", "triangle_sample", "structure_of"]

#: The structures of :func:`line_segments`. Each segment starts at (row, col) and runs
#: ``length`` steps: "diagonal" along (row + k, col + k), both triangles (each off-LOI line and
#: its mirror image); "vertical" down column col over rows row..row + length − 1; "gaps" (T1),
#: "restarts" (T2 "crp") and "rpde" (RTE "crp", d = white run + 1) from the recurrent row
#: ``row`` of column col to row + length; "white" (T2, RTE "pyunicorn") the white rows
#: row..row + length − 1 of column col.
KINDS = ("diagonal", "vertical", "gaps", "restarts", "rpde", "white")
_COLUMN = {"vertical": COLUMN_VERTICAL, "gaps": COLUMN_GAPS, "restarts": COLUMN_RESTARTS,
           "rpde": COLUMN_RPDE, "white": COLUMN_WHITE}


@dataclass(frozen=True, eq=False)
class Segments:
    """Structures of one kind (:data:`KINDS`): int64 arrays ``row``, ``col``, ``length``."""

    kind: str
    row: np.ndarray
    col: np.ndarray
    length: np.ndarray

    def __len__(self) -> int:
        return int(self.length.shape[0])

    @property
    def total(self) -> int:
        """The sum of the lengths."""
        return int(self.length.sum())


@dataclass(frozen=True, eq=False)
class Triples:
    """Sampled triples of the recurrence network: u and w are neighbours of v (u ≠ w);
    ``closed`` says whether u and w are neighbours too."""

    v: np.ndarray
    u: np.ndarray
    w: np.ndarray
    closed: np.ndarray

    def __len__(self) -> int:
        return int(self.v.shape[0])


def _check_matrix(recurrence) -> RecurrenceMatrix:
    if not isinstance(recurrence, RecurrenceMatrix):
        raise ValueError(f"recurrence = {type(recurrence).__name__} must be a RecurrenceMatrix "
                         "(bearing_app.recurrence_matrix, or rqa(...).recurrence)")
    return recurrence


def line_segments(recurrence, kind: str = "diagonal", min_length: int = 1) -> Segments:
    """The structures of one ``kind`` (:data:`KINDS`) of ``recurrence`` of length ≥
    ``min_length`` (1 ≤ min_length ≤ N), in the order the measures' passes find them.

    "diagonal" follows the convention's LOI rule for the diagonal measures (in the lines
    unless it is skipped, "pyunicorn"; "crp" has the LOI in R only for w = 0)."""
    rec = _check_matrix(recurrence)
    kind = check_choice("kind", kind, KINDS)
    min_length = check_int("min_length", min_length, 1, rec.n)
    if kind == "diagonal":
        seg = diagonal_segments(rec.bits, rec.n, not rec.convention.diagonal_skips_loi,
                                min_length)
        off = seg[seg[:, 0] != seg[:, 1]]
        seg = np.concatenate([seg, off[:, [1, 0, 2]]])
    else:
        seg = column_segments(rec.bits, rec.n, _COLUMN[kind], min_length)
    return Segments(kind, np.ascontiguousarray(seg[:, 0]), np.ascontiguousarray(seg[:, 1]),
                    np.ascontiguousarray(seg[:, 2]))


def triangle_sample(recurrence, count: int = 200, seed: int = 0) -> Triples:
    """``count`` triples (1 ≤ count ≤ 100 000) through nodes of degree ≥ 2 of the recurrence
    network A = R without its diagonal (docs/rqa.md §2 Clust): a node v drawn uniformly, two
    distinct neighbours u < w of it drawn uniformly; reproducible for a ``seed`` ≥ 0. None
    if no node has degree ≥ 2."""
    rec = _check_matrix(recurrence)
    count = check_int("count", count, 1, 100_000)
    seed = check_int("seed", seed, 0)
    n = rec.n
    deg, loi = np.empty(n, dtype=np.int64), np.empty(n, dtype=np.int64)
    _degrees(rec.bits, n, deg, loi)
    nodes = np.flatnonzero(deg >= 2)
    if nodes.size == 0:
        return None
    rng = np.random.default_rng(seed)
    v = rng.choice(nodes, size=count)
    u, w = np.empty(count, dtype=np.int64), np.empty(count, dtype=np.int64)
    for k, node in enumerate(v):
        nb = np.flatnonzero(_row(rec, node))
        nb = nb[nb != node]
        a, b = rng.choice(nb, size=2, replace=False)
        u[k], w[k] = min(a, b), max(a, b)
    closed = ((rec.bits[u, w >> 6] >> (w & 63).astype(np.uint64)) & np.uint64(1)).astype(bool)
    return Triples(v.astype(np.int64), u, w, closed)


def _row(rec: RecurrenceMatrix, i: int) -> np.ndarray:
    words = np.ascontiguousarray(rec.bits[i], dtype="<u8")
    return np.unpackbits(words.view(np.uint8), bitorder="little")[:rec.n]


def structure_of(measure: str, convention="crp") -> str:
    """What ``measure`` is computed from (docs/rqa.md §2, §3): "points" (RR), a kind of
    :data:`KINDS`, or "triangles" (Clust, Trans)."""
    measure = check_choice("measure", measure, MEASURES)
    conv: Convention = as_convention(convention)
    if measure == "RR":
        return "points"
    if measure in ("DET", "L", "Lmax", "ENTR"):
        return "diagonal"
    if measure in ("LAM", "TT", "Vmax"):
        return "vertical"
    if measure == "T1":
        return "gaps"
    if measure == "T2":
        return "restarts" if conv.t2 == "restart_times" else "white"
    if measure == "RTE":
        return "rpde" if conv.rte == "rpde" else "white"
    return "triangles"
