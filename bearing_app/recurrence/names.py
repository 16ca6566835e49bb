"""The names of the 13 measures and the parts of the computation each needs (docs/rqa.md §6).

Numba-free, so the command line can offer and check ``--measures`` without loading a kernel.
"""

from __future__ import annotations

__all__ = ["MEASURES", "PARTS", "FORMULAS", "FORMULAS_PYUNICORN", "check_measures", "parts_needed"]

#: The 13 measures, in crqa's output order.
MEASURES = ("RR", "DET", "L", "Lmax", "ENTR", "LAM", "TT", "Vmax", "T1", "T2", "RTE", "Clust",
            "Trans")


#: Each measure's formula under "crp" in one line of plain text (docs/rqa.md §2: K recurrent
#: points, P(l) diagonal and P(v) vertical lines of length l, v; k_v the degree and t_v twice
#: the triangles of node v); "pyunicorn" differs where :data:`FORMULAS_PYUNICORN` says.
FORMULAS = {
    "RR": "RR = K / ((N − w)(N − w + 1))",
    "DET": "DET = Σ_{l≥lmin} l·P(l) / K",
    "L": "L = Σ_{l≥lmin} l·P(l) / Σ_{l≥lmin} P(l)",
    "Lmax": "Lmax = the largest l ≥ lmin with P(l) > 0",
    "ENTR": "ENTR = −Σ_{l≥lmin} p(l)·ln p(l),  p(l) = P(l) / Σ_{l≥lmin} P(l)",
    "LAM": "LAM = Σ_{v≥vmin} v·P(v) / K",
    "TT": "TT = Σ_{v≥vmin} v·P(v) / Σ_{v≥vmin} P(v)",
    "Vmax": "Vmax = the largest v ≥ vmin with P(v) > 0",
    "T1": "T1 = Σ (r_{k+1} − r_k) / their number,  r_k the recurrent rows of a column",
    "T2": "T2 = Σ (s_{k+1} − s_k) / their number,  s_k the rows where a run of recurrences "
          "starts after a gap",
    "RTE": "RTE = −Σ_t p(t)·ln p(t) / ln T_max,  t = white gap + 1 between two recurrences",
    "Clust": "Clust = mean over the states v with k_v ≥ 2 of t_v / (k_v (k_v − 1))",
    "Trans": "Trans = Σ_v t_v / Σ_v k_v²",
}
FORMULAS_PYUNICORN = {
    "RR": "RR = ΣR / N²  (the LOI included)",
    "DET": "DET = Σ_{l≥lmin} l·P(l) / (K − the LOI's points),  the LOI not a line",
    "Lmax": "Lmax = the longest diagonal line of any length (the LOI not a line)",
    "Vmax": "Vmax = the longest vertical line of any length",
    "T2": "T2 = the mean length of the white vertical lines (runs of 0 in a column)",
    "RTE": "RTE = −Σ_w p(w)·ln p(w) over the white vertical line lengths w",
    "Clust": "Clust = (1/N) Σ_v t_v / (k_v (k_v − 1)),  0 where k_v < 2",
    "Trans": "Trans = Σ_v t_v / Σ_v k_v (k_v − 1)",
}


#: The parts of the computation (docs/rqa.md §6) and the measures that need each.
PARTS = {
    "diagonal": ("DET", "L", "Lmax", "ENTR"),
    "vertical": ("LAM", "TT", "Vmax", "T1", "T2", "RTE"),
    "white": ("RTE",),                 # and T2 under "pyunicorn" (its mean white line)
    "network": ("Clust", "Trans"),
}


def check_measures(measures) -> tuple:
    """The names asked for, in :data:`MEASURES` order (None: all 13). A str is one name."""
    if measures is None:
        return MEASURES
    names = (measures,) if isinstance(measures, str) else measures
    try:
        names = list(names)
    except TypeError:
        names = None
    bad = None if names is None else [k for k in names if k not in MEASURES]
    if not names or bad:
        what = ("is empty" if names == [] else "is not a list of measure names" if names is None
                else f"has unknown name{'s' if len(bad) > 1 else ''} "
                     f"{', '.join(map(repr, bad))}")
        raise ValueError(f"measures = {measures!r} {what}; allowed names: "
                         f"{', '.join(MEASURES)} (or None for all 13)")
    return tuple(k for k in MEASURES if k in names)


def parts_needed(measures: tuple, conv) -> set:
    """The parts of :data:`PARTS` that the measures need under a convention."""
    parts = {p for p, names in PARTS.items() if any(k in names for k in measures)}
    if "T2" in measures and conv.t2 != "restart_times":
        parts |= {"vertical", "white"}
    return parts
