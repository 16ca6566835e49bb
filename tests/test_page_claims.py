"""What the page and notebook 05 say is true (every control has a widget, the units toggle
names what it changes, the orbit tab says why the orbit leaves the dashed circle, the notebook
names only marks that are drawn), and the notebook's app loads nothing from a CDN."""

import json
import re
from pathlib import Path

import numpy as np
import panel as pn

from bearing_app.ui import captions as cap
from bearing_app.ui.app import BearingApp
from bearing_app.ui.state import AppState

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "05_app.ipynb"


from app_state_helpers import _private_cache, app  # noqa: F401 (fixtures)
from bearing_app.ui.teach_state import TeachState
from app_state_helpers import two_point_state as small_state


def _controls_with_widgets(app) -> set[str]:
    """The controls some widget of the page (sidebar and main area) drives."""
    t = app.__panel__()
    return {getattr(w, "_param_name", None) for item in [*t.sidebar, *t.main]
            for w in item.select(pn.widgets.Widget)} - {None}


def test_every_control_has_a_widget(app):
    """A control without one would still travel in the URL and the exports, set by nobody."""
    teaching = set(TeachState.control_names()) | {"playing"}    # tests/test_teach.py
    assert _controls_with_widgets(app) - teaching == set(AppState.control_names())
    assert "portrait" not in AppState.control_names()


def test_units_toggle_says_it_is_for_the_trace_and_changes_only_the_trace(app):
    """The other views (phase portrait µm, mm/s; orbit µm; spectrum kHz, m/s²) have no
    dimensionless form."""
    s = app.state
    assert s.param.units.label == "Units of the acceleration trace"
    tabs = app.recurrence.tabs
    figs = [tabs.phase, *(tabs.figure(n) for n in ("orbit", "spectrum", "damping"))]
    before = [{k: np.array(v) for k, v in f.source.data.items()} for f in figs
              if hasattr(f, "source")]
    trace = np.array(app.trace.figure.source.data["ax"])
    s.units = "dimensionless"
    assert not np.allclose(trace, app.trace.figure.source.data["ax"])
    after = [f.source.data for f in figs if hasattr(f, "source")]
    for b, a in zip(before, after):
        assert all(np.array_equal(b[k], a[k]) for k in b)


def test_orbit_tab_says_why_the_orbit_leaves_the_dashed_circle(app):
    tabs = app.recurrence.tabs
    tabs.__panel__().active = 1                              # "Shaft orbit"
    holder = tabs.__panel__().objects[1]
    assert holder.objects[0].object is tabs.orbit_caption
    assert tabs.orbit_caption.text == cap.orbit_text(app.state.trajectory, app.state.bearing)
    assert "Hertz contact deflection" in tabs.orbit_caption.text
    app.state.ric_um = 30.0
    assert "RIC = 30 µm" in tabs.orbit_caption.text


def _notebook_text() -> str:
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown")


def test_notebook_names_only_the_spectrum_marks_that_are_drawn():
    from bearing_app.ui.figures import SpectrumFigure

    text = _notebook_text()
    for mark in ("FTF", "BPFO", "BPFI", "BSF"):
        assert (mark in text) == (mark.lower() in SpectrumFigure.MARKS), mark


# --- the notebook offline -----------------------------------------------------------------------

CDN = ("cdn.bokeh.org", "cdn.holoviz.org", "unpkg.com", "cdn.jsdelivr.net", "cdnjs")


def _fetched(html: str) -> list[str]:
    """Every address a cell's HTML would fetch: script and link tags, stylesheet models."""
    urls = re.findall(r"""(?:src|href)\s*=\s*["'](https?://[^"']+)""", html)
    return urls + re.findall(r'"url"\s*:\s*"(https?://[^"]+)"', html)


def _loader_lists(js: str) -> list[str]:
    """The scripts and stylesheets Panel's loader fetches (its js_urls, css_urls, …)."""
    urls = []
    for name in ("js_urls", "js_modules", "css_urls"):
        blocks = re.findall(name + r"\s*=\s*\[([^\]]*)\]", js)
        assert blocks, name
        for block in blocks:
            urls += re.findall(r"""["']([^"']+)["']""", block)
    return urls


def test_the_notebook_app_loads_nothing_from_a_cdn(monkeypatch):
    """The extension's loader (pn.extension in a notebook) and the app's cell: nothing from
    a CDN, BokehJS inline, so a classroom without internet sees the app."""
    import IPython.display
    from panel.io.notebook import load_notebook

    from bearing_app.ui import notebook

    published = []
    monkeypatch.setattr(IPython.display, "publish_display_data",
                        lambda data=None, *a, **k: published.append(data))
    monkeypatch.setattr(pn.config, "_inline", False)      # Panel's default
    notebook.extension()
    load_notebook(pn.config.inline)          # what pn.extension does in a running kernel
    loader = "\n".join(str(v) for d in published for v in d.values())
    assert "Bokeh" in loader and len(loader) > 1_000_000       # the bundle itself, inline
    app = BearingApp(small_state(), sync_url=False)
    bundle, _ = app._repr_mimebundle_()
    html = bundle["text/html"]
    assert "Bokeh" in html or "bk-" in html
    # the loader's lists (its inline code quotes addresses it never fetches, e.g. MathJax's)
    fetched = _fetched(html) + _loader_lists(loader)
    assert not [u for u in fetched if any(c in u for c in CDN)], fetched
    assert not [c for c in CDN if c in html]
