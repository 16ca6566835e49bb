"""Colours and labels of the clearance classes, the damping laws and the measures, as plain data.

The one home for how the app (:mod:`bearing_app.ui`, Bokeh) and the notebook figures
(:mod:`bearing_app.figures`, matplotlib) name and colour things, so that a class or a law looks
the same in both. Hex strings and text only: no plotting library is imported here.

* :data:`CLASS_COLORS` — one colour per clearance class of :mod:`~bearing_app.study.classes`;
* :data:`LAW_COLORS`, :data:`LAW_TITLES` — per damping law (by its name, e.g. ``"stepped"``);
* :data:`MEASURE_LABELS` — axis labels of the RQA measures and signal statistics;
* :data:`PAPER_NINE`, :data:`PAPER_FIGURE_OF` — the nine quantifiers the paper plots, in its
  order, and the figure (5–8) each appears in.
"""

from __future__ import annotations

__all__ = ["CLASS_COLORS", "LAW_COLORS", "LAW_TITLES", "MEASURE_LABELS", "PAPER_NINE",
           "PAPER_FIGURE_OF"]

#: Colour of each clearance class C2, CN, C3, C4 (ColorBrewer Set1 green, blue, orange, red).
CLASS_COLORS = {"C2": "#4daf4a", "CN": "#377eb8", "C3": "#ff7f00", "C4": "#e41a1c"}

#: Colour of each damping law: black, dark magenta, grey, dark olive; grey or of a hue ≥ 40°
#: from every class band's, so a curve never reads as the band beneath it (tab10's blue and
#: green, the former colours, did).
LAW_COLORS = {"constant": "#000000", "stepped": "#8b008b", "linear": "#7f7f7f",
              "table": "#5c7a00"}

#: Panel titles of the damping laws.
LAW_TITLES = {"constant": "constant damping", "stepped": "variable (stepped) damping",
              "linear": "variable (linear) damping", "table": "table damping"}

#: The nine quantifiers the paper plots, in its order, and the figure each appears in.
PAPER_NINE = ("DET", "L", "LAM", "TT", "Vmax", "T2", "RTE", "Clust", "Trans")
PAPER_FIGURE_OF = {"DET": 5, "L": 5, "LAM": 6, "TT": 6, "Vmax": 6, "T2": 7, "RTE": 8,
                   "Clust": 8, "Trans": 8}

#: Axis labels of the RQA measures (docs/rqa.md) and of the signal statistics of a point.
MEASURE_LABELS = {
    "RR": "RR", "DET": "DET", "L": "L", "Lmax": "Lmax", "ENTR": "ENTR", "LAM": "LAM",
    "TT": "TT", "Vmax": "Vmax", "T1": "T1", "T2": "T2 (samples)", "RTE": "RTE (T_rec)",
    "Clust": "Clust", "Trans": "Trans", "rms": "RMS X″", "peak": "peak |X″|",
    "rms_m_s2": "RMS acceleration [m/s²]", "peak_m_s2": "peak acceleration [m/s²]",
    "contact_loss": "fraction of samples\nwith no ball in contact",
}
