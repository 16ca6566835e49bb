"""Clearance sweep, point analysis and clearance classes."""

import json
import math
import os
import sys
import threading

import numpy as np
import pandas as pd
import pytest

import bearing_app as ba
from bearing_app.study.point import analyse_point, cached_simulate
from bearing_app.study.cache import ResultCache
from bearing_app.study.classes import CLEARANCE_CLASSES, class_by_name, classes_containing
from bearing_app.recurrence.measures import MEASURES, RQASettings
from bearing_app.study.sweep import COLUMNS, point_params, sweep

SIM = ba.SimConfig(n_samples=320, t_transient=60.0, dt=0.1, rtol=1e-8, atol=1e-11)
RQA = RQASettings(m=3, tau=4)
GRID = (5.0, 15.0, 27.0, 42.0)


@pytest.fixture
def store(tmp_path):
    return ResultCache(tmp_path / "cache")


def test_row_equals_simulate_plus_rqa_by_hand(store):
    res = sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    assert len(res) == 2 * len(GRID) and tuple(res.columns) == COLUMNS
    df = res.to_pandas()
    row = df[(df.law == "stepped") & (df.ric_um == 42.0)].iloc[0]
    p = ba.ModelParams().replace(ric=42.0 / 20.0, c=ba.c_tilde("stepped", 42.0))
    assert row.c == p.c == 0.02
    tr = ba.simulate(p, SIM)
    by_hand = ba.rqa(tr.ax, m=3, tau=4)
    for k in MEASURES:
        assert row[k] == by_hand[k] or (math.isnan(row[k]) and math.isnan(by_hand[k])), k
    assert row.eps == by_hand.eps
    assert row.rms == pytest.approx(np.sqrt(np.mean(np.asarray(tr.ax) ** 2)), rel=1e-15)
    assert row.peak == np.max(np.abs(tr.ax)) and row.contact_loss == tr.contact_loss_fraction
    assert row.rms_m_s2 == pytest.approx(row.rms * ba.scales().a0, rel=1e-15)
    assert row.c_ns_m == pytest.approx(0.02 * ba.scales().c0, rel=1e-15) and row.success


def test_parallel_and_serial_tables_are_identical(store):
    par = sweep(GRID, sim=SIM, rqa=RQA, workers=2, cache=None)
    ser = sweep(GRID, sim=SIM, rqa=RQA, workers=1, cache=None)
    for k in COLUMNS:
        a, b = par.columns[k], ser.columns[k]
        if a.dtype.kind == "f":
            np.testing.assert_array_equal(a, b)
        else:
            assert list(a) == list(b)


@pytest.mark.parametrize("workers", [1, 2])
def test_nice_lowers_the_worker_threads_priority_only(monkeypatch, workers):
    if not sys.platform.startswith("linux"):
        pytest.skip("per-thread niceness is Linux's")
    sweep_mod = sys.modules["bearing_app.study.sweep"]
    prio = lambda: os.getpriority(os.PRIO_PROCESS, threading.get_native_id())  # noqa: E731
    caller, seen = prio(), []
    real = sweep_mod.analyse_windows

    def spy(*a, **kw):
        seen.append((threading.get_native_id(), prio()))
        return real(*a, **kw)

    monkeypatch.setattr(sweep_mod, "analyse_windows", spy)
    res = sweep(GRID[:2], sim=SIM, rqa=RQA, cache=None, workers=workers, nice=3)
    assert len(res) == 4 and all(res.columns["success"])
    assert len(seen) == 4 and {p for _, p in seen} == {min(19, caller + 3)}
    assert threading.get_native_id() not in {t for t, _ in seen}
    assert prio() == caller                       # the caller keeps its priority
    seen.clear()
    sweep(GRID[:2], sim=SIM, rqa=RQA, cache=None, workers=workers)
    assert {p for _, p in seen} == {caller}       # nice=0: workers at the caller's priority


def test_progress_reaches_total_in_order(store):
    calls = []
    sweep(GRID, sim=SIM, rqa=RQA, cache=store, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(k, 8) for k in range(1, 9)]
    calls.clear()
    sweep(GRID, sim=SIM, rqa=RQA, cache=store, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(8, 8)]                      # from the cache: one call, done


def test_cache_hit_returns_equal_values(store):
    first = sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    hits = store.stats["memory_hits"]
    again = sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    assert store.stats["memory_hits"] == hits + 1
    fresh = ResultCache(store.directory)          # a restarted app: from disk
    disk = sweep(GRID, sim=SIM, rqa=RQA, cache=fresh)
    assert fresh.stats["disk_hits"] == 1 and fresh.stats["misses"] == 0
    for other in (again, disk):
        for k in COLUMNS:
            assert np.array_equal(first.columns[k], other.columns[k],
                                  equal_nan=first.columns[k].dtype.kind == "f")
        assert not other.columns["DET"].flags.writeable


@pytest.mark.parametrize("change", [
    dict(ric_um=(5.0, 15.0, 27.0, 43.0)),
    dict(laws=("constant", "linear")),
    dict(base=ba.ModelParams(omega=0.41)),
    dict(sim=SIM.replace(dt=0.09)),
    dict(rqa=RQASettings(m=3, tau=4, threshold=ba.FixedRecurrenceRate(0.06))),
    dict(bearing=ba.Bearing(k_b=1.3e10)),
])
def test_changing_any_input_misses(store, change):
    kw = dict(ric_um=GRID, laws=("constant", "stepped"), base=ba.ModelParams(), sim=SIM, rqa=RQA,
              bearing=ba.Bearing())
    sweep(**kw, cache=store)
    misses = store.stats["misses"]
    sweep(**{**kw, **change}, cache=store)
    assert store.stats["misses"] > misses


