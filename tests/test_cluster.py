"""Maps on other executors: a dask LocalCluster of two worker processes and a process pool give
the local run's numbers bit for bit, in the same order; a dead worker and a silent scheduler
are errors that name what failed, and leave no half cache entry."""

import concurrent.futures as cf
import multiprocessing
import os
import signal
import sys
import time

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.study.cache import ResultCache
from bearing_app.study.tasks import PointFailed, batch_size, connect, task_spans

SIM = ba.SimConfig(t_transient=50.0, n_samples=400)
RQA = ba.RQASettings(m=3, tau=2)
ARGS = dict(ric_um=[5.0, 20.0, 30.0, 42.0], speed_rpm=[4000.0, 6000.0, 8000.0],
            laws=("stepped",), sim=SIM, rqa=RQA, n_revolutions=8)


def _same(a, b):
    for law in a.laws:
        for k, v in a.values[law].items():
            np.testing.assert_array_equal(v, b.values[law][k], err_msg=k)
        np.testing.assert_array_equal(a.messages[law], b.messages[law])


@pytest.fixture(scope="module")
def local():
    return ba.regime_map(**ARGS, cache=None)


def test_local_cluster_of_two_processes_equals_the_local_run(local):
    pytest.importorskip("distributed")
    client = connect(workers=2)
    try:
        assert len(client.scheduler_info()["workers"]) == 2
        _same(local, ba.regime_map(**ARGS, cache=None, executor=client))
        bif = ba.bifurcation([5.0, 42.0], sim=SIM, n_revolutions=8, cache=None, executor=client)
        ref = ba.bifurcation([5.0, 42.0], sim=SIM, n_revolutions=8, cache=None)
        np.testing.assert_array_equal(bif.x_um, ref.x_um)
        # a worker that dies mid-map: its tasks are rerun on the other, the map is the same
        victim = sorted(client.scheduler_info()["workers"])[0]
        killed = []

        def kill(done, total):
            if not killed:
                killed.append(client.submit(os._exit, 1, workers=[victim], pure=False))

        _same(local, ba.regime_map(**ARGS, cache=None, executor=client, progress=kill))
        assert killed
    finally:
        client.close()
        client.cluster.close()


@pytest.mark.parametrize("total, workers", [(1, 1), (7, 2), (90, 2), (1650, 2), (1650, 8),
                                            (10000, 3)])
def test_tasks_cover_every_point_once_in_order_and_end_with_single_points(total, workers):
    spans = task_spans(total, workers)
    assert spans[0][0] == 0 and spans[-1][1] == total
    assert all(e == s for (_, e), (s, _) in zip(spans, spans[1:]))     # contiguous, in order
    sizes = [e - s for s, e in spans]
    assert min(sizes) == 1 and max(sizes) == batch_size(total, workers)
    assert sizes == sorted(sizes, reverse=True)
    assert sizes[-min(total, 2 * workers):] == [1] * min(total, 2 * workers)
    # the shrinking costs few tasks: at most 2·workers per halving of the batch, plus the singles
    plain = -(-total // batch_size(total, workers))
    assert len(spans) <= plain + 2 * workers * (batch_size(total, workers).bit_length() + 2)


def test_process_pool_equals_the_local_run(local):
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        _same(local, ba.regime_map(**ARGS, cache=None, executor=pool))


def test_a_worker_that_dies_fails_the_map_naming_a_point(tmp_path):
    store = ResultCache(tmp_path)
    pool = cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))
    killed = []

    def progress(done, total):
        if not killed:   # after the first finished task: kill a worker mid-map
            pid = next(iter(pool._processes))
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    try:
        with pytest.raises(PointFailed, match=r"point \(law stepped, RIC .* µm, speed_rpm .* rpm\)"):
            ba.regime_map(**{**ARGS, "ric_um": list(np.arange(1.0, 49.0, 2.0))}, cache=store,
                          executor=pool, progress=progress)
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
    assert killed
    # every entry on disk is whole, and a rerun reads them back (none corrupt) and finishes
    files = list(tmp_path.rglob("*.npz"))
    assert files and not list(tmp_path.rglob("*.tmp"))
    for f in files:
        with np.load(f, allow_pickle=False) as z:
            assert "__meta__" in z.files
    fresh = ResultCache(tmp_path)
    ba.regime_map(**{**ARGS, "ric_um": list(np.arange(1.0, 49.0, 2.0))}, cache=fresh)
    assert fresh.stats["corrupt"] == 0 and fresh.stats["disk_hits"] == len(files)


def test_a_scheduler_that_does_not_answer_is_an_error_within_the_timeout():
    pytest.importorskip("distributed")
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"scheduler = 'tcp://127.0.0.1:9' did not answer"):
        connect(scheduler="tcp://127.0.0.1:9", timeout=2.0)
    assert time.perf_counter() - t0 < 30.0


def test_without_the_extra_the_error_names_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(ImportError, match=r"bearing-app\[cluster\]"):
        connect(workers=2)


def test_connect_needs_exactly_one_of_scheduler_and_workers():
    with pytest.raises(ValueError, match="exactly one of scheduler"):
        connect()
    with pytest.raises(ValueError, match="exactly one of scheduler"):
        connect(scheduler="tcp://x:1", workers=2)
