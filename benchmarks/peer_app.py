"""The peer of ``benchmarks/app_latency.py``: the smallest app of the same kind.

The same template (BootstrapTemplate), one throttled slider and one line of 1520 points that
the slider recomputes, served by ``panel serve`` on the same machine in the same run. Its times
are what Panel, Bokeh and Chromium cost here before any bearing_app code runs, so the app's
numbers can be read against them.
"""

import numpy as np
import panel as pn
from bokeh.models import ColumnDataSource
from bokeh.plotting import figure

pn.extension(throttled=True)

t = np.arange(1520) * 0.2
source = ColumnDataSource({"t": t, "ax": np.sin(t)})
fig = figure(height=260, sizing_mode="stretch_width", title="peer: one line")
fig.line("t", "ax", source=source)
slider = pn.widgets.FloatSlider(name="RIC [µm]", start=1.0, end=50.0, value=15.0, step=0.5)
slider.param.watch(lambda e: setattr(source, "data", {"t": t, "ax": np.sin(t * e.new / 15.0)}),
                   "value_throttled")
pn.template.BootstrapTemplate(title="peer", sidebar=[slider], main=[pn.pane.Bokeh(fig)],
                              busy_indicator=None).servable()
