"""Threads for the big passes (private): how many, and running one kernel call per thread.

The kernels release the GIL (``nogil``), so plain Python threads run them in parallel. Work is
split by rows (or row blocks, or groups of bit-set words) into disjoint parts whose results do
not depend on the split: each part writes its own rows, or adds integer counts that are summed
afterwards. The result is therefore bit for bit the same for any number of threads
(tests/test_rqa_threads.py). Below :data:`MIN_ROWS` vectors one thread does everything: starting
threads would cost more than it saves.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

__all__ = ["set_threads", "get_threads"]

#: Fewer vectors than this: one thread (the passes take well under a millisecond per thread).
MIN_ROWS = 3000

_state = {"threads": None, "pool": None}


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


def get_threads() -> int:
    """The number of threads a big pass uses."""
    return _state["threads"] or _cores()


def threads_for(rows: int) -> int:
    """Threads for a pass over ``rows`` rows."""
    return 1 if rows < MIN_ROWS else get_threads()


def run(fn, jobs: list) -> None:
    """Call ``fn(*job)`` for each job, one job per thread (in this thread if only one)."""
    if len(jobs) == 1:
        fn(*jobs[0])
        return
    pool = _state["pool"]
    if pool is None or pool._max_workers < len(jobs):
        pool = _state["pool"] = ThreadPoolExecutor(max_workers=max(len(jobs), _cores()),
                                                   thread_name_prefix="rqa")
    for fut in [pool.submit(fn, *job) for job in jobs]:
        fut.result()
