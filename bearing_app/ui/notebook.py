"""The app in Jupyter without the internet: every script and stylesheet from this installation.

Served, the page loads everything from the server (``/static``). In a notebook Panel loads
BokehJS and its own bundle from cdn.bokeh.org / cdn.holoviz.org unless ``pn.config.inline`` is
set, and a template is rendered as a page of its own whose stylesheets are links to
cdn.holoviz.org even then: a classroom without a connection would see an empty cell.

* :func:`extension` — ``pn.extension`` with the JavaScript inline;
* :func:`view` — the template's sidebar and main area side by side in a plain layout, which
  Panel renders with the installed stylesheets' text inline (``pn.config.inline``).
"""

from __future__ import annotations

import panel as pn

__all__ = ["extension", "view"]


def extension(*args, **kw) -> None:
    """``pn.extension`` with Panel's and Bokeh's JavaScript inline (from this installation)."""
    pn.extension(*args, inline=True, **kw)


def view(template, sidebar_width: int = 370):
    """The template's sidebar and main area, side by side, for a notebook cell."""
    pn.config.inline = True
    side = pn.Column(*template.sidebar.objects, width=sidebar_width, sizing_mode="fixed")
    main = pn.Column(*template.main.objects, sizing_mode="stretch_width")
    return pn.Row(side, main, sizing_mode="stretch_width")
