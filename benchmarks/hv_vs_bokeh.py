"""Benchmark: updating the sweep grid (13 measures × 2 laws over RIC) for a new sweep result —
the app's Bokeh figures updated in place against HoloViews, server side (no browser).

(a) bokeh in place: the app's ``SweepGrid.update(result)`` (bearing_app.ui.sweep_view), which
    sets ``source.data`` of the 13 figures it built once;
(b) HoloViews rebuilt: a new ``hv.Layout`` of ``figures.hv.sweep_curves`` for every measure,
    rendered to Bokeh models (what a HoloViews pane does when it is given a new object);
(c) HoloViews streamed: the same layout as a DynamicMap per measure driven by one
    ``hv.streams.Stream``, rendered once; an update is ``stream.event(...)``, after which
    HoloViews recomputes the elements and patches the existing Bokeh data sources.

Two sweep results (1–50 µm, computed once, not timed) alternate, so every update changes the
data. Medians over ``--updates`` updates; the ratio to (a) is printed.

    .venv/bin/python benchmarks/hv_vs_bokeh.py [--updates 20]
"""

from __future__ import annotations

import argparse
import statistics
import time

import holoviews as hv

import bearing_app as ba
from bearing_app.figures import hv as bhv
from bearing_app.recurrence.measures import MEASURES
from bearing_app.ui.sweep_view import SweepGrid

SIM = ba.SimConfig(t_transient=200.0, n_samples=600)
RQA = ba.RQASettings(m=3, tau=2)


def _results():
    grid = [float(r) for r in range(1, 51)]
    a = ba.sweep(grid, ("constant", "stepped"), sim=SIM, rqa=RQA, cache=None)
    b = ba.sweep(grid, ("constant", "stepped"), sim=SIM.replace(t_transient=300.0), rqa=RQA,
                 cache=None)
    return a, b


def _layout(result):
    return hv.Layout([bhv.sweep_curves(result, m) for m in MEASURES]).cols(4)


def _time(update, results, n):
    times = []
    for k in range(n):
        t0 = time.perf_counter()
        update(results[k % 2])
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--updates", type=int, default=20)
    n = ap.parse_args().updates
    hv.extension("bokeh", logo=False)
    results = _results()

    grid = SweepGrid(MEASURES, ("constant", "stepped"), result=results[0])
    bokeh_t = _time(grid.update, results, n)

    hv_rebuild_t = _time(lambda r: hv.render(_layout(r), backend="bokeh"), results, n)

    current = hv.streams.Stream.define("Result", which=0)()
    dmaps = [hv.DynamicMap(lambda which, m=m: bhv.sweep_curves(results[which], m),
                           streams=[current]) for m in MEASURES]
    plot = hv.renderer("bokeh").get_plot(hv.Layout(dmaps).cols(4))
    streamed_t = _time(lambda r: current.event(which=results.index(r)), results, n)
    assert plot.state is not None

    print(f"sweep grid update, {len(MEASURES)} measures × 2 laws × 50 RIC, median (best) of {n}:")
    for name, (med, best) in (("(a) bokeh in place (app)", bokeh_t),
                              ("(b) holoviews rebuilt + rendered", hv_rebuild_t),
                              ("(c) holoviews DynamicMap stream", streamed_t)):
        print(f"  {name:36s} {med * 1e3:8.1f} ms ({best * 1e3:.1f})   "
              f"{med / bokeh_t[0]:6.1f}× (a)")


if __name__ == "__main__":
    main()
