"""The Panel side of :mod:`.inputs`: widgets and a URL whose every value passes
:func:`.inputs.apply` on its way to the state.

``Widget.from_param`` would set the parameter straight from the browser: a value param refuses
raises inside Panel's callback (a traceback in the server log), the widget snaps back and the
page says nothing; and Panel's URL sync drops a link's refused values silently (worse, with
``param.update`` half-done and no watcher called). Here:

* :func:`slider`, :func:`number`, :func:`text_input` build a widget from a parameter (label,
  range, step) and link it both ways: widget → :func:`.inputs.apply` (rounded, checked; a refused
  value is put back into the widget, the reason goes to ``state.input_error``), state → widget.
  A number input gets no ``start``/``end``: the browser would clamp a typed value to them
  without a word; the range is checked here and said. A slider spans its ``softbounds`` and
  widens when the value is set beyond them (by its number input or a link), so it never shows
  another value than the state's. :func:`slider_with_input` is a slider with a number input
  beside it for the whole range.
* :class:`UrlSync` keeps the query string and the controls in step: the link's values are
  applied through :func:`.inputs.apply` (each refusal said), the URL is then rewritten from the
  state, so it shows what the page shows; floats are written exactly (``repr``), and only the
  controls that differ from their default or that the link named.
"""

from __future__ import annotations

import contextlib
import threading
import urllib.parse

import panel as pn
import param

from . import inputs
from .state import AppState

__all__ = ["link", "slider", "number", "slider_with_input", "text_input", "UrlSync"]

W = pn.widgets


def link(widget, state: AppState, name: str, *, widen: bool = False, defer=None):
    """``widget.value`` ↔ ``state.<name>``, every widget value through :func:`.inputs.apply`.
    ``widen``: a slider's ``start``/``end`` grow to include a value set beyond them.
    ``defer``: how a new state value reaches the widget, e.g. ``Page.later`` (in the next
    deferred message, with the state's value of then); default: at once."""

    # Threads now passing a value through this link, either way: the echo of a value is not
    # sent back. Served with --num-threads the browser's values arrive on several threads, and
    # by the time an echo came back the state could hold a newer value: the echo set the older
    # one again, and the slider jumped back under the user's key presses.
    busy: set[int] = set()

    @contextlib.contextmanager
    def passing():
        me = threading.get_ident()
        busy.add(me)
        try:
            yield
        finally:
            busy.discard(me)

    def to_state(event):
        if threading.get_ident() in busy or event.new == getattr(state, name):
            return       # the state's own value coming back
        with passing():
            good = inputs.apply(state, {name: event.new})
        if name not in good:
            # refused: the widget shows the state's value again. A rounded value is not sent
            # back: 17.500000000000004 from a slider's step shows as 17.5 anyway, and the
            # browser may have moved on by the time it arrived (the slider would jump back)
            widget.value = getattr(state, name)

    def show(value):
        if widget.value == value:
            return
        with passing():
            if widen:
                _widen(widget, value)
            widget.value = value

    def to_widget(event):
        if threading.get_ident() in busy:
            return
        if defer is None:
            show(event.new)
        elif widget.value != event.new:
            defer(lambda: show(getattr(state, name)))

    widget._param_name = name      # the control it drives, as from_param marks its widgets
    widget.param.watch(to_state, "value")
    state.param.watch(to_widget, name)
    if widen:
        _widen(widget, getattr(state, name))
    return widget


def _widen(slider_widget, value) -> None:
    if value < slider_widget.start:
        slider_widget.start = value
    if value > slider_widget.end:
        slider_widget.end = value


def slider(state: AppState, name: str, cls=None, **kw):
    """A slider over the parameter's ``softbounds``, with its label and step."""
    p = state.param[name]
    cls = cls or (W.IntSlider if isinstance(p, param.Integer) else W.FloatSlider)
    lo, hi = p.softbounds
    kw.setdefault("step", p.step or 1)
    widget = cls(label=p.label, start=lo, end=hi, value=getattr(state, name), **kw)
    return link(widget, state, name, widen=True)


def number(state: AppState, name: str, cls=None, *, defer=None, **kw):
    """A number input for the parameter's whole range (checked in Python, not clamped);
    ``defer`` as in :func:`link`."""
    p = state.param[name]
    cls = cls or (W.IntInput if isinstance(p, param.Integer) else W.FloatInput)
    kw.setdefault("label", p.label)
    if p.step:
        kw.setdefault("step", p.step)
    widget = cls(value=getattr(state, name), **kw)
    return link(widget, state, name, defer=defer)


def slider_with_input(state: AppState, name: str, cls=None, *, input_width: int = 88,
                      defer=None, **kw):
    """:func:`slider` for the useful range and, beside it, :func:`number` for the whole range
    (unlabelled: the slider's title names both). ``defer``: how the number follows the slider
    (:func:`link`): served, ``Page.later``, so a slider move does not cost a message of its own
    for the number."""
    s = slider(state, name, cls, **kw)
    # fixed in both directions (Bokeh warns of a fixed size without a height)
    box = number(state, name, defer=defer, label="", width=input_width, height=32,
                 sizing_mode="fixed",
                 margin=(18, 10, 5, 0), description=f"{state.param[name].label}: "
                 f"{inputs.allowed(state.param[name])}")
    return pn.Row(s, box, sizing_mode="stretch_width")


def text_input(state: AppState, name: str, **kw):
    p = state.param[name]
    return link(W.TextInput(label=p.label, value=getattr(state, name), **kw), state, name)


class UrlSync:
    """The page's query string ↔ the controls of ``state`` and of ``others`` (more param
    states with ``control_names()`` and ``input_error``, e.g. a section's); see the module
    docstring."""

    def __init__(self, state: AppState, location, *others):
        self.state, self.location = state, location
        self.states = (state, *others)
        self.names = [n for s in self.states for n in s.control_names()]
        self._named: set[str] = set()      # controls the link carried: they stay in the URL
        self._writing = False
        self._read(location.search)
        for s in self.states:
            s.param.watch(self._on_state, s.control_names())
        # the browser reports its address once the page is up (and on navigation)
        location.param.watch(self._on_search, "search")
        self._write()

    def _read(self, search: str) -> None:
        query = dict(urllib.parse.parse_qsl((search or "").lstrip("?"), keep_blank_values=True))
        self._named |= {k for k in query if k in self.names}
        for other in self.states[1:]:
            own = {k: query.pop(k) for k in list(query) if k in other.control_names()}
            if own:
                inputs.apply(other, own, text=True, link=True)
        inputs.apply(self.state, query, text=True, link=True)

    def _on_search(self, event) -> None:
        if self._writing:
            return
        self._read(event.new)
        self._write()

    def _on_state(self, *events) -> None:
        self._write()

    def query(self) -> dict[str, str]:
        """The URL's query: every control that differs from its default or that the link named."""
        return {n: inputs.to_text(s.param[n], getattr(s, n)) for s in self.states
                for n in s.control_names()
                if n in self._named or getattr(s, n) != s.param[n].default}

    def _write(self) -> None:
        query = self.query()
        search = "?" + urllib.parse.urlencode(query) if query else ""
        if search != self.location.search:
            self._writing = True
            try:
                self.location.search = search
            finally:
                self._writing = False
