"""The page's threading rule: Bokeh models change on the session's event loop only."""

import threading

import pytest

from bokeh.document import Document
from bokeh.models import Div

from bearing_app.ui._page import Page


class _ServedDoc(Document):
    """A document as served: a session context, and next-tick callbacks kept to run by hand
    on "the loop" (the test's own thread)."""

    def __init__(self):
        super().__init__()
        self.ticks = []
        self._session_context = object()

    @property
    def session_context(self):
        return self._session_context

    def add_next_tick_callback(self, callback):
        self.ticks.append(callback)

    def add_timeout_callback(self, callback, timeout_milliseconds):
        self.ticks.append(callback)     # the test plays "the loop" and decides when it fires


def _served_page():
    doc = _ServedDoc()
    page = Page(doc)
    page._gone = lambda: False        # no Bokeh session behind the fake context
    return doc, page


def _in_thread(fn):
    t = threading.Thread(target=fn)
    t.start()
    t.join()


def test_run_on_the_loop_thread_changes_the_models_at_once():
    doc, page = _served_page()
    div = Div(text="a")
    doc.add_root(div)
    page.run(lambda: setattr(div, "text", "b"))
    assert div.text == "b" and doc.ticks == []


def test_run_from_another_thread_waits_for_the_loop_and_sends_one_message():
    doc, page = _served_page()
    divs = [Div(text="a"), Div(text="a")]
    for d in divs:
        doc.add_root(d)
    updates = []                       # Page.apply: one update, i.e. one held message
    apply = page.apply
    page.apply = lambda fns: (updates.append(len(fns)), apply(fns))

    def watchers():                   # two watchers of one control, in Panel's thread pool
        page.run(lambda: setattr(divs[0], "text", "b"))
        page.run(lambda: setattr(divs[1], "text", "c"))

    _in_thread(watchers)
    assert [d.text for d in divs] == ["a", "a"]      # nothing changed off the loop
    assert len(doc.ticks) == 1                        # one callback for both
    doc.ticks.pop()()                                 # the loop's next tick
    assert [d.text for d in divs] == ["b", "c"]
    assert updates == [2]                             # both in one update: one message


def test_open_pages_counts_served_pages_until_each_is_gone_once():
    before = Page.open_pages()
    _, first = _served_page()
    _, second = _served_page()
    Page(None)                        # not served (a notebook, a test): not counted
    assert Page.open_pages() == before + 2
    first.close()
    first.close()                     # found gone twice: counted once
    assert Page.open_pages() == before + 1
    second.close()
    assert Page.open_pages() == before


def _run_ticks(doc):
    ticks, doc.ticks = doc.ticks, []
    for tick in ticks:
        tick()


@pytest.fixture
def no_other_pages(monkeypatch):
    """A server with no page yet (the other tests leave theirs open)."""
    monkeypatch.setattr(Page, "_loading", set())
    monkeypatch.setattr(Page, "_open", 0)


def test_background_work_waits_for_the_other_pages_first_views(no_other_pages):
    """A page shown early starts its sweep only once every page of the server has shown its
    first view: until then it re-checks on its loop, and runs the work exactly once."""
    doc_a, a = _served_page()
    _, b = _served_page()
    runs = []
    a.loaded()
    a.loaded()                          # told twice: counted once
    a.after_first_views(lambda: runs.append("sweep"))
    for _ in range(3):                  # b still loading: a keeps waiting
        _run_ticks(doc_a)
        assert runs == [] and len(doc_a.ticks) == 1
    b.loaded()
    _run_ticks(doc_a)
    assert runs == ["sweep"] and doc_a.ticks == []
    a.close(), b.close()


def test_a_page_that_is_gone_or_slow_does_not_hold_the_others_for_ever(no_other_pages):
    doc_a, a = _served_page()
    _, closed = _served_page()
    _, never = _served_page()
    a.loaded()
    closed.close()                      # a tab closed before its first view: not loading
    runs = []
    a.LOAD_WAIT_S = 0.0                 # ``never`` never shows its first view: the bound
    a.after_first_views(lambda: runs.append("sweep"))
    _run_ticks(doc_a)
    assert runs == ["sweep"]
    assert Page.pages_loading() == 1    # ``never`` still counts as loading
    never.close()
    a.close()


def test_without_a_served_page_background_work_runs_at_once():
    runs = []
    Page(None).after_first_views(lambda: runs.append(1))
    assert runs == [1]


def test_a_value_of_the_wrong_type_from_a_page_is_one_warning_line_not_a_traceback():
    import logging
    import sys

    from bearing_app.ui._page import _RefusedPatch

    def record_of(exc):
        try:
            raise exc
        except ValueError:
            info = sys.exc_info()
        return logging.LogRecord("bokeh.server.protocol_handler", logging.ERROR, __file__, 1,
                                 "error handling message\n message: %r \n error: %r",
                                 ("PATCH-DOC", exc), info)

    refused = record_of(ValueError("failed to validate Slider(id='p1', ...).value_throttled: "
                                   "expected a value of type Real, got abc of type str"))
    assert _RefusedPatch().filter(refused)
    line = logging.Formatter().format(refused)
    assert line == ("refused a value sent by a page: failed to validate Slider(id='p1', ...)"
                    ".value_throttled: expected a value of type Real, got abc of type str")
    assert refused.levelno == logging.WARNING
    other = record_of(ValueError("something else"))
    assert _RefusedPatch().filter(other) and other.exc_info is not None     # left as it was


def test_a_session_no_page_connected_to_stops_counting_as_loading(no_other_pages):
    """A session made for a request that never opened its websocket (a link preview, a script
    fetching the HTML) holds the others' background work only for NO_SOCKET_S."""
    _, fetched = _served_page()
    assert Page.pages_loading() == 1
    fetched.NO_SOCKET_S = 0.0
    assert Page.pages_loading() == 0
    fetched.close()
