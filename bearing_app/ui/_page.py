"""How the app talks to its page: message batching and the workarounds it needs. Private.

* :class:`Page` — one session's document (served) or none (Jupyter, tests): run callbacks of
  other threads on its event loop (:meth:`~Page.dispatch`), gather the changes of one update
  into one message (:meth:`~Page.hold`, :meth:`~Page.update`), push in-place Bokeh changes in
  Jupyter (:meth:`~Page.push`), and defer the second half of an update by
  :attr:`~Page.DETAIL_DELAY_MS` (:meth:`~Page.later`).
* Texts are Bokeh ``Div`` models in Bokeh panes (:func:`text`, :func:`heading`, :func:`alert`):
  a Panel HTML or Markdown pane re-sends its stylesheets with every change; and no Panel HTML
  model in the page means no MathJax bundle (:func:`without_mathjax`). A changed Div still
  makes BokehJS lay out again the whole page item (sidebar or main-area root) it sits in,
  figures included, so a text that changes with every update is an item of its own.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time

import panel as pn
from bokeh.models import Div

__all__ = ["Page", "NOTE", "text", "heading", "alert", "without_mathjax", "quiet_closed_pages",
           "quiet_refused_values", "local_stylesheets"]

NOTE = {"color": "#555", "font-size": "12px"}
_ALERT = {"warning": {"color": "#664d03", "background-color": "#fff3cd", "border-color": "#ffecb5"},
          "danger": {"color": "#842029", "background-color": "#f8d7da", "border-color": "#f5c2c7"}}


class Page:
    """The document a set of views updates (``doc`` None or without a session: no page)."""

    #: Delay of the second message of an update (details after the trace and the RP), in ms.
    #: Measured (benchmarks/app_latency.py, medians of 10 moves): 150 → trace + RP repainted
    #: at 220–250 ms and the details at 390–400 ms; 100 → 220–235 and 325–340; 50 → 240–250
    #: (maxima over 300) and 285–305.
    DETAIL_DELAY_MS = 100

    _open = 0                         # served pages of this process not yet gone
    _loading: set = set()             # ... of which the browser has not shown the first view
    _open_lock = threading.Lock()
    #: A page's background work waits at most this long for the other pages' first views
    #: (:meth:`after_first_views`), in s.
    LOAD_WAIT_S = 30.0
    #: A session whose page has not connected its websocket this long after it was made (a
    #: link preview, a script fetching the HTML) is not a page still loading.
    NO_SOCKET_S = 10.0
    _LOAD_POLL_MS = 250

    def __init__(self, doc=None):
        self.doc = doc
        self.closed = False           # the page is gone: nothing is sent any more
        if self.served:
            with Page._open_lock:
                Page._open += 1
                Page._loading.add(self)
        self._made = time.monotonic()
        self.on_close: list = []      # called once when the page is found gone
        self._seen_connection = False
        self._bokeh_panes: list = []
        self._deferred: list = []
        self._soon: list = []         # Page.run's calls from other threads, for the next tick
        self._deferred_lock = threading.Lock()
        # the session's event loop runs here: built with the session, and every dispatched
        # callback runs there (see :meth:`run`)
        self._loop_thread = threading.get_ident()

    @staticmethod
    def open_pages() -> int:
        """Served pages of this server process that are still open."""
        return Page._open

    @staticmethod
    def pages_loading() -> int:
        """Served pages of this server process whose first view the browser has not shown
        (a tab that was closed meanwhile, or a session no page connected to within
        :attr:`NO_SOCKET_S`, does not count)."""
        with Page._open_lock:
            pages = list(Page._loading)
        return sum(page._still_loading() for page in pages)

    def _still_loading(self) -> bool:
        if self._disconnected():
            return False
        return self._seen_connection or time.monotonic() - self._made < self.NO_SOCKET_S

    def loaded(self) -> None:
        """The browser has shown this page's first view (its document is ready)."""
        with Page._open_lock:
            Page._loading.discard(self)

    def after_first_views(self, fn) -> None:
        """Run ``fn`` on the session's event loop once no page of this server is waiting for its
        first view, or after :attr:`LOAD_WAIT_S`; at once without a page. When a class opens
        the app together, background work of the pages already shown (a sweep, and then its
        ~600 models in each page) would take the cores from the pages still loading."""
        if not self.served:
            fn()
            return
        deadline = time.monotonic() + self.LOAD_WAIT_S

        def check():
            if Page.pages_loading() == 0 or time.monotonic() >= deadline:
                fn()
            else:
                self.doc.add_timeout_callback(self._unless_gone(check), self._LOAD_POLL_MS)
        self.dispatch(check)

    @property
    def served(self) -> bool:
        return self.doc is not None and self.doc.session_context is not None

    def dispatch(self, fn):
        """Run ``fn`` on the session's event loop, the one place Bokeh models may change while
        a page is served (results of other threads come here); nothing once the page is gone."""
        if self._gone():
            return
        if self.served:
            self.doc.add_next_tick_callback(self._unless_gone(fn))
        else:
            fn()

    def _unless_gone(self, fn):
        def run():
            self._loop_thread = threading.get_ident()
            if not self._gone():
                fn()
        return run

    def run(self, fn) -> None:
        """Run ``fn`` as one update of the page (:meth:`apply`) on the session's event loop: at
        once there (and in Jupyter), otherwise in its next tick. Served with --num-threads,
        a control's watchers run in Panel's thread pool, where a Bokeh model must not change:
        without the document lock Bokeh raised ``_pending_writes``, and two threads' holds of
        the one document ended each other's."""
        if not self.served or threading.get_ident() == self._loop_thread:
            self.apply([fn])
            return
        # the watchers of one change (a status text, the dimmed curves) go out together
        with self._deferred_lock:
            first = not self._soon
            self._soon.append(fn)
        if first:
            self.dispatch(self._flush_soon)

    def _flush_soon(self):
        with self._deferred_lock:
            fns, self._soon = self._soon, []
        self.apply(fns)

    def _disconnected(self) -> bool:
        """Served, and its tab was connected once and is no more (read only: the page's own
        loop closes it, :meth:`_gone`)."""
        # Bokeh's ServerSession
        session = getattr(self.doc.session_context, "_session", None) if self.served else None
        n = getattr(session, "connection_count", None)
        if n:
            self._seen_connection = True
        return n == 0 and self._seen_connection

    def _gone(self) -> bool:
        """Closed, or served and its browser tab has disconnected. Bokeh ends a session only
        ~15–30 s after its tab closed; until then the sweep would run and every update would
        be written to a closed socket."""
        if not self.closed and self._disconnected():
            self.close()
        return self.closed

    def close(self) -> None:
        """The page is gone: drop deferred updates, send nothing more, tell :attr:`on_close`."""
        if self.closed:
            return
        self.closed = True
        self.loaded()
        if self.served:
            with Page._open_lock:
                Page._open -= 1
        with self._deferred_lock:
            self._deferred = []
        for fn in self.on_close:
            fn()

    def hold(self):
        """Collect the changes of one update into one message to the browser."""
        if self.doc is None:
            return contextlib.nullcontext()
        return pn.io.hold(self.doc)

    @contextlib.contextmanager
    def rebuild(self):
        """:meth:`hold`, for an update that may add models (the sweep's first curves build
        ~600): the document's model graph is recomputed once at its end, where each new
        view's attachment recomputed it twice (~50 ms each for a served page's ~1400 models).
        Not for every update: the recomputation costs as much when nothing was added."""
        with self.hold():
            if self.served:
                with self.doc.models.freeze():
                    yield
            else:
                yield

    @contextlib.contextmanager
    def update(self):
        """One update of the page: its changes go out in one message (:meth:`hold`) and, in
        Jupyter, are pushed when it ends (:meth:`push`)."""
        with self.hold():
            yield
        self.push()

    def pane(self, obj, **kw):
        """A Bokeh pane of ``obj`` whose in-place changes :meth:`push` sends in Jupyter."""
        pane = pn.pane.Bokeh(obj, **kw)
        self._bokeh_panes.append(pane)
        return pane

    def track(self, panes) -> None:
        self._bokeh_panes.extend(panes)

    def forget(self, panes) -> None:
        self._bokeh_panes = [p for p in self._bokeh_panes if p not in panes]

    def push(self):
        """In Jupyter, in-place changes to Bokeh models must be pushed explicitly."""
        if not self.served:
            for pane in self._bokeh_panes:
                if pane._models:
                    pn.io.push_notebook(pane)

    def later(self, fn):
        """Run ``fn`` in the next deferred update: served, all such calls are collected for
        :attr:`DETAIL_DELAY_MS` and sent in one message; in Jupyter or without a page, at once."""
        doc = self.doc
        if self._gone():
            return
        if not self.served:
            self.apply([fn])
            return
        with self._deferred_lock:
            first = not self._deferred
            if fn not in self._deferred:
                self._deferred.append(fn)
        if first:
            # watchers may run in Panel's thread pool (--num-threads): only add_next_tick_callback
            # is safe from any thread, so the timer is set from the event loop
            doc.add_next_tick_callback(
                lambda: doc.add_timeout_callback(self._flush_deferred, self.DETAIL_DELAY_MS))

    def _flush_deferred(self):
        with self._deferred_lock:
            fns, self._deferred = self._deferred, []
        if not self._gone():
            self.apply(fns)

    def apply(self, fns):
        """Run ``fns`` as one update of the page (one message; pushed in Jupyter)."""
        with self.update():
            for fn in fns:
                fn()

    # --- texts that follow parameters ----------------------------------------------------------
    def note(self, fn, *deps):
        """A small text under a control, ``fn(*values of deps)``, recomputed in the next deferred
        update when one of them changes (a Bokeh Div, so an update does not re-lay out the
        page)."""
        def value():
            return fn(*(getattr(d.owner, d.name) for d in deps))

        div = Div(text=value(), styles=NOTE, width=330, height=32)

        def update(*events):
            div.text = value()

        for d in deps:
            d.owner.param.watch(lambda *e: self.later(update), d.name)
        return self.pane(div, margin=(-8, 10, 4, 10))

    def watch_text(self, pane, fn, *deps):
        """Keep a text pane (a Div; hidden while the text is empty) equal to ``fn(*values)``."""
        def show():
            value = fn(*(getattr(d.owner, d.name) for d in deps))
            pane.object.text = value or ""
            # the Div itself: a Bokeh pane's ``visible`` does not reach the browser, and
            # setting it copies the served model's stylesheet objects into the pane's
            # string list (Panel 1.9: a TypeError in the server log, later watchers skipped)
            pane.object.visible = bool(value)

        def update(*events):
            self.run(show)

        for d in deps:
            d.owner.param.watch(update, d.name)
        update()
        return pane


