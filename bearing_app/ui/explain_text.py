"""The texts of "what does this measure count?" and of the linked selection, as pure functions
of plain values (no panel, no bokeh; tests/test_explain.py).

A measure's name, its one-line meaning and its formula come from the core
(:data:`~bearing_app.recurrence.measures.NAMES` through :data:`.captions.MEASURE_INFO`,
:data:`~bearing_app.recurrence.measures.DESCRIPTIONS`,
:data:`~bearing_app.recurrence.names.FORMULAS`); this module adds what the highlight in the
recurrence plot shows and the numbers counted from it.
"""

from __future__ import annotations

from ..recurrence.measures import DESCRIPTIONS
from ..recurrence.names import FORMULAS, FORMULAS_PYUNICORN
from .captions import MEASURE_INFO, fmt

__all__ = ["LINE_COLOR", "MARK_COLOR", "ALT_COLOR", "OPEN_COLOR", "COLS_COLOR", "ROWS_COLOR",
           "explain_html", "drawn_note", "selection_text",
           "HOW_TO_SELECT"]

#: The colours of the structures, of the emphasised ones (the longest line; closed triangles),
#: of every other interval of a column, and of the open triples
LINE_COLOR, MARK_COLOR, ALT_COLOR, OPEN_COLOR = "#ff7f0e", "#d62728", "#8c3b00", "#7f7f7f"
#: The colours of the selection's columns i and rows j (bands in the plot, spans in the trace)
COLS_COLOR, ROWS_COLOR = "#2ca02c", "#9467bd"

HOW_TO_SELECT = ("<b>Linked selection.</b> With the box-select tool of the recurrence plot "
                 "(its toolbar), drag a box: its columns i and rows j are marked as two time "
                 "spans in the acceleration trace. With the trace's select tool, drag over an "
                 "interval: its vectors are marked as a column band and a row band in the "
                 "plot. The reset tool of either figure, or the button below, clears it.")


def _n(k: int) -> str:
    return f"{k:,}".replace(",", " ")


def _what(measure: str, f: dict, value: float | None) -> str:
    """What the highlight shows and the measure counted from it."""
    v = fmt(value)
    kind, K = f["kind"], f["K"]
    orange = f"<span style='color:{LINE_COLOR}'>■</span>"
    red = f"<span style='color:{MARK_COLOR}'>■</span>"
    grey = f"<span style='color:{OPEN_COLOR}'>■</span>"
    brown = f"<span style='color:{ALT_COLOR}'>■</span>"
    if kind == "points":
        return (f"RR counts every recurrent point: the K = {_n(K)} dark cells of the plot "
                f"itself (nothing is drawn over them). RR = {v}.")
    if kind in ("diagonal", "vertical"):
        what, lo = (("diagonal", f"lmin = {f['lmin']}") if kind == "diagonal"
                    else ("vertical", f"vmin = {f['vmin']}"))
        text = (f"{orange} the {_n(f['count'])} {what} lines of at least {lo} points"
                + (" (both triangles: each line and its mirror image)" if kind == "diagonal"
                   else "") + f"; they hold {_n(f['total'])} of the K = {_n(K)} recurrent "
                "points. ")
        if measure in ("DET", "LAM"):
            text += f"{measure} = {_n(f['total'])} / {_n(K)} = {v}."
        elif measure in ("L", "TT"):
            text += f"{measure} = {_n(f['total'])} / {_n(f['count'])} = {v}."
        elif measure in ("Lmax", "Vmax"):
            text += (f"{red} the longest: {measure} = {v} "
                     f"({_n(f.get('n_longest', 0))} line{'s' if f.get('n_longest') != 1 else ''}).")
        else:
            text += f"ENTR = {v}: the spread of their lengths."
        return text
    if kind == "gaps":
        return (f"{orange}{brown} the {_n(f['drawable'])} white gaps between successive recurrent "
                f"points of a column. T1 averages them with the {_n(f['steps'])} steps of one "
                f"between neighbouring points of a vertical line: T1 = {_n(f['gap_sum'])} / "
                f"{_n(f['gap_count'])} = {v}.")
    if kind == "restarts":
        return (f"{orange}{brown} the {_n(f['count'])} intervals from the start of one run of "
                "recurrences in a column to the start of the next (a white gap plus the run "
                f"before it): T2 = {_n(f['total'])} / {_n(f['count'])} = {v}.")
    if kind == "rpde":
        return (f"{orange}{brown} the {_n(f['count'])} white gaps between two recurrences of a "
                "column (the main diagonal counted as recurrent), each a return time t = gap + 1; "
                f"RTE is the entropy of their lengths over ln T_max = ln {f['t_max']}: "
                f"RTE = {v}.")
    if kind == "white":
        return (f"{orange}{brown} the {_n(f['count'])} white vertical lines (runs of "
                f"non-recurrence in a column, {_n(f['total'])} cells). {measure} = {v}.")
    share = f["closed"] / f["count"] if f["count"] else float("nan")
    se = (share * (1 - share) / f["count"]) ** 0.5 if f["count"] else float("nan")
    return (f"{f['count']} triples drawn at random: a state v (row) and two of its "
            f"neighbours u, w (columns), joined through their three recurrences. {red} closed: "
            f"u and w recur too; {grey} open. "
            f"{f['closed']} of {f['count']} closed ({share:.0%} ± {2 * se:.0%}, 2 s.e.), an "
            "estimate of the mean local clustering; "
            + (f"Clust = {v}." if measure == "Clust" else
               f"Trans = {v} weighs each state by its k_v², so the sample does not estimate it."))


def explain_html(measure: str, facts: dict | None, value: float | None,
                 convention: str = "crp") -> str:
    """The explanation of ``measure`` ("none": a prompt): its name and meaning, its formula,
    what the highlight shows with the numbers counted from it."""
    if measure == "none" or facts is None:
        return ("Choose a measure to see in the recurrence plot the structures it is "
                "computed from, with its formula and what it means.")
    formula = (FORMULAS_PYUNICORN.get(measure, FORMULAS[measure]) if convention == "pyunicorn"
               else FORMULAS[measure])
    return (f"<b>{measure} — {MEASURE_INFO[measure]}.</b> {DESCRIPTIONS[measure]}"
            f"<div style='font-family:monospace;margin:6px 0'>{formula}</div>"
            f"<div class='explain-counts'>{_what(measure, facts, value)}</div>")


def drawn_note(shown: int, available: int, window, how: str = "") -> str:
    """Which of the structures are drawn ("" when all of them are; ``how`` they were chosen)."""
    where = " in this window" if window is not None else ""
    if shown == available:
        return ""
    return (f"showing {_n(shown)} of {_n(available)}{where} ({how or 'a subset'}); "
            "zoom in to see every one of a window")


def selection_text(selection, spans, unit: str, tail: float) -> str:
    """The selection in vectors and in the trace's time (``unit``: "ms" or "τ"); ``tail``:
    how far a vector reaches beyond its first sample, (m − 1)τ samples, in that unit."""
    if selection is None:
        return "No selection."
    i0, i1, j0, j1 = selection
    (a0, a1), (b0, b1) = spans
    return (f"<span style='color:{COLS_COLOR}'>■</span> Columns i {i0}–{i1 - 1}: "
            f"t {a0:.4g}–{a1:.4g} {unit}; <span style='color:{ROWS_COLOR}'>■</span> "
            f"rows j {j0}–{j1 - 1}: "
            f"t {b0:.4g}–{b1:.4g} {unit} (a vector is placed at its first sample and spans "
            f"{tail:.3g} {unit} more).")
