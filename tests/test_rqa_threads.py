"""Threads and the choice of measures: the same bits, ε and values whatever is asked.

* the row-block passes, the mirror, the line and network kernels on 1, 2 and 3 threads (the
  small-N shortcut to one thread switched off) give identical R, ε and measures;
* ``measures=`` computes each measure exactly as the full call does, and says which it left out;
* bad ``measures``: a ValueError naming the parameter and the allowed names.
"""

import math
import threading

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.recurrence import _parallel
from bearing_app.recurrence.measures import MEASURES, NotComputed, rqa, rqa_from_matrix
from rqa_signals import SIGNALS


@pytest.fixture
def threads(monkeypatch):
    """set_threads, with the small-N shortcut to one thread off."""
    monkeypatch.setattr(_parallel, "MIN_ROWS", 1)
    old = _parallel.set_threads(None)
    yield _parallel.set_threads
    _parallel.set_threads(old)


def _same(a, b):
    assert a.eps == b.eps
    assert np.array_equal(a.recurrence.bits, b.recurrence.bits)
    for k in a:
        assert a[k] == b[k] or (math.isnan(a[k]) and math.isnan(b[k])), k


@pytest.mark.parametrize("name", ["lorenz", "noisy_sine", "quantised"])
@pytest.mark.parametrize("convention", ["crp", "pyunicorn"])
def test_any_thread_count_gives_the_same_result(threads, name, convention):
    x = SIGNALS[name](1300)
    runs = []
    for n in (1, 2, 3):
        threads(n)
        runs.append((rqa(x, convention=convention, theiler=0 if convention == "crp" else 1),
                     rqa(x, threshold=ba.FixedThreshold(0.8), metric="max",
                         convention=convention)))
    for rate, fixed in runs[1:]:
        _same(runs[0][0], rate)
        _same(runs[0][1], fixed)


def test_threads_setting_is_validated():
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="threads"):
            _parallel.set_threads(bad)
        with pytest.raises(ValueError, match="threads"):
            _parallel.limit_threads(bad)


def test_a_thread_limit_holds_in_its_thread_only(threads):
    threads(3)
    seen = {}

    def worker():
        old = _parallel.limit_threads(1)
        seen["limited"] = _parallel.get_threads()
        _parallel.limit_threads(old)
        seen["restored"] = _parallel.get_threads()

    t = threading.Thread(target=worker)
    t.start()
    t.join()
    assert seen == {"limited": 1, "restored": 3}
    assert _parallel.get_threads() == 3


def test_sweep_and_map_workers_keep_their_passes_on_their_own_thread(threads, monkeypatch):
    """The workers are one per core already: a pass that split again would make them wait
    for each other. A serial sweep in the calling thread still splits its passes."""
    threads(2)
    jobs = []
    real = _parallel.run
    monkeypatch.setattr(_parallel, "run", lambda fn, j: (jobs.append(len(j)), real(fn, j)))
    sim = ba.SimConfig(dt=0.2, n_samples=220, t_transient=50.0)
    rqa_s = ba.RQASettings(m=3, tau=2)
    ba.sweep([5.0, 25.0, 45.0], sim=sim, rqa=rqa_s, workers=2, cache=None)
    ba.regime_map([5.0, 25.0], speed_rpm=[3000.0, 4000.0], laws=("stepped",), sim=sim,
                  rqa=rqa_s, cache=None)
    assert jobs and set(jobs) == {1}
    jobs.clear()
    ba.sweep([5.0], sim=sim, rqa=rqa_s, workers=1, cache=None)
    assert jobs and set(jobs) == {2}


@pytest.mark.parametrize("convention", ["crp", "pyunicorn"])
def test_each_measure_alone_equals_the_full_call(convention):
    x = SIGNALS["roessler"](700)
    full = rqa(x, convention=convention)
    for k in MEASURES:
        one = rqa(x, convention=convention, measures=[k])
        assert one.computed == (k,) and len(one) == 1
        assert one[k] == full[k] or (math.isnan(one[k]) and math.isnan(full[k]))
        assert set(one.not_computed) == set(MEASURES) - {k}
    some = rqa(x, convention=convention, measures=("Trans", "DET", "RR"))
    assert some.computed == ("RR", "DET", "Trans")          # MEASURES order
    assert some.to_dict() == {k: full[k] for k in ("RR", "DET", "Trans")}


def test_a_measure_left_out_is_absent_and_says_why():
    x = SIGNALS["white"](300)
    res = rqa(x, measures=("LAM",))
    assert "DET" not in res and res.get("DET") is None
    with pytest.raises(NotComputed, match="DET was not computed.*holds only LAM"):
        res["DET"]
    with pytest.raises(KeyError):
        res["no such"]
    assert "not computed: RR" in repr(res)
    assert rqa_from_matrix(res.recurrence.matrix, measures="LAM")["LAM"] == res["LAM"]


@pytest.mark.parametrize("bad, why", [([], "is empty"), ((), "is empty"),
                                      (["DET", "det"], "unknown name 'det'"),
                                      (["X", "Y"], "unknown names 'X', 'Y'"),
                                      (3, "not a list of measure names")])
def test_bad_measures_are_refused(bad, why):
    x = SIGNALS["white"](200)
    for fn in (lambda: rqa(x, measures=bad), lambda: rqa_from_matrix(np.eye(5), measures=bad)):
        with pytest.raises(ValueError, match=f"measures = .*{why}.*allowed names: RR, DET"):
            fn()


def test_cost_prediction_grows_with_the_parts_asked_for():
    from bearing_app.recurrence.cost import rqa_cost

    full = rqa_cost(20_020, 5, 5)
    lines = rqa_cost(20_020, 5, 5, measures=("DET", "LAM"))
    assert 0 < lines.seconds < full.seconds and "network" not in lines.parts
    assert set(full.parts) == {"distances", "mirror", "diagonal", "vertical", "network"}
    n_vec = 20_000
    assert full.bytes >= n_vec * ((n_vec + 63) // 64) * 8          # R itself
    assert rqa_cost(100_020, 5, 5).bytes <= 1.1 * 100_000 ** 2 / 8   # R, and little else
    with pytest.raises(ValueError, match="measures = "):
        rqa_cost(1000, 5, 5, measures=[])
    with pytest.raises(ValueError, match="n = 10 leaves -10 vectors"):
        rqa_cost(10, 5, 5)


def test_a_series_too_long_for_the_machine_is_refused_with_the_figures(monkeypatch):
    from bearing_app.recurrence import cost

    monkeypatch.setattr(cost, "available_memory", lambda: 10**6)
    monkeypatch.setattr(cost, "_CHECK_ABOVE", 0)
    with pytest.raises(ValueError, match=r"len\(x\) = 3020 gives N = 3000 vectors .*would need "
                                         r"[0-9.]+ GB .*more than the 0.001 GB"):
        rqa(np.sin(np.arange(3020) * 0.1))
