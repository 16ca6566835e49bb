"""Interactive work first: background threads pause while a point someone is looking at computes
and is drawn (private).

A niced thread yields the CPU only to threads of its own session: the kernel's autogroups share
the cores between sessions first, and a browser on the same machine runs in a session of its
own. Without a pause, a slider move's repaint in the browser waits for the CPU about twice as
long while the sweep's bands compute (measured: benchmarks/RESULTS.md). Hence a gate, one per
process and so shared by every session (page) of a server:

* :func:`interactive` — around the computation of a point a page shows (the app's slider path).
  While one is in flight, and for :data:`HOLD_S` after the last one ended (the page still
  receives and paints it), the gate is closed.
* :func:`checkpoint` — called by background work between its pieces (a window's RQA, one
  surrogate, one iAAFT round). In a thread marked by :func:`mark_background` it waits while the
  gate is closed, at most :data:`MAX_WAIT_S` at one checkpoint, so the background never starves
  for good; in any other thread it returns at once. A pause changes only when a piece runs,
  never its numbers.

* :func:`stop_background` — the server is shutting down: from then on a background thread's
  next checkpoint raises ``concurrent.futures.CancelledError``, so a sweep ends within one
  piece instead of computing its remaining points before the process may exit (nothing of an
  unfinished point is stored). :func:`stop_at_exit` arranges it for the server process.

No deadlock: interactive work never waits for the gate, and a background thread waits on it
with a time limit only.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import threading
import time

__all__ = ["interactive", "checkpoint", "mark_background", "stop_background", "stop_at_exit",
           "Gate", "GATE"]

#: The gate stays closed this long after the last interactive point ended: the page receives
#: its two messages (the second ~0.1 s after the first) and paints them meanwhile.
HOLD_S = 0.5
#: A background piece waits at most this long at one checkpoint, however busy the pages are.
MAX_WAIT_S = 2.0


class Gate:
    """Closed while interactive work runs and for ``hold_s`` after it (module docstring)."""

    def __init__(self, hold_s: float = HOLD_S, max_wait_s: float = MAX_WAIT_S):
        self.hold_s = hold_s
        self.max_wait_s = max_wait_s
        self._cond = threading.Condition()
        self._active = 0
        self._open_at = 0.0            # time.monotonic() at which the hold ends
        self._local = threading.local()
        self._stopping = False
        #: Background waits so far and their total seconds (tests, benchmarks).
        self.waits = 0
        self.waited_s = 0.0

    @contextlib.contextmanager
    def interactive(self):
        with self._cond:
            self._active += 1
        try:
            yield
        finally:
            with self._cond:
                self._active -= 1
                self._open_at = max(self._open_at, time.monotonic() + self.hold_s)
                self._cond.notify_all()

    def closed(self) -> bool:
        with self._cond:
            return self._active > 0 or time.monotonic() < self._open_at

    def mark_background(self) -> None:
        """The calling thread's checkpoints wait while the gate is closed."""
        self._local.background = True

    def stop_background(self) -> None:
        """Every background thread's next checkpoint raises (see the module docstring)."""
        with self._cond:
            self._stopping = True
            self._cond.notify_all()

    def checkpoint(self) -> float:
        """Wait while the gate is closed, if this is a background thread; the seconds waited.
        Raises ``concurrent.futures.CancelledError`` once :meth:`stop_background` was called."""
        if not getattr(self._local, "background", False):
            return 0.0
        t0 = time.monotonic()
        deadline = t0 + self.max_wait_s
        with self._cond:
            while True:
                if self._stopping:
                    raise cf.CancelledError("stopped: the server is shutting down")
                now = time.monotonic()
                if now >= deadline:
                    break
                if self._active:
                    self._cond.wait(deadline - now)
                elif now < self._open_at:
                    self._cond.wait(min(self._open_at, deadline) - now)
                else:
                    break
            waited = time.monotonic() - t0
            if waited > 0.001:
                self.waits += 1
                self.waited_s += waited
        return waited


#: The process's gate.
GATE = Gate()
interactive = GATE.interactive
checkpoint = GATE.checkpoint
mark_background = GATE.mark_background
stop_background = GATE.stop_background


def stop_at_exit() -> None:
    """Stop the background work when the interpreter begins to exit (Ctrl-C of the server).
    ``threading``'s exit hooks run before the thread pools are joined, in reverse order of
    registration, so this runs before ``concurrent.futures`` waits for its workers (whose
    queued points would otherwise all be computed first: a server with three sweeps of
    windows and surrogates took 75 s to stop). Where that hook does not exist, ``atexit``."""
    import concurrent.futures.thread  # noqa: F401  (its hook first, so that it runs after ours)

    register = getattr(threading, "_register_atexit", None)
    if register is None:
        import atexit
        atexit.register(stop_background)
    else:
        register(stop_background)
