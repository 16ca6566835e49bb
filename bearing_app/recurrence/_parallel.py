"""Threads for the big passes (private): how many, and running one kernel call per thread.

The kernels release the GIL (``nogil``), so plain Python threads run them in parallel. Work is
split by rows (or row blocks, or groups of bit-set words) into disjoint parts whose results do
not depend on the split: each part writes its own rows, or adds integer counts that are summed
afterwards. The result is therefore bit for bit the same for any number of threads
(tests/test_rqa_threads.py). Below :data:`MIN_ROWS` vectors one thread does everything: handing
work to a second thread would cost more than it saves. A thread that is itself one of several
workers (a sweep's) calls :func:`limit_threads` (1): its points then never wait for each other's
passes, and the cores stay one per point.
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

__all__ = ["set_threads", "get_threads"]

#: Fewer vectors than this: one thread (the passes take well under a millisecond per thread).
MIN_ROWS = 3000

_state = {"threads": None, "pool": None}
_local = threading.local()     # a per-thread limit (limit_threads)


def _cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                     # not on Linux
        return max(1, os.cpu_count() or 1)


def set_threads(n: int | None) -> int | None:
    """Use ``n`` threads for the big passes (None: one per available core); returns the
    previous setting. Results do not depend on it."""
    if n is not None and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
        raise ValueError(f"threads = {n!r} must be None or an integer ≥ 1")
    old = _state["threads"]
    _state["threads"] = n
    return old


def limit_threads(n: int | None) -> int | None:
    """Let the passes called from this thread use at most ``n`` threads (None: no limit of
    its own); returns the previous limit. For worker threads that already run one task per
    core."""
    if n is not None and (not isinstance(n, int) or isinstance(n, bool) or n < 1):
        raise ValueError(f"threads = {n!r} must be None or an integer ≥ 1")
    old = getattr(_local, "limit", None)
    _local.limit = n
    return old


def get_threads() -> int:
    """The number of threads a big pass uses (called from this thread)."""
    n = _state["threads"] or _cores()
    limit = getattr(_local, "limit", None)
    return n if limit is None else min(n, limit)


def threads_for(rows: int) -> int:
    """Threads for a pass over ``rows`` rows."""
    return 1 if rows < MIN_ROWS else get_threads()


def run(fn, jobs: list) -> None:
    """Call ``fn(*job)`` for each job, one job per thread: the first in this thread, the others
    in the pool (one hand-over fewer than waiting idle for all of them)."""
    if len(jobs) == 1:
        fn(*jobs[0])
        return
    pool = _state["pool"]
    if pool is None or pool._max_workers < len(jobs) - 1:
        pool = _state["pool"] = ThreadPoolExecutor(max_workers=max(len(jobs) - 1, _cores()),
                                                   thread_name_prefix="rqa")
    futures = [pool.submit(fn, *job) for job in jobs[1:]]
    try:
        fn(*jobs[0])
    finally:                        # the others write into the caller's arrays: wait for them
        for fut in futures:
            fut.result()
