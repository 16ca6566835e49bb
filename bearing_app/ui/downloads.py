"""The download buttons: the point's trace and RQA, the sweep's table and document."""

from __future__ import annotations

import io
import json
import math

import panel as pn
import param

from .._version import __version__
from ..recurrence.measures import MEASURES
from ._page import NOTE, text
from .state import AppState

__all__ = ["Downloads"]



def _json_float(v: float):
    return v if math.isfinite(v) else None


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
        import pandas as pd  # only here: importing it costs the server's start 0.2 s

        tr = self.state.trajectory
        buf = io.StringIO()
        buf.write(f"# bearing_app {__version__} trace; settings: "
                  f"{json.dumps(self.state.settings_dict())}\n")
        if tr is not None:
            pd.DataFrame(tr.table()).to_csv(buf, index=False, float_format="%.10g")
        buf.seek(0)
        return buf

    def rqa_json(self) -> io.StringIO:
        p, rp = self.state.point, self.state.rp
        data = {"version": __version__, "settings": self.state.settings_dict(),
                "rqa": None if p is None else {k: _json_float(float(p[k])) for k in MEASURES},
                "eps": None if rp is None else _json_float(float(rp.eps)),
                "error": self.state.error or None}
        return io.StringIO(json.dumps(data, indent=1))

    def sweep_csv(self) -> io.StringIO:
        res = self.state.sweep_result
        return io.StringIO(res.to_csv() if res is not None else "# no sweep yet\n")

    def sweep_json(self) -> io.StringIO:
        res = self.state.sweep_result
        return io.StringIO(res.to_json() if res is not None else "{}")
