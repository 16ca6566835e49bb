"""Single flight: concurrent requests for the same result share one computation.

Twenty pages of a class open the app at once and ask for the same points; the result cache
helps only once a point is stored. :class:`SingleFlight` makes the second and later callers of
a key that is being computed wait for the first computation and take its result (or its
exception) instead of starting their own. Per process: separate server processes share the
disk cache, whose atomic writes keep concurrent stores of one entry correct, but each computes
a point that is in flight elsewhere.
"""

from __future__ import annotations

import threading
from typing import Callable, Hashable, TypeVar

__all__ = ["SingleFlight", "FLIGHT"]

T = TypeVar("T")


class _Call:
    __slots__ = ("done", "result", "error", "waiters")

    def __init__(self):
        self.done = threading.Event()
        self.result = None
        self.error: BaseException | None = None
        self.waiters = 0


class SingleFlight:
    """``do(key, fn)``: ``fn()``, unless the same key is being computed: then its result."""

    def __init__(self):
        self._lock = threading.Lock()
        self._calls: dict[Hashable, _Call] = {}
        #: Calls answered by another caller's computation (for tests and benchmarks).
        self.shared = 0

    def do(self, key: Hashable, fn: Callable[[], T]) -> T:
        with self._lock:
            call = self._calls.get(key)
            leader = call is None
            if leader:
                call = self._calls[key] = _Call()
            else:
                call.waiters += 1
                self.shared += 1
        if not leader:
            call.done.wait()
            if call.error is not None:
                raise call.error
            return call.result
        try:
            call.result = fn()
            return call.result
        except BaseException as exc:
            call.error = exc
            raise
        finally:
            with self._lock:
                del self._calls[key]
            call.done.set()

    def in_flight(self) -> int:
        with self._lock:
            return len(self._calls)


#: The process's flights: points of sweeps and maps, and the app's trajectories.
FLIGHT = SingleFlight()
