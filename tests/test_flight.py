"""Single flight: callers of a key in flight share its one computation, its result or its error."""

import threading
import time

import pytest

from bearing_app.study._flight import SingleFlight


def _crowd(flight, key, fn, n):
    out, errors = [None] * n, [None] * n

    def call(i):
        try:
            out[i] = flight.do(key, fn)
        except Exception as exc:  # noqa: BLE001 - collected for the assertions
            errors[i] = exc
    threads = [threading.Thread(target=call, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    return threads, out, errors


def _wait_until(cond, timeout=5.0):
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.005)


def test_concurrent_callers_of_one_key_share_one_computation():
    flight, release, runs = SingleFlight(), threading.Event(), []

    def compute():
        runs.append(1)
        release.wait(5)
        return object()
    threads, out, errors = _crowd(flight, "k", compute, 8)
    _wait_until(lambda: flight.shared == 7)          # seven are waiting on the first
    release.set()
    for t in threads:
        t.join()
    assert len(runs) == 1 and errors == [None] * 8
    assert all(o is out[0] for o in out) and flight.in_flight() == 0


def test_an_error_reaches_every_waiter_and_the_next_call_computes_again():
    flight, release = SingleFlight(), threading.Event()

    def fail():
        release.wait(5)
        raise ValueError("ric_um out of range")
    threads, out, errors = _crowd(flight, "k", fail, 4)
    _wait_until(lambda: flight.shared == 3)
    release.set()
    for t in threads:
        t.join()
    assert [str(e) for e in errors] == ["ric_um out of range"] * 4
    assert flight.do("k", lambda: 42) == 42          # nothing remembered after the flight


def test_other_keys_do_not_wait():
    flight, release = SingleFlight(), threading.Event()
    threads, _, _ = _crowd(flight, "slow", lambda: release.wait(5), 1)
    _wait_until(lambda: flight.in_flight() == 1)
    assert flight.do("fast", lambda: "done") == "done"
    release.set()
    threads[0].join()


def test_a_leaders_exception_is_raised_to_it_too():
    with pytest.raises(KeyError):
        SingleFlight().do("k", lambda: {}["missing"])


def test_pages_asking_for_one_point_at_once_run_it_once(tmp_path, monkeypatch):
    """Eight sessions requesting the same trajectory and the same windowed point together:
    one simulation each, the same result for all."""
    from bearing_app.dynamics.params import ModelParams, SimConfig
    from bearing_app.recurrence.settings import RQASettings
    from bearing_app.study import point, windows
    from bearing_app.study.cache import ResultCache

    runs = []
    for mod in (point, windows):
        real = mod.simulate

        def spy(*a, _real=real, **kw):
            runs.append(1)
            time.sleep(0.2)                     # long enough for all eight to be waiting
            return _real(*a, **kw)
        monkeypatch.setattr(mod, "simulate", spy)
    store = ResultCache(tmp_path / "cache")
    params, sim = ModelParams(), SimConfig(n_samples=320, t_transient=100.0)
    results = [None] * 8

    def ask(i):
        results[i] = point.cached_simulate(params, sim, cache=store)
    threads = [threading.Thread(target=ask, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(runs) == 1 and all(r is results[0] for r in results)

    runs.clear()
    got = [None] * 8

    def ask_windows(i):
        got[i] = windows.analyse_windows(params, sim, RQASettings(), windows=2, cache=store)
    threads = [threading.Thread(target=ask_windows, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(runs) == 1
    assert all(g.windows == got[0].windows for g in got)
