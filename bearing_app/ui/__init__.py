"""The Panel user interface — with :mod:`bearing_app.figures`, the only part of bearing_app
that imports a plotting library.

``BearingApp`` is a ``pn.viewable.Viewer``: serve it with ``bearing-app serve`` (``panel serve``
underneath) or display it in Jupyter. ``AppState`` is its state (param only), usable alone.

* :mod:`.state` — the controls and results (param, no panel);
* :mod:`.captions` — every text of the page as a pure function of plain values (no panel);
* :mod:`.figures`, :mod:`.rp_figure`, :mod:`.sweep_view` — Bokeh figures built once and
  updated in place (their shared defaults in :mod:`._bokeh`);
* one ``Viewer`` per concern: :mod:`.controls` (the sidebar), :mod:`.point_views` (trace,
  recurrence plot and tabs, RQA table), :mod:`.focus_view` (one sweep figure beside the trace),
  :mod:`.sweep_view` (the sweep section), :mod:`.maps_view` (regime map and bifurcation
  diagram; its state, param only, in :mod:`.maps_state`), :mod:`.downloads`,
  :mod:`.diagnose_view` (diagnose a measured signal, its state in :mod:`.diagnose_state`,
  param only); :mod:`.app` composes them into the template;
* :mod:`.inputs` — every value a user types or links, checked before the state gets it
  (param only); :mod:`.input_widgets` — the widgets and the URL that pass through it;
* :mod:`.notebook` — the app in Jupyter without a CDN;
* :mod:`._page` — message batching and the page workarounds (private).
"""


def __getattr__(name):
    if name == "BearingApp":
        from .app import BearingApp
        return BearingApp
    if name == "AppState":
        from .state import AppState
        return AppState
    raise AttributeError(name)


__all__ = ["BearingApp", "AppState"]