def test_base_ric_and_c_do_not_change_the_sweep(store):
    """Every point overwrites the base's ric and c, so they are not part of the key."""
    a = sweep(GRID, sim=SIM, rqa=RQA, base=ba.ModelParams(ric=0.3, c=0.05), cache=store)
    misses = store.stats["misses"]
    b = sweep(GRID, sim=SIM, rqa=RQA, base=ba.ModelParams(ric=2.0, c=0.01), cache=store)
    assert store.stats["misses"] == misses
    np.testing.assert_array_equal(a.columns["DET"], b.columns["DET"])


def test_points_are_shared_between_sweeps(store):
    sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    writes = store.stats["writes"]
    sweep(GRID[:2], laws=("stepped",), sim=SIM, rqa=RQA, cache=store)
    assert store.stats["writes"] == writes + 1    # only the new sweep entry; its points were cached


def test_corrupt_sweep_entry_is_recomputed(store):
    first = sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    for f in store.directory.rglob("*.npz"):
        f.write_bytes(b"garbage")
    again = sweep(GRID, sim=SIM, rqa=RQA, cache=ResultCache(store.directory))
    np.testing.assert_array_equal(first.columns["DET"], again.columns["DET"])


def test_a_failed_point_is_a_row_not_an_abort(store):
    res = sweep(GRID, sim=SIM.replace(max_steps=200), rqa=RQA, cache=store)
    assert len(res) == 8 and not np.any(res.columns["success"])
    assert np.all(np.isnan(res.columns["DET"])) and "max_steps" in res.columns["message"][0]


def test_exports_carry_parameters_and_version(tmp_path, store):
    res = sweep(GRID, sim=SIM, rqa=RQA, cache=store)
    res.to_csv(tmp_path / "s.csv")
    res.to_json(tmp_path / "s.json")
    text = (tmp_path / "s.csv").read_text()
    meta = json.loads(text.splitlines()[1][2:])
    assert meta["version"] == ba.__version__ and meta["sim"]["dt"] == 0.1
    assert meta["laws"][1]["name"] == "stepped" and meta["rqa"]["m"] == 3
    df = pd.read_csv(tmp_path / "s.csv", comment="#")
    assert list(df.columns) == list(COLUMNS) and len(df) == 8
    np.testing.assert_allclose(df.DET, res.columns["DET"], rtol=1e-11)
    j = json.loads((tmp_path / "s.json").read_text())
    base = {k: v for k, v in ba.ModelParams().to_dict().items() if k not in ("ric", "c")}
    assert j["meta"]["base"] == base and len(j["rows"]) == 8
    r, v = res.curve("constant", "LAM")
    np.testing.assert_array_equal(r, GRID)


@pytest.mark.parametrize("kw, fragment", [
    (dict(ric_um=[]), "ric_um has length 0"),
    (dict(ric_um=[5.0, 3.0]), "strictly increasing: 5 µm is followed by 3 µm"),
    (dict(ric_um=[5.0, 5.0]), "strictly increasing"),
    (dict(ric_um=[5.0, float("nan")]), "NaN or inf"),
    (dict(ric_um=[5.0, 120.0]), "ric_um = 120 is outside the allowed range [0, 100] (µm)"),
    (dict(laws=("constant", "cubic")), "damping law = 'cubic' is not one of"),
    (dict(laws=()), "at least one damping law"),
    (dict(laws=("stepped", "stepped")), "same law twice"),
    (dict(workers=0), "workers = 0"),
    (dict(nice=20), "nice = 20 is outside the allowed range [0, 19]"),
    (dict(nice=-1), "nice = -1 is outside the allowed range [0, 19]"),
    (dict(rqa=RQASettings(m=30, tau=20)), "(m - 1)*tau = (30 - 1)*20 = 580 must be < len(x) - 1 = 319"),
])
def test_bad_sweep_input(kw, fragment, store):
    with pytest.raises(ValueError) as e:
        sweep(**{"ric_um": GRID, "sim": SIM, "rqa": RQA, **kw}, cache=store)
    assert fragment in str(e.value)


def test_point_params_and_analysis_cache(store):
    law = ba.SteppedDamping()
    p = point_params(ba.ModelParams(), 27.0, law, ba.Bearing())
    assert (p.ric, p.c) == (27.0 / 20.0, 0.05)
    a = analyse_point(p, SIM, RQA, cache=store)
    b = analyse_point(p, SIM, RQA, cache=store)
    assert a.measures == b.measures and a.success
    tr1, tr2 = cached_simulate(p, SIM, store), cached_simulate(p, SIM, store)
    np.testing.assert_array_equal(tr1.ax, tr2.ax)
    assert tr2.success and tr2.n_steps == tr1.n_steps


def test_clearance_classes_are_table_II():
    assert [(c.name, c.lo_um, c.hi_um) for c in CLEARANCE_CLASSES] == [
        ("C2", 1, 11), ("CN", 6, 23), ("C3", 18, 36), ("C4", 30, 51)]
    assert classes_containing(15.0) == ("CN",)
    assert classes_containing(20.0) == ("CN", "C3")     # the classes overlap
    assert classes_containing(42.0) == ("C4",)
    assert classes_containing(0.5) == ()
    assert class_by_name("C3").label == "C3 (18–36 µm)"
    with pytest.raises(ValueError, match="C5"):
        class_by_name("C5")
