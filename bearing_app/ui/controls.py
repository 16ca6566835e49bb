"""The sidebar: every control of :class:`~bearing_app.ui.state.AppState`, with its notes.

Choices are built ``from_param`` (a browser cannot send a value outside them); every number and
text goes through :mod:`.input_widgets`, so what the state refuses is said in the box at the top
of the sidebar (``state.input_error``) instead of being dropped. Ranges and choices are the
state's, which reads them from the core: a slider spans the useful range and the number input
beside it the whole range. The advanced controls sit in three collapsed cards, each built
when it is first opened.
"""

from __future__ import annotations

import html

import panel as pn
import param
from bokeh.models import Div

from ..dynamics.units import rpm_to_omega, sampling_rate_hz, scales
from ..study.classes import classes_containing
from . import captions as cap
from ._page import Page, alert, heading, text
from .input_widgets import number, slider_with_input, text_input
from .state import AppState

__all__ = ["Controls"]

W = pn.widgets


class Controls(pn.viewable.Viewer):
    """Clearance and damping, recurrence analysis, presets and the advanced cards."""

    state = param.ClassSelector(class_=AppState, doc="The state the widgets drive")

    def __init__(self, state: AppState, page: Page, after_ric=(), plain=None, **params):
        super().__init__(state=state, **params)
        self._page, self._after_ric = page, list(after_ric)   # e.g. the clearance player
        self._plain = () if plain is None else (plain,)   # a Boolean: notes in plain words
        self.advanced_sections: list[pn.Column] = []   # the cards' contents, empty until opened
        self.advanced_cards: list[pn.Card] = []
        #: The sidebar's items, each laid out on its own (the template's sidebar list).
        self.items: list = []
        self._layout = self._build()

    def __panel__(self):
        return self._layout

    def _build(self):
        s, page = self.state, self._page
        x0, sc = s.bearing.x0_um, scales(s.bearing)
        grid = (min(s.grid_um), max(s.grid_um))
        ric_note = page.note(lambda r, p=False: cap.ric_note(r, x0, classes_containing(r), grid,
                                                             plain=p), s.param.ric_um, *self._plain)
        damping = W.RadioButtonGroup.from_param(s.param.damping, color="primary",
                                                variant="outline")
        table = text_input(s, "table",
                           visible=pn.bind(lambda v: v == "table", s.param.variable_law))
        c_note = page.note(lambda c: cap.constant_note(c, sc.c0), s.param.c_constant)
        law_note = page.note(self._law_note, s.param.damping, s.param.variable_law,
                             s.param.ric_um, s.param.c_constant, s.param.table)
        tau_note = page.note(lambda t, dt, p=False: cap.delay_note(t, dt, sc.omega0, plain=p),
                             s.param.tau, s.param.dt, *self._plain)
        presets = pn.Row(
            W.Button(label="Default point", on_click=lambda e: s.apply_preset("default")),
            W.Button(label="Paper settings", on_click=lambda e: s.apply_preset("paper"),
                     description="Δτ = 0.01, τ = 5, m = 5, RR = 5 %, N = 1500"))
        # A warning that must show even while its section is closed: outside the cards.
        self.speed_warning = page.watch_text(
            alert("warning"), lambda v: cap.speed_warning(v, s.bearing.limiting_speed_rpm),
            s.param.speed_rpm)
        # what an input refused, at the top of the sidebar and kept in view while it scrolls
        self.input_box = page.watch_text(alert("danger"), _lines, s.param.input_error)
        # sticky as an item of the sidebar of its own (the box inside it would stick only
        # within the item)
        sticky = pn.Column(self.input_box, sizing_mode="stretch_width", margin=0,
                           styles={"position": "sticky", "top": "0", "z-index": "10"})
        # The notes that change with every RIC move are sidebar items of their own: BokehJS
        # lays out again the whole item a changed text sits in, and the item with all the
        # widgets cost ~20 ms per note per move against ~1 ms for a note alone.
        col = dict(sizing_mode="stretch_width")
        self.items = [
            sticky,
            pn.Column(heading("Clearance and damping"), self._pair("ric_um"), **col),
            ric_note, *self._after_ric,
            pn.Column(damping, W.Select.from_param(s.param.variable_law), table,
                      number(s, "c_constant"), c_note, **col),
            law_note,
            pn.Column(heading("Recurrence analysis", margin=(10, 10, 0, 10)),
                      self._pair("tau"), tau_note, self._pair("m"),
                      self._pair("rr", format="0.000"), presets,
                      heading("Advanced", margin=(10, 10, 0, 10)), self.speed_warning,
                      self._advanced(), **col)]
        return pn.Column(*self.items, **col)

    def _pair(self, name: str, **kw):
        """A slider and its number box; the box follows a slider move in the update's second
        message, not in a message of its own."""
        return slider_with_input(self.state, name, defer=self._page.later, **kw)

    def _law_note(self, *_):
        s = self.state
        try:
            law = s.point_law()
            c = law.c(s.ric_um)
            return cap.law_note(law.describe(), c, c * scales(s.bearing).c0)
        except ValueError as exc:
            return cap.error_text(str(exc))

    def _advanced(self):
        """The advanced controls in three collapsed cards, each section built when it is first
        opened: closed, they would still be ~30 of the page's ~200 Bokeh models, built on the
        server and laid out in the browser for every new session. Cards with Div headers
        rather than an Accordion: its titles are Panel HTML models, and any of those makes
        Panel ship the 1.8 MB MathJax bundle (see :func:`._page.without_mathjax`)."""
        sections = [("Operating conditions", self._operating_controls),
                    ("Sampling and RQA details", self._sampling_controls),
                    ("Display", self._display_controls)]
        for title, build in sections:
            # the notes under the controls are 350 px wide with their margins: the card and its
            # contents without side margins of their own, so they fit the 370 px sidebar
            holder = pn.Column(sizing_mode="stretch_width", margin=(5, 0))
            label = Div(text=f"▸ {title}", styles={"font-size": "1rem"})
            card = pn.Card(holder, header=pn.pane.Bokeh(label, margin=(2, 5)), collapsed=True,
                           sizing_mode="stretch_width", margin=(3, 2))

            def fill(event, holder=holder, build=build, label=label, title=title):
                text = f"{'▸' if event.new else '▾'} {title}"
                self._page.run(lambda: setattr(label, "text", text))
                if not event.new and not holder.objects:
                    holder.objects = build()

            card.param.watch(fill, "collapsed")
            self.advanced_sections.append(holder)
            self.advanced_cards.append(card)
        return pn.Column(*self.advanced_cards, sizing_mode="stretch_width")

    def _operating_controls(self) -> list:
        s, note = self.state, self._page.note
        b = s.bearing
        sc = scales(b)
        return [
            self._pair("speed_rpm", format="0"),
            note(lambda v: cap.speed_note(v, rpm_to_omega(v, b)), s.param.speed_rpm),
            self._pair("load_n", format="0.0"),
            note(lambda v: cap.load_note(v, sc.f0, b.mass_kg * 9.81), s.param.load_n),
            number(s, "load_y_n"),
            self._pair("ecc_um"),
            note(lambda v: cap.ecc_note(v, b.x0_um), s.param.ecc_um),
            text("<b>Waviness</b> (amplitude µm, order)", height=20),
            # short labels: two full ones ("Inner waviness amplitude [µm]") overprint in a row
            pn.Row(number(s, "a_in_um", label="inner amplitude"),
                   number(s, "n_in", label="inner order")),
            pn.Row(number(s, "a_out_um", label="outer amplitude"),
                   number(s, "n_out", label="outer order")),
        ]

    def _sampling_controls(self) -> list:
        s, note = self.state, self._page.note
        sc = scales(s.bearing)
        return [
            number(s, "dt"),
            note(lambda d, n: cap.sampling_note(sampling_rate_hz(d, s.bearing), n, d, sc.omega0),
                 s.param.dt, s.param.n_rp),
            number(s, "n_rp", step=100),
            number(s, "t_transient", step=100),
            note(lambda t: cap.transient_note(t, sc.omega0), s.param.t_transient),
            W.Select.from_param(s.param.metric),
            number(s, "theiler"),
            W.Select.from_param(s.param.convention),
        ]

    def _display_controls(self) -> list:
        s = self.state
        return [W.RadioButtonGroup.from_param(s.param.units, variant="outline"),
                W.Checkbox.from_param(s.param.show_y)]


def _lines(message: str) -> str:
    """``state.input_error`` as the box's HTML: escaped (it quotes what a link carried), one
    line per refused value."""
    return "<br>".join(html.escape(line) for line in message.splitlines())
