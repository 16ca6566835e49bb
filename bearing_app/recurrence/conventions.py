"""RQA conventions as data: which rules a tool applies (docs/rqa.md §1–§3).

A :class:`Convention` is a small frozen record of rules, read by the kernels' front ends; it is
not a bag of independent switches (only the two presets are tested as wholes, and
:func:`as_convention` accepts a preset name or a Convention).

``CRP`` — the CRP Toolbox's ``crqa`` (docs/rqa.md §1–§2), the default:

* z-score the series first, with MATLAB's ``std`` (sample standard deviation, n − 1), as crqa
  does (``(x - mean(x)) ./ std(x)``);
* fixed ε: ``d < ε``; fixed recurrence rate q: ε = the ⌈q·M⌉-th smallest distance among the
  M = (N − w)(N − w + 1)/2 pairs i < j with j − i ≥ w, then ``d ≤ ε``, so RR = q up to ties
  (within one pair). For w = 0 the count M includes i = j (docs/rqa.md §1, choices):
  the sample is the pairs i ≤ j, the N zero self-distances included. Then the N LOI points
  count once in K but the sample treats them like pairs, and RR = (2⌈q·M⌉ − N)/N² falls short of
  q by about (1 − q)/N (0.06 % absolute at N = 1500); w ≥ 1 hits the target;
* every measure on R^w (R_ij = 0 where |i − j| < w); the line of identity (LOI) is in R only
  when w = 0, and then it counts as a diagonal line like any other;
* RR = K / ((N − w)(N − w + 1)) (K / N² for w = 0); Lmax, Vmax = the longest line of at least
  lmin / vmin (0 if none);
* T2 from the restart times of runs, RTE = normalised recurrence-period-density entropy,
  Clust = mean of C_v over nodes of degree ≥ 2, Trans = tr A³ / Σ_v k_v².

``PYUNICORN`` — pyunicorn 1.0 ``RecurrencePlot`` / ``RecurrenceNetwork`` (docs/rqa.md §3), checked rule
by rule against pyunicorn itself in tests/test_rqa_pyunicorn.py:

* no z-score by default (if asked: the population std, as ``normalize_time_series`` does);
* fixed ε: ``d < ε``; fixed rate q: ε = sorted(all N² distances, the N zero self-distances
  included)[int(q·(N² − 1))], then ``d < ε`` (so ε = 0 and an empty R when q·(N² − 1) < N);
* R keeps its LOI (R_ii = [0 < ε]) whatever the Theiler window; RR = ΣR / N²;
* DET, L, Lmax, ENTR on R without the LOI (numerator *and* denominator of DET: pyunicorn's
  denominator is Σ l·P(l) over the off-LOI lines, i.e. K − N);
* LAM, TT, Vmax, T1 on R with the LOI (LAM's denominator is ΣR including the LOI);
* T2 = mean length of the white vertical lines (runs of 0, those touching the borders included),
  RTE = unnormalised Shannon entropy (ln) of their length distribution;
* Clust = mean over all N nodes of C_v, with C_v = 0 where k_v < 2 (A = R − I);
  Trans = tr A³ / Σ_v k_v(k_v − 1), the standard transitivity (igraph's).

Where pyunicorn 1.0 differs from the "crp" rules, the preset follows pyunicorn (its purpose is
agreement with it; docs/rqa.md §3 lists each rule):

* ``max_diaglength`` / ``max_vertlength`` return the longest line of *any* length; lmin and vmin
  do not apply to Lmax and Vmax ("crp" returns 0 when no line reaches lmin).
* pyunicorn converts the series to float32 before embedding (``to_cy(time_series, FIELD)``,
  FIELD = float32), then computes distances in float64. We do not round the input: agreement is
  exact for series that are representable in float32; for others ε differs in the 7th digit and
  a few borderline pairs can flip.
* pyunicorn adds 1e-8 to every denominator (``self._epsilon``), so where a ratio is undefined it
  returns 0 (e.g. TT with no vertical line ≥ vmin) and elsewhere it is off by ~1e-8/denominator.
  We return NaN for undefined ratios (docs/rqa.md §2) and the exact ratio otherwise.
* pyunicorn has no Theiler window. With w ≥ 2 this preset clears the band 0 < |i − j| < w and
  keeps the LOI and the threshold rule unchanged (the N² distances are still the sample for the
  fixed rate); w = 0 and w = 1 are the same and equal pyunicorn.
* pyunicorn has no T1; this preset uses the crp definition of T1 on R with its LOI.

An empty line histogram gives ENTR = 0 in both presets (an empty sum; crqa and pyunicorn do the
same), L = 0 (docs/rqa.md §2), and for "pyunicorn" RTE = 0 when there is no white line.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .._validation import check_choice

__all__ = ["Convention", "CRP", "PYUNICORN", "CONVENTIONS", "METRICS", "as_convention"]

#: Distance names accepted by ``metric``, in the order of their codes inside the kernels.
METRICS = ("euclidean", "max", "manhattan")


@dataclass(frozen=True)
class Convention:
    """The rules of one RQA tool. See the module docstring for the two presets."""

    name: str
    #: z-score the series by default (``normalize=None`` means this).
    zscore: bool
    #: delta degrees of freedom of the z-score's std (1: MATLAB ``std``; 0: numpy ``std``).
    zscore_ddof: int
    #: fixed-rate selection: "ceil_pairs" (⌈q·M⌉-th of the M pairs j − i ≥ w) or
    #: "pyunicorn_index" (sorted N² distances at int(q·(N² − 1))).
    rate_selection: str
    #: recurrence test under a fixed rate: True for d < ε, False for d ≤ ε.
    rate_strict: bool
    #: recurrence test under a fixed ε: True for d < ε, False for d ≤ ε.
    eps_strict: bool
    #: the LOI is in R: "theiler" (only when w = 0) or "always" (R_ii = [test(0, ε)]).
    loi: str
    #: diagonal-line measures (DET, L, Lmax, ENTR) ignore the LOI even when it is in R.
    diagonal_skips_loi: bool
    #: RR denominator: "theiler_pairs" ((N − w)(N − w + 1), N² for w = 0) or "n_squared".
    rr_denominator: str
    #: Lmax/Vmax: "at_least_min" (longest line ≥ lmin/vmin, else 0) or "any" (longest line).
    max_line: str
    #: "restart_times" (crqa's T2) or "white_line_mean" (pyunicorn's mean recurrence time).
    t2: str
    #: "rpde" (crqa's normalised RTE) or "white_line_entropy" (pyunicorn's white_vert_entropy).
    rte: str
    #: "mean_degree_ge_2" (crqa) or "mean_all_nodes" (pyunicorn: C_v = 0 where k_v < 2).
    clust: str
    #: "sum_k_squared" (crqa: tr A³ / Σ k²) or "connected_triples" (tr A³ / Σ k(k − 1)).
    trans: str

    _CHOICES = {
        "rate_selection": ("ceil_pairs", "pyunicorn_index"),
        "loi": ("theiler", "always"),
        "rr_denominator": ("theiler_pairs", "n_squared"),
        "max_line": ("at_least_min", "any"),
        "t2": ("restart_times", "white_line_mean"),
        "rte": ("rpde", "white_line_entropy"),
        "clust": ("mean_degree_ge_2", "mean_all_nodes"),
        "trans": ("sum_k_squared", "connected_triples"),
    }

    def __post_init__(self):
        for fname, choices in self._CHOICES.items():
            check_choice(f"Convention.{fname}", getattr(self, fname), choices)
        check_choice("Convention.zscore_ddof", self.zscore_ddof, (0, 1))

    def to_dict(self) -> dict:
        """Plain JSON-able dict of the rules."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    @classmethod
    def from_dict(cls, d: dict) -> "Convention":
        return cls(**d)


CRP = Convention(
    name="crp", zscore=True, zscore_ddof=1, rate_selection="ceil_pairs", rate_strict=False,
    eps_strict=True, loi="theiler", diagonal_skips_loi=False, rr_denominator="theiler_pairs",
    max_line="at_least_min", t2="restart_times", rte="rpde", clust="mean_degree_ge_2",
    trans="sum_k_squared")

PYUNICORN = Convention(
    name="pyunicorn", zscore=False, zscore_ddof=0, rate_selection="pyunicorn_index",
    rate_strict=True, eps_strict=True, loi="always", diagonal_skips_loi=True,
    rr_denominator="n_squared", max_line="any", t2="white_line_mean", rte="white_line_entropy",
    clust="mean_all_nodes", trans="connected_triples")

#: The presets by name.
CONVENTIONS = {"crp": CRP, "pyunicorn": PYUNICORN}


def as_convention(convention) -> Convention:
    """A preset name ("crp", "pyunicorn") or a :class:`Convention` → the Convention."""
    if isinstance(convention, Convention):
        return convention
    return CONVENTIONS[check_choice("convention", convention, tuple(CONVENTIONS))]
