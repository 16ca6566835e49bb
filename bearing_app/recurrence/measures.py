"""Recurrence quantification analysis: the 13 measures of docs/rqa.md §2 ("crp") and §3 ("pyunicorn").

``rqa(x, …)`` embeds x, builds R^w (:mod:`bearing_app.recurrence.matrix`), computes the line histograms
and recurrence-time sums (:mod:`bearing_app.recurrence.lines`) and the network sums
(:mod:`bearing_app.recurrence.network`) in numba kernels, and evaluates each measure as a small function of
those; ``rqa_from_matrix(R, …)`` does the same for a precomputed 0/1 matrix.

Notation: N vectors, Theiler window w, K = ΣR^w, P(l) diagonal lines, P(v) vertical lines.
The measures ("crp"; the "pyunicorn" differences are listed in :mod:`bearing_app.recurrence.conventions`):

========  ====================================================================================
RR        K / ((N − w)(N − w + 1)); K / N² for w = 0
DET       Σ_{l≥lmin} l·P(l) / Σ_l l·P(l) (the denominator is K; NaN if K = 0)
L         Σ_{l≥lmin} l·P(l) / Σ_{l≥lmin} P(l); 0 if there is no such line
Lmax      longest diagonal line with l ≥ lmin; 0 if none (LOI excluded when w ≥ 1)
ENTR      −Σ_{l≥lmin} p(l) ln p(l), p(l) = P(l) / Σ_{l≥lmin} P(l); 0 if there is no such line
LAM       Σ_{v≥vmin} v·P(v) / Σ_v v·P(v) (= K; NaN if K = 0)
TT        Σ_{v≥vmin} v·P(v) / Σ_{v≥vmin} P(v); NaN if there is no such line
Vmax      longest vertical line with v ≥ vmin; 0 if none
T1        mean gap between successive recurrent rows of a column, pooled over columns; NaN if none
T2        mean gap between successive restarts (runs of 1 not starting in row 0), pooled; NaN
RTE       −Σ p(t) ln p(t) / ln T_max over d = white run + 1 (inner runs, LOI set); NaN if T_max < 3
Clust     mean of (A³)_vv / (k_v(k_v − 1)) over nodes with k_v ≥ 2; NaN if none
Trans     tr A³ / Σ_v k_v²; NaN if 0
========  ====================================================================================

Every value is a float (Lmax, Vmax are integral). Undefined ratios are NaN, never a fudge term.
:data:`NAMES` and :data:`DESCRIPTIONS` give each measure's name and a one-line plain-language
description (for the app's tables and the notebooks).

Differences from crqa itself (CRP Toolbox): crqa computes T1 and T2 on the flattened matrix
(gaps across column boundaries leak in) when there are more than 1000 columns; here they are
always computed per column, as crqa's own path for small plots does. crqa's Clust (rev. 5.45)
averages over all nodes and becomes NaN as soon as one node has k_v < 2; docs/rqa.md (rev. 5.63)
averages over the nodes with k_v ≥ 2, which is what "crp" does. For w = 0 crqa keeps the LOI
as self-loops in the network; docs/rqa.md (and "crp") uses A = R^w with a zero diagonal.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from .._validation import check_finite_array, check_int
from .conventions import CONVENTIONS, METRICS, Convention, as_convention
from .cost import check_memory
from .names import MEASURES, PARTS, check_measures, parts_needed
from .lines import (WHITE_ALL, WHITE_NONE, WHITE_RPDE, count_bits, diagonal_histogram,
                    vertical_statistics)
from .network import clustering, degrees_and_triangles, transitivity
from .matrix import (RecurrenceMatrix, build_matrix, check_span, matrix_from_dense,
                     normalize_series)
from .settings import RQASettings
from .thresholds import FixedRecurrenceRate, FixedThreshold

__all__ = ["rqa", "rqa_from_matrix", "RQAResult", "RQASettings", "MEASURES", "NAMES",
           "DESCRIPTIONS", "NotComputed", "PARTS"]

#: The name of each measure, in :data:`MEASURES` order.
NAMES = {
    "RR": "recurrence rate", "DET": "determinism", "L": "mean diagonal line length",
    "Lmax": "longest diagonal line", "ENTR": "entropy of diagonal lengths",
    "LAM": "laminarity", "TT": "trapping time", "Vmax": "longest vertical line",
    "T1": "recurrence time, 1st type", "T2": "recurrence time, 2nd type",
    "RTE": "recurrence time entropy", "Clust": "clustering coefficient", "Trans": "transitivity",
}

#: One plain-language line per measure, in :data:`MEASURES` order (the formulas: docs/rqa.md).
DESCRIPTIONS = {
    "RR": "How often the signal comes back near a state it was in: the share of pairs of "
          "states closer than ε.",
    "DET": "Share of the recurrences on diagonal lines, i.e. stretches where the signal repeats "
           "an earlier stretch: how deterministic it is.",
    "L": "Mean length of the diagonal lines: how long the signal keeps repeating a stretch.",
    "Lmax": "Longest diagonal line: the longest stretch the signal repeats.",
    "ENTR": "Entropy of the diagonal line lengths: how varied the repeated stretches are.",
    "LAM": "Share of the recurrences on vertical lines, i.e. times when the state hardly "
           "changes (laminar phases).",
    "TT": "Mean length of the vertical lines: how long the signal stays near one state.",
    "Vmax": "Longest vertical line: the longest time the signal stays near one state.",
    "T1": "Mean time between successive recurrences to the same state.",
    "T2": "Mean time until the signal returns to a state after it has left it.",
    "RTE": "Entropy of the return times: low when the signal returns at one regular period, "
           "high when the return times are spread out.",
    "Clust": "Clustering of the recurrence network: how often two states near a third one are "
             "also near each other.",
    "Trans": "Transitivity of the recurrence network: the share of closed triangles overall, "
             "high for regular, low-dimensional motion.",
}


_DEFAULTS = RQASettings()


# ----------------------------------------------------------------------------------------------
# Result
# ----------------------------------------------------------------------------------------------


class NotComputed(KeyError):
    """A measure that was left out by ``measures=`` (a KeyError, so ``in`` and ``get`` work)."""

    def __str__(self) -> str:
        return str(self.args[0])


class RQAResult(Mapping):
    """The measures computed, as a read-only mapping (``result["DET"]``) in :data:`MEASURES`
    order: all 13 by default, only those asked for with ``measures=`` (docs/rqa.md §6).

    A measure that was not computed is absent, not NaN (NaN means "computed and undefined"):
    ``result["Clust"]`` raises :class:`NotComputed` (a KeyError) saying so, ``"Clust" in result``
    is False, and ``not_computed`` lists the absent names. Attributes: ``eps`` (the threshold
    distance used; NaN for a caller's matrix), ``settings`` (:class:`RQASettings`; None for
    :func:`rqa_from_matrix`), ``recurrence`` (the :class:`~bearing_app.RecurrenceMatrix` the
    measures were computed from), ``computed`` and ``not_computed`` (tuples of names).
    """

    __slots__ = ("_values", "eps", "settings", "recurrence", "computed", "not_computed")

    def __init__(self, values: dict, eps: float, settings: RQASettings | None,
                 recurrence: RecurrenceMatrix | None = None):
        self._values = {k: float(values[k]) for k in MEASURES if k in values}
        self.computed = tuple(self._values)
        self.not_computed = tuple(k for k in MEASURES if k not in values)
        self.eps = float(eps)
        self.settings = settings
        self.recurrence = recurrence

    def __getitem__(self, key: str) -> float:
        try:
            return self._values[key]
        except KeyError:
            if key in MEASURES:
                raise NotComputed(f"{key} was not computed: this result holds only "
                                  f"{', '.join(self.computed)} (rqa(..., measures=...))"
                                  ) from None
            raise

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def to_dict(self) -> dict:
        """The computed measures as a plain {name: float} dict."""
        return dict(self._values)

    def __repr__(self) -> str:
        vals = ", ".join(f"{k}={v:.6g}" for k, v in self._values.items())
        skipped = f", not computed: {', '.join(self.not_computed)}" if self.not_computed else ""
        return f"RQAResult({vals}, eps={self.eps:.6g}{skipped})"


# ----------------------------------------------------------------------------------------------
# Measures as functions of the histograms (one per measure or per family sharing a histogram)
# ----------------------------------------------------------------------------------------------


def _ratio(num, den) -> float:
    return num / den if den else math.nan


def _lengths(hist: np.ndarray) -> np.ndarray:
    return np.arange(hist.shape[0], dtype=np.int64)


def recurrence_rate(K: int, n: int, w: int, rule: str) -> float:
    """RR: K over the entries outside the Theiler window (or over N²)."""
    if rule == "n_squared" or w == 0:
        return K / (n * n)
    return K / ((n - w) * (n - w + 1))


def line_fraction(hist: np.ndarray, lmin: int) -> float:
    """DET / LAM: points on lines of length ≥ lmin over all points on lines."""
    ell = _lengths(hist)
    return _ratio(int((ell[lmin:] * hist[lmin:]).sum()), int((ell * hist).sum()))


def mean_line(hist: np.ndarray, lmin: int, empty: float) -> float:
    """L / TT: mean length of the lines of length ≥ lmin; ``empty`` if there is none."""
    count = int(hist[lmin:].sum())
    if count == 0:
        return empty
    return int((_lengths(hist)[lmin:] * hist[lmin:]).sum()) / count


def longest_line(hist: np.ndarray, lmin: int, rule: str) -> float:
    """Lmax / Vmax: longest line with l ≥ lmin ("at_least_min") or of any length ("any")."""
    nz = np.flatnonzero(hist[lmin:] if rule == "at_least_min" else hist)
    if nz.size == 0:
        return 0.0
    return float(nz[-1] + (lmin if rule == "at_least_min" else 0))


def entropy(hist: np.ndarray, lmin: int = 1) -> float:
    """ENTR (and pyunicorn's RTE): −Σ p ln p of the counts at lengths ≥ lmin (natural log); 0
    for an empty histogram."""
    h = hist[lmin:]
    h = h[h > 0]
    if h.size == 0:
        return 0.0
    p = h / h.sum()
    return float(-(p * np.log(p)).sum()) + 0.0       # + 0.0: no −0.0 for one length


def rpde(dhist: np.ndarray) -> float:
    """RTE of docs/rqa.md §2: entropy of the d histogram over ln T_max; NaN if T_max < 3."""
    nz = np.flatnonzero(dhist)
    if nz.size == 0 or nz[-1] < 3:
        return math.nan
    return entropy(dhist) / math.log(int(nz[-1]))


def mean_white_line(whist: np.ndarray) -> float:
    """pyunicorn's mean recurrence time: mean white vertical line length; NaN if none."""
    return _ratio(int((_lengths(whist) * whist).sum()), int(whist.sum()))


def recurrence_time_1(sums: np.ndarray) -> float:
    """T1: pooled mean gap between successive recurrent rows of a column; NaN if none."""
    return _ratio(int(sums[0]), int(sums[1]))


def recurrence_time_2(sums: np.ndarray, whist: np.ndarray, rule: str) -> float:
    """T2: crqa's mean restart gap ("restart_times") or pyunicorn's mean white line length."""
    if rule == "restart_times":
        return _ratio(int(sums[2]), int(sums[3]))
    return mean_white_line(whist)


def recurrence_time_entropy(whist: np.ndarray, rule: str) -> float:
    """RTE: crqa's normalised RPDE ("rpde") or pyunicorn's white-line entropy."""
    return rpde(whist) if rule == "rpde" else entropy(whist)


def measures_from_bits(bits: np.ndarray, n: int, w: int, lmin: int, vmin: int,
                       conv: Convention, measures: tuple = MEASURES) -> dict:
    """The measures (names from :data:`MEASURES`) of a symmetric bit-set R^w under a
    convention; only the parts they need are computed (docs/rqa.md §6)."""
    parts = parts_needed(measures, conv)
    out = {}
    if "RR" in measures:
        out["RR"] = recurrence_rate(count_bits(bits), n, w, conv.rr_denominator)
    if "diagonal" in parts:
        dhist = diagonal_histogram(bits, n, not conv.diagonal_skips_loi)
        out.update(DET=line_fraction(dhist, lmin), L=mean_line(dhist, lmin, empty=0.0),
                   Lmax=longest_line(dhist, lmin, conv.max_line), ENTR=entropy(dhist, lmin))
    if "vertical" in parts:
        mode = (WHITE_NONE if "white" not in parts else
                WHITE_RPDE if conv.rte == "rpde" else WHITE_ALL)
        vhist, whist, sums = vertical_statistics(bits, n, mode)
        out.update(LAM=line_fraction(vhist, vmin), TT=mean_line(vhist, vmin, empty=math.nan),
                   Vmax=longest_line(vhist, vmin, conv.max_line),
                   T1=recurrence_time_1(sums), T2=recurrence_time_2(sums, whist, conv.t2),
                   RTE=recurrence_time_entropy(whist, conv.rte) if "white" in parts else None)
    if "network" in parts:
        deg, tri = degrees_and_triangles(bits, n)
        out.update(Clust=clustering(deg, tri, conv.clust), Trans=transitivity(deg, tri, conv.trans))
    return {k: out[k] for k in measures}


# ----------------------------------------------------------------------------------------------
# Entry points
# ----------------------------------------------------------------------------------------------


def _settings_of(given: RQASettings, settings) -> RQASettings:
    """``settings`` if given (the keywords ``given`` must be the defaults), else ``given``."""
    if settings is None:
        return given
    if not isinstance(settings, RQASettings):
        raise ValueError(f"settings = {settings!r} must be an RQASettings")
    if given != _DEFAULTS:
        changed = [f.name for f in dataclasses.fields(RQASettings)
                   if getattr(given, f.name) != getattr(_DEFAULTS, f.name)]
        raise ValueError("pass either settings=RQASettings(...) or keyword parameters, not both "
                         f"(also given: {', '.join(changed)})")
    return settings


def rqa(x, m: int = 5, tau: int = 5, threshold=FixedRecurrenceRate(0.05),
        metric: str = "euclidean", theiler: int = 1, lmin: int = 2, vmin: int = 2,
        convention="crp", normalize: bool | None = None, *,
        settings: RQASettings | None = None, measures=None) -> RQAResult:
    """The 13 RQA measures of the series ``x`` (docs/rqa.md §2/§3), or those in ``measures``.

    Either give the keywords or ``settings=RQASettings(...)`` (then the keywords must be left at
    their defaults). ``threshold`` is :class:`FixedRecurrenceRate` (default 5 %) or
    :class:`FixedThreshold`; ``convention`` "crp" (default), "pyunicorn" or a Convention;
    ``normalize`` None for the convention's default. ``measures``: names from
    :data:`MEASURES` (None: all 13); only the parts they need are computed, and the result
    holds only them (docs/rqa.md §6 gives the cost of each part).
    """
    measures = check_measures(measures)
    settings = _settings_of(RQASettings(m=m, tau=tau, threshold=threshold, metric=metric,
                                        theiler=theiler, lmin=lmin, vmin=vmin,
                                        convention=convention, normalize=normalize), settings)
    conv = settings.rules
    x = check_finite_array("x", x)                 # validated once, here; the builder trusts it
    n_vec = settings.check_length(x.shape[0])
    check_memory(x.shape[0], settings.m, settings.tau,
                 isinstance(settings.threshold, FixedRecurrenceRate))
    x, normalize = normalize_series(x, settings.normalize, conv)
    check_span(x, settings.m, settings.metric)
    rec = build_matrix(x, settings.m, settings.tau, settings.threshold, settings.metric,
                       settings.theiler, conv, normalize)
    values = measures_from_bits(rec.bits, n_vec, rec.theiler, settings.lmin, settings.vmin, conv,
                                measures)
    return RQAResult(values, rec.eps, settings, rec)


def rqa_from_matrix(R, lmin: int = 2, vmin: int = 2, theiler: int = 1,
                    convention="crp", *, measures=None) -> RQAResult:
    """The 13 measures of a precomputed recurrence matrix R (0/1 or bool, square, symmetric).

    The Theiler window is applied to R as the convention says ("crp": R_ij = 0 for |i − j| < w;
    "pyunicorn": the band 0 < |i − j| < w is cleared and the LOI is kept as given), so passing
    ``recurrence_matrix(...).matrix`` with the same window gives the same measures. ``eps`` is
    NaN and ``settings`` None. ``measures`` as for :func:`rqa`.
    """
    measures = check_measures(measures)
    conv = as_convention(convention)
    lmin = check_int("lmin", lmin, 1, math.inf)
    vmin = check_int("vmin", vmin, 1, math.inf)
    rec = matrix_from_dense(R, theiler, conv)
    values = measures_from_bits(rec.bits, rec.n, rec.theiler, lmin, vmin, conv, measures)
    return RQAResult(values, math.nan, None, rec)


def _warm() -> None:
    """Run every RQA kernel once on a tiny input (both conventions, all metrics, both rules)."""
    from ._rate_select import _rate_bits
    from .matrix import recurrence_matrix

    x = np.sin(np.arange(60) * 0.4) + 0.01 * np.cos(np.arange(60) * 1.7)
    for conv in CONVENTIONS:
        for metric in METRICS:
            for threshold in (FixedRecurrenceRate(0.1), FixedThreshold(0.5)):
                rqa(x, m=3, tau=2, threshold=threshold, metric=metric, convention=conv)
    rqa_from_matrix(_dense_example(), theiler=1)
    big = np.sin(np.arange(420) * 0.3) * np.cos(np.arange(420) * 0.011)
    _rate_bits(big, 1, 1, 0, 1, 0.05, CONVENTIONS["crp"])                       # bracket path
    _rate_bits(big, 1, 1, 0, 1, 0.05, CONVENTIONS["crp"], force_fallback=True)  # histogram
    _ = recurrence_matrix(x, 3, 2, FixedThreshold(0.5)).matrix                  # unpacking


def _dense_example() -> np.ndarray:
    """A small symmetric 0/1 matrix (used by the warm-up)."""
    r = np.eye(6, dtype=np.uint8)
    r[0, 1] = r[1, 0] = r[1, 2] = r[2, 1] = r[3, 5] = r[5, 3] = 1
    return r
