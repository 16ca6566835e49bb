"""Running a grid of independent points on an executor: local threads, a process pool or a
dask cluster, with the same results in the same order.

* :func:`run_points` — ``[fn(item) for item in items]``, batched into tasks of several points
  (a task of a few hundred ms keeps a cluster's per-task overhead, ~1 ms on a LocalCluster and
  more across a network, small against the work), the last tasks smaller and smaller down to
  single points (:func:`task_spans`), so that the workers finish together rather than one
  computing a whole batch alone while the others wait; results are returned in item order,
  whatever order the tasks finish in. ``fn`` and the items must be picklable for a process
  pool or a cluster: module-level functions and plain data.
* :func:`connect` — a ``dask.distributed.Client`` on a scheduler address, or on a LocalCluster
  of N worker processes; a scheduler that does not answer is an error within ``timeout``.

dask and distributed are the optional extra ``cluster`` (``pip install bearing-app[cluster]``);
without them local threads and ``concurrent.futures`` executors still work.

Every point computes the same floating-point operations wherever it runs (the kernels are
deterministic across processes; tests/test_simulate.py), so a map on a cluster equals the local
one bit for bit. The caller writes the cache from the results it receives, one finished point
at a time: a worker that dies leaves no entry behind, half-written or otherwise.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
from typing import Callable, Sequence

from ..recurrence import _parallel

__all__ = ["run_points", "connect", "PointFailed", "CLUSTER_EXTRA", "batch_size", "task_spans"]

CLUSTER_EXTRA = "pip install bearing-app[cluster]"
#: Upper bound of points per task: ~16 × 10–20 ms, a few hundred ms per task.
MAX_BATCH = 16


class PointFailed(RuntimeError):
    """A task could not be computed (its worker died, or it raised); names its first point."""


def _require_distributed():
    try:
        import distributed
    except ImportError:
        raise ImportError("a dask cluster needs dask and distributed, the optional extra "
                          f"'cluster': {CLUSTER_EXTRA}") from None
    return distributed


def _is_dask_client(executor) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed" and hasattr(
        executor, "get_executor")


def _n_workers(executor) -> int:
    if executor is None:
        return os.cpu_count() or 1
    if _is_dask_client(executor):
        return max(1, sum(executor.nthreads().values()))
    return max(1, int(getattr(executor, "_max_workers", os.cpu_count() or 1)))


def batch_size(total: int, workers: int) -> int:
    """Points per task: about eight tasks per worker, at most :data:`MAX_BATCH` points."""
    return max(1, min(MAX_BATCH, math.ceil(total / (8 * workers))))


def task_spans(total: int, workers: int) -> list[tuple[int, int]]:
    """``(start, stop)`` of each task over ``total`` points: :func:`batch_size` points, but never
    more than the points left over twice the workers, so the tasks shrink to single points at
    the end (guided self-scheduling; ~2·workers·ln(batch) tasks more)."""
    size, spans, start = batch_size(total, workers), [], 0
    while start < total:
        n = max(1, min(size, (total - start) // (2 * workers)))
        spans.append((start, start + n))
        start += n
    return spans


def _run_batch(fn: Callable, batch: Sequence) -> list:
    # the executor already runs a task per core: the RQA passes of one stay on its thread
    old = _parallel.limit_threads(1)
    try:
        return [fn(item) for item in batch]
    finally:
        _parallel.limit_threads(old)


def _as_executor(executor):
    """(concurrent.futures-compatible executor, owned?)."""
    if executor is None:
        return cf.ThreadPoolExecutor(max_workers=os.cpu_count() or 1,
                                     thread_name_prefix="points"), True
    if _is_dask_client(executor):
        return executor.get_executor(pure=False), False
    if isinstance(executor, cf.Executor):
        return executor, False
    raise ValueError(f"executor = {executor!r} must be None, a concurrent.futures.Executor or a "
                     "dask.distributed.Client")


def run_points(fn: Callable, items: Sequence, *, executor=None, label: Callable = repr,
               progress: Callable[[int, int], None] | None = None,
               on_result: Callable[[int, object], None] | None = None) -> list:
    """``[fn(x) for x in items]`` on ``executor`` (None: threads on every core).

    ``on_result(i, result)`` and ``progress(done, total)`` are called in the calling thread as
    tasks finish. A task that fails raises :class:`PointFailed` naming ``label(item)`` of its
    first point; the other tasks are cancelled.
    """
    total = len(items)
    results: list = [None] * total
    if total == 0:
        return results
    pool, owned = _as_executor(executor)
    done = 0
    try:
        futures = {pool.submit(_run_batch, fn, list(items[s:e])): (s, e)
                   for s, e in task_spans(total, _n_workers(executor))}
        try:
            for fut in cf.as_completed(futures):
                s, e = futures[fut]
                try:
                    out = fut.result()
                except Exception as exc:   # a dead worker, a lost connection, a bug
                    n = e - s
                    raise PointFailed(
                        f"point {label(items[s])} (and the {n - 1} others of its task) could not "
                        f"be computed: {type(exc).__name__}: {exc}") from exc
                for j, res in enumerate(out):
                    results[s + j] = res
                    if on_result is not None:
                        on_result(s + j, res)
                done += len(out)
                if progress is not None:
                    progress(done, total)
        except BaseException:
            for f in futures:
                f.cancel()
            raise
    finally:
        if owned:
            pool.shutdown(wait=True, cancel_futures=True)
    return results


def connect(scheduler: str | None = None, workers: int | None = None, timeout: float = 10.0):
    """A ``dask.distributed.Client``: on ``scheduler`` (``tcp://host:8786``), or on a new
    LocalCluster of ``workers`` single-threaded processes. Exactly one of the two."""
    if (scheduler is None) == (workers is None):
        raise ValueError("give exactly one of scheduler (an address) and workers (a number)")
    distributed = _require_distributed()
    if workers is not None:
        if int(workers) < 1:
            raise ValueError(f"workers = {workers} is outside the allowed range [1, inf)")
        import dask

        # dask's sampling profiler costs a worker CPU every 10 ms; a LocalCluster here is for
        # computing, not for inspecting it
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = distributed.LocalCluster(n_workers=int(workers), threads_per_worker=1,
                                               processes=True, dashboard_address=None)
        return distributed.Client(cluster)
    try:
        return distributed.Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ValueError(f"scheduler = {scheduler!r} did not answer within {timeout:g} s "
                         f"({type(exc).__name__}: {exc})") from None
