"""The names of the 13 measures and the parts of the computation each needs (docs/rqa.md §6).

Numba-free, so the command line can offer and check ``--measures`` without loading a kernel.
"""

from __future__ import annotations

__all__ = ["MEASURES", "PARTS", "check_measures", "parts_needed"]

#: The 13 measures, in crqa's output order.
MEASURES = ("RR", "DET", "L", "Lmax", "ENTR", "LAM", "TT", "Vmax", "T1", "T2", "RTE", "Clust",
            "Trans")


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
