"""The download buttons: the point's trace and RQA, the sweep's table and document.

The files are those of the command line (:mod:`bearing_app.study.exports`, ``bearing-app
simulate`` / ``rqa`` / ``sweep``); the app adds its settings (every control, as the URL holds
them) to the trace's comments and to the RQA document's ``source``.
"""

from __future__ import annotations

import io
import math

import panel as pn
import param

from .._io import json_text
from .._version import __version__
from ..recurrence.measures import MEASURES
from ..study.exports import rqa_document, rqa_json, trace_csv
from ._page import NOTE, text
from .state import AppState

__all__ = ["Downloads"]

#: What the app's RQA is computed from (as ``bearing-app rqa`` of a simulated point says).
SIGNAL = "ax (vertical acceleration X″, dimensionless)"


class Downloads(pn.viewable.Viewer):
    """Four download buttons and a note on the plots' PNG export and the URL."""

    state = param.ClassSelector(class_=AppState, doc="The state whose results are exported")

    def __init__(self, state: AppState, **params):
        super().__init__(state=state, **params)
        kw = {"color": "light"}
        self._layout = pn.Row(
            pn.widgets.FileDownload(callback=self.trace_csv, filename="bearing_trace.csv",
                                    label="Trace (CSV)", **kw),
            pn.widgets.FileDownload(callback=self.rqa_json, filename="bearing_rqa.json",
                                    label="RQA (JSON)", **kw),
            pn.widgets.FileDownload(callback=self.sweep_csv, filename="bearing_sweep.csv",
                                    label="Sweep (CSV)", **kw),
            pn.widgets.FileDownload(callback=self.sweep_json, filename="bearing_sweep.json",
                                    label="Sweep (JSON)", **kw),
            text("Plots: PNG via each plot's save tool. The page URL holds every setting: "
                 "copy it to share this view.", height=40, styles=NOTE, min_width=260))

    def __panel__(self):
        return self._layout

    def trace_csv(self) -> io.StringIO:
        """The trace (:func:`~bearing_app.study.exports.trace_csv`); comments: the app's
        settings as JSON, then the model parameters and the simulation settings."""
        s = self.state
        tr = s.trajectory
        comments = [f"bearing_app {__version__} app trace; settings: "
                    f"{json_text(s.settings_dict(), indent=None)}"]
        if tr is None:
            return io.StringIO("".join(f"# {c}\n" for c in comments))
        return io.StringIO(trace_csv(tr, [*comments, tr.params, tr.config], s.bearing))

    def rqa_json(self) -> io.StringIO:
        """The point's RQA (:func:`~bearing_app.study.exports.rqa_document`, command "app");
        ``source`` holds the app's settings and its error message (null when none); without a
        result the measures and ε are null."""
        s = self.state
        point, rp, tr = s.point, s.rp, s.trajectory
        settings = point.settings if point is not None else s.rqa_settings()
        zscore = settings.rules.zscore if settings.normalize is None else settings.normalize
        source = {"kind": "simulation", "signal": SIGNAL, "app_settings": s.settings_dict(),
                  "error": s.error or None}
        if tr is not None:
            source.update(params=tr.params.to_dict(), sim=tr.config.to_dict(),
                          n_samples=tr.config.n_samples)
        measures = point if point is not None else {k: math.nan for k in MEASURES}
        doc = rqa_document("app", source, settings, zscore, s.n_rp if rp is None else rp.n,
                           math.nan if rp is None else float(rp.eps), measures)
        return io.StringIO(rqa_json(doc))

    def sweep_csv(self) -> io.StringIO:
        res = self.state.sweep_result
        return io.StringIO(res.to_csv() if res is not None else "# no sweep yet\n")

    def sweep_json(self) -> io.StringIO:
        res = self.state.sweep_result
        return io.StringIO(res.to_json() if res is not None else "{}")
