"""The sweep figures' bands as data: which summary columns feed them and how a result becomes
the columns of a figure's source (numbers only; the glyphs are in :mod:`.sweep_view`).

Each law's columns in a figure's source: ``{law}`` (the line: the window median, or the one
window), ``{law}::lo``/``::hi`` (the windows' 10–90 % quantiles), ``{law}::slo``/``::shi`` (the
surrogates' 5–95 %); a new law renames them with :func:`renamed`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BANDS", "SUR_COLOR", "band_columns", "on_grid", "band_data", "renamed",
           "renamed_label"]

#: Column suffixes of the bands: (summary column, source column suffix) for the windows' 10–90 %
#: and the surrogates' 5–95 % quantiles.
BANDS = {"win": ("_q10", "_q90", "::lo", "::hi"), "sur": ("_surr_q05", "_surr_q95", "::slo",
                                                          "::shi")}
SUR_COLOR = "#7f7f7f"


def band_columns(law: str) -> list[str]:
    return [law + sfx for lo, hi, *sfxs in BANDS.values() for sfx in sfxs]


def on_grid(ric: np.ndarray, curve) -> np.ndarray:
    """Values of a (RIC, values) curve on the grid ``ric``; NaN where it has none."""
    y = np.full(len(ric), np.nan)
    if curve is not None:
        r, v = curve
        y[np.searchsorted(ric, np.asarray(r, dtype=float))] = np.asarray(v, dtype=float)
    return y


def band_data(result, measures) -> dict:
    """``{law: {"win"/"sur": {measure: ((ric, lo), (ric, hi))}}}`` of a result's summary."""
    if result is None or (result.n_windows == 1 and result.n_surrogates == 0):
        return {}
    summ = result.summary()
    laws = np.asarray(summ["law"])
    out: dict = {}
    for law in result.laws:
        sel = laws == law
        ric = np.asarray(summ["ric_um"])[sel]
        for kind, (lo, hi, _, _) in BANDS.items():
            if kind == "win" and result.n_windows == 1 or kind == "sur" and \
                    not result.n_surrogates:
                continue
            out.setdefault(law, {})[kind] = {
                m: ((ric, summ[m + lo][sel]), (ric, summ[m + hi][sel]))
                for m in measures if m + lo in summ}
    return out


def renamed(column: str, rename: dict) -> str:
    law, _, suffix = column.partition("::")
    return f"{rename.get(law, law)}::{suffix}"


def renamed_label(label: str, rename: dict) -> str:
    for old, new in rename.items():
        if label == old or label.startswith(old + " "):
            return new + label[len(old):]
    return label
