"""The teaching section: the clearance player, the lessons, compare mode and projector mode
(:mod:`.teach_state` holds their settings, :mod:`.player` plays, :mod:`.compare_view` compares,
:mod:`.projector` restyles).

:class:`TeachView` gives the app two pieces: :attr:`~TeachView.sidebar` (lessons and the mode switches, above
the app's controls), :attr:`~TeachView.player_row` (under the RIC slider) and :attr:`~TeachView.main` (the lesson's text and the A/B section, above the
current point). Nothing here runs on a slider move unless a teaching feature is on.

Frames are paced by the page: once playing, the recurrence plot's data source tells the server,
two animation frames after each new image (painted), which frame it was, through a hidden Div
(:meth:`_pace_by_page`); the player waits for that before its next frame.
"""

from __future__ import annotations

import html

import panel as pn
from bokeh.models import CustomJS, Div, Plot

from ..dynamics.params import ModelParams, SimConfig, field_specs
from ._page import Page, alert, heading
from .compare_view import CompareView
from .input_widgets import number
from .lessons import LESSONS, apply_lesson
from .player import Player
from .projector import Projector
from .teach_state import TeachState

__all__ = ["TeachView"]

W = pn.widgets

_LESSON_BOX = {"color": "#0c4a6e", "background-color": "#e0f2fe", "border": "1px solid #7dd3fc",
               "border-radius": "6px", "padding": "8px 12px", "font-size": "15px"}

#: Controls relabelled in projector mode: the FieldSpec's plain words replace the symbols.
_PLAIN_CONTROLS = {"c_constant": "Constant " + field_specs(ModelParams)["c"].plain,
                   "dt": field_specs(SimConfig)["dt"].plain.capitalize(),
                   "t_transient": field_specs(SimConfig)["t_transient"].plain.capitalize()}