def local_stylesheets(doc) -> None:
    """Let every stylesheet of the session come from this server, from its first model on.

    Panel writes its theme stylesheets with its CDN's address and rewrites them to the server's
    own when the page's HTML is made; a model updated before that falls back to the CDN. With 20
    pages opening at once that happened (88 requests to cdn.holoviz.org, which a classroom
    without internet cannot answer). The server's address is known from the start."""
    from panel.io.resources import get_dist_path

    doc._template_variables.setdefault("dist_url", get_dist_path(cdn=False))


def quiet_closed_pages() -> None:
    """Report no traceback for a message that was on its way to a page that closed.

    Panel sends a message's parts as separate socket writes whose futures nobody awaits; when
    the tab closes in between, each ends as "Task exception was never retrieved" with a
    ``WebSocketClosedError`` traceback in the server log. A closed page is not an error.
    Installed once on the server's event loop; every other exception is reported as before."""
    import asyncio

    from tornado.iostream import StreamClosedError
    from tornado.websocket import WebSocketClosedError

    loop = asyncio.get_event_loop()
    if getattr(loop.get_exception_handler(), "_bearing_app", False):
        return

    def handler(loop, context):
        if isinstance(context.get("exception"), (WebSocketClosedError, StreamClosedError)):
            return
        loop.default_exception_handler(context)
    handler._bearing_app = True
    loop.set_exception_handler(handler)


