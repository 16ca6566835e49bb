"""Benchmark: moving the current point's marker on the app's regime map — the Maps section's
Bokeh figure updated in place against HoloViews, server side (no browser).

The map: 25 RIC × 17 speeds, stepped damping, computed once (short runs, not timed).

(a) bokeh in place: the app's ``MapFigures.set_marker`` (bearing_app.ui.maps_view): the marker's
    one-row source gets new data and the bifurcation diagram's line a new location;
(b) HoloViews, the whole overlay streamed: ``figures.hv.regime_map(result, "DET", mark=...)`` as
    a DynamicMap on a stream of the mark, rendered once; an update is ``stream.event(...)``;
(c) HoloViews, only the marker streamed: the static map overlaid with a DynamicMap of the
    marker alone (the cheapest way to move a point in HoloViews).

Medians (best) over ``--updates`` moves; the ratio to (a) is printed.

    .venv/bin/python benchmarks/maps_marker.py [--updates 50]
"""

from __future__ import annotations

import argparse
import statistics
import time

import holoviews as hv
import numpy as np
from bokeh.document import Document

import bearing_app as ba
from bearing_app.figures import hv as bhv
from bearing_app.ui.maps_view import MapFigures

SIM = ba.SimConfig(t_transient=50.0, n_samples=400)
RQA = ba.RQASettings(m=3, tau=2)


def _time(move, n):
    times = []
    for k in range(n):
        ric, rpm = 5.0 + 40.0 * (k % 2), 3000.0 + 5000.0 * (k % 2)
        t0 = time.perf_counter()
        move(ric, rpm)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=50)
    n = ap.parse_args().updates
    hv.extension("bokeh", logo=False)
    result = ba.regime_map(np.linspace(1.0, 50.0, 25), speed_rpm=np.linspace(2000, 10000, 17),
                           laws=("stepped",), sim=SIM, rqa=RQA, cache=None, n_revolutions=8)

    figs = MapFigures(8500.0)
    figs.show_map(result, "DET", stale=False)
    doc = Document()                 # in a document, as served: each change is an event
    doc.add_root(figs.map)
    doc.add_root(figs.bifurcation)
    bokeh_t = _time(figs.set_marker, n)

    mark = hv.streams.Stream.define("Mark", ric=15.0, y=8000.0)()
    whole = hv.DynamicMap(lambda ric, y: bhv.regime_map(result, "DET", mark=(ric, y)),
                          streams=[mark])
    plot_b = hv.renderer("bokeh").get_plot(whole)
    whole_t = _time(lambda r, s: mark.event(ric=r, y=s), n)

    mark_c = hv.streams.Stream.define("MarkC", ric=15.0, y=8000.0)()
    dims = ["ric_um", "speed_rpm"]
    point = hv.DynamicMap(lambda ric, y: hv.Points([(ric, y)], dims).opts(color="red", size=9),
                          streams=[mark_c])
    plot_c = hv.renderer("bokeh").get_plot(bhv.regime_map(result, "DET") * point)
    point_t = _time(lambda r, s: mark_c.event(ric=r, y=s), n)
    assert plot_b.state is not None and plot_c.state is not None

    print(f"regime-map marker move, 25 × 17 map, median (best) of {n}:")
    for name, (med, best) in (("(a) bokeh in place (app)", bokeh_t),
                              ("(b) holoviews overlay streamed", whole_t),
                              ("(c) holoviews marker streamed", point_t)):
        print(f"  {name:34s} {med * 1e3:8.2f} ms ({best * 1e3:.2f})   "
              f"{med / bokeh_t[0]:7.1f}× (a)")


if __name__ == "__main__":
    main()