class TeachView:
    """Player, lessons, compare and projector for one page of the app."""

    def __init__(self, app_view, teach: TeachState | None = None):
        self.app_view = app_view
        self.app = app = app_view.state
        self.page: Page = app_view.page
        self.teach = teach = teach or TeachState()
        self.player = Player(app, teach)
        self.projector = Projector()
        self.compare = CompareView(app, teach, self.page)
        self._paced = False
        self._following = False
        self.ack = Div(text="", visible=False, name="play-ack")
        self.ack.on_change("text", self._on_ack)
        self.sidebar = self._controls()
        self.lesson_box = self.page.watch_text(_lesson_alert(), _lesson_html, teach.param.lesson)
        # min-width 0: Panel would pass compare mode's summed minimum width up (.compare_view)
        self.main = pn.Column(self.lesson_box, self.compare, sizing_mode="stretch_width",
                              styles={"min-width": "0"})
        teach.param.watch(self._on_playing, "playing")
        teach.param.watch(self._on_projector, "projector")
        if teach.projector:
            self._on_projector()

    def _controls(self):
        """The lessons and the two mode switches (top of the sidebar) and the player's row
        (under the RIC slider, :attr:`player_row`)."""
        t, page = self.teach, self.page
        self.player_row = self._player_row()
        titles = {"": "—"} | {n: lesson.title for n, lesson in LESSONS.items()}
        self.lesson_select = select = W.Select(options={v: k for k, v in titles.items()},
                                               value=t.lesson, width=240, margin=(5, 5, 5, 10))
        select._param_name = "lesson"       # the control it drives, as from_param marks its own
        nxt = W.Button(label="Next ▸", width=75, margin=(5, 5),
                       on_click=lambda e: self.choose(_next_lesson(t.lesson)))
        choosing = []

        def chosen(event):           # the user picked one: the app takes the lesson's state
            if not choosing:
                self.choose(event.new)

        def shown(event):            # the state names another (a link, Next): just show it
            choosing.append(1)
            try:
                select.value = event.new
            finally:
                choosing.pop()

        select.param.watch(chosen, "value")
        t.param.watch(shown, "lesson")
        self.input_box = page.watch_text(
            alert("danger"), lambda e: "<br>".join(map(html.escape, e.splitlines())),
            t.param.input_error)          # escaped: it quotes what a link carried
        return pn.Column(
            self.input_box, heading("Lessons"), pn.Row(select, nxt),
            pn.Row(W.Checkbox.from_param(t.param.compare, label="Compare A/B", width=150),
                   W.Checkbox.from_param(t.param.projector, label="Projector mode")),
            sizing_mode="stretch_width")

    def _player_row(self):
        """Play/pause, the step of the axis played (µm or rpm), the frame rate, loop, and
        under them the axis: RIC or speed."""
        t = self.teach
        play = W.Toggle.from_param(t.param.playing, label=_play_label(t), color="primary",
                                   width=105, margin=(22, 5, 5, 10))
        steps = {"ric": number(t, "play_step_um", label="step [µm]", width=80, margin=(5, 3)),
                 "speed": number(t, "play_step_rpm", label="step [rpm]", width=80,
                                 margin=(5, 3), visible=t.play_axis == "speed")}
        steps["ric"].visible = t.play_axis == "ric"
        axis = W.RadioButtonGroup.from_param(t.param.play_axis, options={"over RIC": "ric",
                                             "over speed": "speed"}, variant="outline",
                                             width=200, margin=(0, 10, 5, 10))
        axis._param_name = "play_axis"      # the control it drives

        def follow(*events):
            play.label = _play_label(t)
            for name, box in steps.items():
                box.visible = t.play_axis == name
        t.param.watch(follow, ["playing", "play_axis"])
        return pn.Column(
            pn.Row(play, *steps.values(),
                   number(t, "play_fps", label="frames/s", width=80, margin=(5, 3)),
                   W.Checkbox.from_param(t.param.play_loop, label="loop", margin=(30, 3, 5, 3),
                                         width=50),
                   self.page.pane(self.ack, margin=0), sizing_mode="stretch_width"),
            axis, sizing_mode="stretch_width")

    def choose(self, name: str) -> None:
        """Show lesson ``name`` ("" none): the app and the teaching controls take its state."""
        apply_lesson(self.app, self.teach, name)

    # --- play -----------------------------------------------------------------------------------
    def _on_playing(self, event) -> None:
        if event.new and self.page.served and not self._paced:
            self._pace_by_page()

    def _pace_by_page(self) -> None:
        """Once: each published point carries the player's frame number (:attr:`ack`'s tags,
        in the same message as the image); two animation frames after the recurrence plot's
        new image, the page sends that number back (:attr:`ack`'s text)."""
        self._paced = True
        code = ("requestAnimationFrame(() => requestAnimationFrame(() => "
                "{ ack.text = `${ack.tags[0]}:${performance.now()}`; }));")
        self.page.run(lambda: self.app_view.recurrence.figure.source.js_on_change(
            "data", CustomJS(args={"ack": self.ack}, code=code)))
        self.app.param.watch(self._tag_frame, "rp")
        self.player.wait_for_paint = True

    def _tag_frame(self, event) -> None:
        if self.teach.playing:
            self.ack.tags = [self.player.frames]

    def _on_ack(self, attr, old, new) -> None:
        try:
            self.player.painted(int(new.split(":")[0]))
        except (ValueError, IndexError):
            pass

    # --- projector --------------------------------------------------------------------------------
    def plots(self) -> list:
        """Every Bokeh plot of the page, found through its panes (served, the document may
        not hold the page yet when a link's values are read)."""
        template = getattr(self.app_view, "_template", None)
        if template is None:          # the page is being built (a link's values): none yet
            return []
        out = []
        for item in [*template.main, *template.sidebar]:
            for pane in pn.panel(item).select(pn.pane.Bokeh):
                if pane.object is not None:
                    out.extend(pane.object.select({"type": Plot}))
        return out

    def _on_projector(self, *events) -> None:
        on = self.teach.projector
        self.page.run(lambda: self._apply_projector(on))   # a watcher may run off the loop
        if on and not self._following:
            self._following = True
            self._follow_later_builds()

    def _follow_later_builds(self) -> None:
        """Figures and controls built or relabelled after the switch get the style too: the
        sweep's figures (rebuilt on a result, a measure or layout change), the point's tabs,
        compare mode's, the cards built when first opened (the advanced controls, Maps,
        Diagnose), the trace's axis after a change of units. Nothing here follows the RIC."""
        later = lambda *e: self.page.later(self._restyle)     # noqa: E731
        # a section builds in its own watcher of the same event, at once or queued by
        # Page.run (in order): queued the same way, the restyle comes after the build
        soon = lambda *e: self.page.run(self._restyle)        # noqa: E731
        v = self.app_view
        self.app.param.watch(later, ["sweep_result", "focus", "measures", "overlay", "units",
                                     "show_y"])
        self.teach.param.watch(soon, ["compare"])
        v.recurrence.tabs.__panel__().param.watch(soon, "active")
        cards = [*getattr(getattr(v, "controls", None), "advanced_cards", ())]
        cards += [getattr(getattr(v, name, None), "card", None) for name in ("maps", "diagnose")]
        for card in cards:
            if card is not None:          # not filter(None, …): an empty Card is falsy
                card.param.watch(soon, "collapsed")
        if self.page.served:
            pn.state.onload(self._restyle)

    def _apply_projector(self, on: bool) -> None:
        """Every plot and plain-worded control of the page styled for the projector or back
        (on the session's loop)."""
        self.projector.apply(self.plots(), on)
        controls = getattr(self.app_view, "controls", None)
        for w in controls.__panel__().select(W.Widget) if controls is not None else ():
            name = getattr(w, "_param_name", None)
            if name in _PLAIN_CONTROLS:
                label = _PLAIN_CONTROLS[name] if on else self.app.param[name].label
                if w.label != label:
                    w.label = label

    def _restyle(self) -> None:
        if self.teach.projector:
            with self.page.update():
                self._apply_projector(True)

    def close(self) -> None:
        self.player.close()
        self.compare.close()


def _play_label(t: TeachState) -> str:
    return "❚❚ Pause" if t.playing else f"▶ Play {'RIC' if t.play_axis == 'ric' else 'speed'}"


def _next_lesson(name: str) -> str:
    names = list(LESSONS)
    return names[(names.index(name) + 1) % len(names)] if name in names else names[0]


def _lesson_alert():
    return pn.pane.Bokeh(Div(text="", styles=_LESSON_BOX, sizing_mode="stretch_width",
                             visible=False, name="lesson-text"), margin=(5, 10))


def _lesson_html(name: str) -> str:
    if not name:
        return ""
    lesson = LESSONS[name]
    return f"<b>Lesson: {lesson.title}.</b> {lesson.text}"