class _RefusedPatch(logging.Filter):
    """Bokeh's "error handling message" for a value of the wrong type sent from a page (a
    slider's value "abc" or null: only a hand-made websocket message carries one), as one
    warning line instead of an error with its traceback. Bokeh refuses the value before the app
    sees it, so the state is untouched; every other error passes as it is."""

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        if isinstance(exc, ValueError) and str(exc).startswith("failed to validate "):
            record.msg, record.args = "refused a value sent by a page: %s", (exc,)
            record.exc_info = record.exc_text = None
            record.levelno, record.levelname = logging.WARNING, "WARNING"
        return True


def quiet_refused_values() -> None:
    """Install :class:`_RefusedPatch` on Bokeh's message handler (once per process)."""
    log = logging.getLogger("bokeh.server.protocol_handler")
    if not any(isinstance(f, _RefusedPatch) for f in log.filters):
        log.addFilter(_RefusedPatch())


def text(html: str, height: int | None = None, styles: dict | None = None, **pane_kw):
    """Static or changing text as a Bokeh Div in a Bokeh pane (fixed heights spare the browser
    a measurement of the content on every change)."""
    div = Div(text=html, sizing_mode="stretch_width", height=height, styles=styles or {})
    pane_kw.setdefault("margin", (0, 10))
    return pn.pane.Bokeh(div, **pane_kw)


def heading(html: str, level: int = 3, **pane_kw):
    size = {3: "1.3rem", 4: "1.1rem"}[level]
    return text(f"<div style='font-size:{size};font-weight:500;margin:4px 0'>{html}</div>",
                **pane_kw)


def alert(kind: str):
    """A Bootstrap-coloured message box whose text is set later (``pane.object.text``)."""
    style = {**_ALERT[kind], "border": "1px solid", "border-radius": "6px", "padding": "8px 12px",
             "font-size": "14px"}
    return pn.pane.Bokeh(Div(text="", styles=style, sizing_mode="stretch_width", visible=False),
                         margin=(5, 10))


def without_mathjax(template):
    """The template with its ``js_area`` root (an empty Panel HTML pane that Panel never
    writes to) replaced by a Spacer.

    Panel ships BokehJS's MathJax bundle (1.8 MB, ~0.15 s of the browser's main thread on the
    first page) whenever the page holds a Panel HTML model, whatever its text; with this and
    Div texts everywhere else, the page holds none. ``js_area`` is a private detail of Panel's
    templates: if a Panel release renames it, this does nothing, and the browser test that
    checks the page loads no MathJax bundle fails."""
    items = getattr(template, "_render_items", {})
    if "js_area" in items:
        template._js_area = pn.Spacer(width=0, height=0, margin=0)
        items["js_area"] = (template._js_area, [])
    return template
