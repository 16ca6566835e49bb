"""Interactive work first (bearing_app._priority): background threads wait at their checkpoints
while an interactive point is in flight and shortly after it, then resume; nothing else waits,
no wait is unbounded, and a pause changes no number."""

import threading
import time

import numpy as np
import pytest

from bearing_app import _priority
from bearing_app._priority import Gate
from bearing_app.study import sweep as sweep_mod
from bearing_app.ui.state import AppState


def _background(gate, started, done, passed):
    def run():
        gate.mark_background()
        started.set()
        gate.checkpoint()
        passed.append(time.monotonic())
        done.set()
    return threading.Thread(target=run, daemon=True)


def test_background_waits_while_an_interactive_point_is_in_flight_then_resumes():
    gate = Gate(hold_s=0.0, max_wait_s=60.0)
    started, done, passed = threading.Event(), threading.Event(), []
    with gate.interactive():
        t = _background(gate, started, done, passed)
        t.start()
        assert started.wait(5)
        assert not done.wait(0.3), "the background passed its checkpoint during interactive work"
        released = time.monotonic()
    assert done.wait(5), "the background did not resume after the interactive point"
    assert passed[0] >= released
    assert gate.waits == 1 and gate.waited_s > 0.2


def test_the_gate_stays_closed_for_its_hold_after_the_point():
    gate = Gate(hold_s=0.4, max_wait_s=60.0)
    with gate.interactive():
        pass
    ended = time.monotonic()
    assert gate.closed()
    started, done, passed = threading.Event(), threading.Event(), []
    _background(gate, started, done, passed).start()
    assert done.wait(5)
    assert passed[0] >= ended + 0.4 - 0.01
    assert not gate.closed()


def test_a_background_wait_is_bounded_and_other_threads_never_wait():
    gate = Gate(hold_s=0.0, max_wait_s=0.3)
    with gate.interactive():
        # not marked: the page's own threads, the CLI, a notebook pass at once
        assert gate.checkpoint() == 0.0
        started, done, passed = threading.Event(), threading.Event(), []
        _background(gate, started, done, passed).start()
        # never released while it waits: it goes on after max_wait_s (no starvation)
        assert done.wait(5)
        assert gate.closed()


def test_nested_and_concurrent_interactive_points_keep_the_gate_closed_until_the_last():
    gate = Gate(hold_s=0.0, max_wait_s=60.0)
    first, second = gate.interactive(), gate.interactive()
    first.__enter__()
    second.__enter__()           # a second session's slider move
    started, done, passed = threading.Event(), threading.Event(), []
    _background(gate, started, done, passed).start()
    assert started.wait(5)
    first.__exit__(None, None, None)
    assert not done.wait(0.2)
    second.__exit__(None, None, None)
    assert done.wait(5)


def test_an_interactive_point_of_the_app_closes_the_process_gate(tmp_path, monkeypatch):
    monkeypatch.setenv("BEARING_APP_CACHE_DIR", str(tmp_path))
    state = AppState(auto_sweep=False)
    seen = []
    state.prepare = lambda results: seen.append(_priority.GATE.closed())
    state.param.update(ric_um=state.ric_um + 1.0)
    assert seen == [True]


def test_the_sweep_workers_are_background_and_a_pause_changes_no_number(monkeypatch):
    # short waits: the pages below keep the gate closed nearly all the time
    monkeypatch.setattr(_priority.GATE, "hold_s", 0.0)
    monkeypatch.setattr(_priority.GATE, "max_wait_s", 0.005)
    marked = []
    monkeypatch.setattr(sweep_mod, "mark_background",
                        lambda: (marked.append(threading.current_thread().name),
                                 _priority.GATE.mark_background()))
    args = dict(ric_um=[20.0, 30.0], laws=["constant"], windows=2, surrogates=2, cache=None)
    plain = sweep_mod.sweep(**args, workers=1, nice=0)
    assert marked == []
    # the sweep runs while interactive points keep the gate closed: its workers pause, resume
    stop = threading.Event()

    def pages():
        while not stop.is_set():
            with _priority.interactive():
                time.sleep(0.02)

    waits = _priority.GATE.waits
    t = threading.Thread(target=pages, daemon=True)
    t.start()
    try:
        paused = sweep_mod.sweep(**args, workers=2, nice=1)
    finally:
        stop.set()
        t.join()
    assert marked and all(name.startswith("sweep") for name in marked)
    assert _priority.GATE.waits > waits
    for table in ("columns", "window_columns", "surrogate_columns"):
        a_tab, b_tab = getattr(plain, table), getattr(paused, table)
        assert set(a_tab) == set(b_tab)
        for k in a_tab:
            a, b = np.asarray(a_tab[k]), np.asarray(b_tab[k])
            same = (np.array_equal(a, b, equal_nan=True) if a.dtype.kind == "f"
                    else np.array_equal(a, b))
            assert a.dtype == b.dtype and same, (table, k)


def test_the_apps_map_workers_are_background_too(monkeypatch):
    """The Maps section computes on its own pool: its workers pause for a slider move like the
    sweep's, and keep their RQA passes on their own thread."""
    from bearing_app.recurrence import _parallel
    from bearing_app.ui import maps_state

    seen = {}

    def worker():
        maps_state.start_worker(maps_state.MapState.NICE)
        seen["background"] = getattr(_priority.GATE._local, "background", False)
        seen["threads"] = _parallel.get_threads()

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert seen == {"background": True, "threads": 1}


def test_stopping_ends_background_work_at_its_next_checkpoint_and_nothing_else():
    import concurrent.futures as cf

    gate = Gate(hold_s=0.0, max_wait_s=60.0)
    raised = []

    passed = []

    def background():
        gate.mark_background()
        try:
            while True:
                gate.checkpoint()
                passed.append(1)
                time.sleep(0.01)
        except cf.CancelledError as exc:
            raised.append(str(exc))

    t = threading.Thread(target=background, daemon=True)
    t.start()
    time.sleep(0.1)
    assert passed                         # before the stop its checkpoints pass
    with gate.interactive():              # a stop reaches it even while it waits at the gate
        time.sleep(0.1)
        gate.stop_background()
        t.join(5)
    assert not t.is_alive() and raised == ["stopped: the server is shutting down"]
    assert gate.checkpoint() == 0.0       # a thread that is not background never raises


def test_a_stopped_sweep_raises_at_once_and_stores_no_point(monkeypatch, tmp_path):
    import concurrent.futures as cf

    from bearing_app.study.cache import ResultCache
    monkeypatch.setattr(_priority.GATE, "_stopping", True)
    store = ResultCache(tmp_path)
    with pytest.raises(cf.CancelledError):
        sweep_mod.sweep(ric_um=[20.0, 30.0], laws=["constant"], windows=2, surrogates=2,
                        cache=store, workers=2, nice=1)
    assert store.stats["writes"] == 0 and not list(tmp_path.rglob("*.npz"))
