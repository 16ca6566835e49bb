"""The player: the app's RIC from 1 to 50 µm and back, or its shaft speed over the bearing's
range (:func:`.teach_state.play_grid`), one frame at a time, with the points it will need next
computed ahead in the background. Param only (no panel).

* :class:`Player` runs the frames in a thread of its own. A frame sets ``app.ric_um`` (or
  ``app.speed_rpm``), which computes the point in that thread (as a slider move does on one of the server's threads)
  and publishes it on the page's event loop. The next frame starts when the page has painted
  the one before (:meth:`Player.painted`, called by the view when the browser reports it) and
  :attr:`TeachState.play_fps` allows: one frame is computed and sent while the page paints the
  previous one, and a slow browser slows the animation down instead of queueing frames it
  cannot show. Frames are numbered (:attr:`Player.frames`), so a report that
  comes late is not taken for the next frame's. Without a page (a notebook, a test) frames follow the
  interval alone.
* :class:`Prefetcher` simulates the next :attr:`Player.AHEAD` points of the sequence into
  the trajectory cache (:func:`~bearing_app.study.point.cached_simulate`), in one thread
  niced like the background sweep, so it takes what the frame's own point leaves of the CPU.
  A new request replaces the queue (what was not started is dropped); pausing empties it. The
  clearance sweep stores the points' measures, not their trajectories, so without this a
  frame at a new clearance would simulate it first.

Played over speed, each frame is a change of a sweep input, as a move of the speed slider is:
the clearance sweep's curves are marked stale and computed again for the speed where the
player stops (:class:`~.state.AppState` waits until the speed has been still).
"""

from __future__ import annotations

import math
import threading
import time
import traceback

from ..study.point import cached_simulate
from ..study.sweep import be_nicer
from .teach_state import PLAY_RANGE_UM, play_grid, side_inputs

__all__ = ["Player", "Prefetcher", "next_frame"]


def next_frame(ric: float, direction: int, step: float,
               lo: float = PLAY_RANGE_UM[0], hi: float = PLAY_RANGE_UM[1]) -> tuple[float, int]:
    """The value after ``ric`` (a clearance, or a speed with its own lo, hi) on the grid lo,
    lo + step, … ≤ hi, and the direction (+1 up, −1 down) it is reached in: a value off the grid goes to the next grid value that way, and
    the sequence turns back at either end."""
    n_max = math.floor((hi - lo) / step + 1e-9)
    k = (ric - lo) / step
    if direction > 0:
        nxt = math.floor(k + 1e-9) + 1
        if nxt > n_max:
            direction, nxt = -1, n_max - 1
    else:
        nxt = math.ceil(k - 1e-9) - 1
        if nxt < 0:
            direction, nxt = 1, 1
    nxt = min(max(nxt, 0), n_max)
    return round(lo + nxt * step, 9), direction


class Prefetcher:
    """Simulates queued (params, sim) pairs into the cache in one niced background thread."""

    def __init__(self, nice: int = 10):
        self.nice = nice
        self._cond = threading.Condition()
        self._queue: list = []
        self._thread: threading.Thread | None = None
        self._closed = False
        self.done = 0          # jobs run (a cached one costs a look-up), for tests and benchmarks

    def want(self, jobs) -> None:
        """Replace the queue by ``jobs`` ((ModelParams, SimConfig) pairs, the first first)."""
        with self._cond:
            if self._closed:
                return
            self._queue = list(jobs)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="prefetch", daemon=True)
                self._thread.start()
            self._cond.notify()

    def cancel(self) -> None:
        self.want([])

    def close(self) -> None:
        with self._cond:
            self._closed = True
            self._queue = []
            self._cond.notify()

    def idle(self) -> bool:
        with self._cond:
            return not self._queue

    def _run(self) -> None:
        be_nicer(self.nice)
        while True:
            with self._cond:
                while not self._queue and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                params, sim = self._queue.pop(0)
            try:
                cached_simulate(params, sim)
                self.done += 1
            except Exception:  # noqa: BLE001 - a frame computes (and reports) it itself
                traceback.print_exc()


class Player:
    """Plays ``app.ric_um`` or ``app.speed_rpm`` (``teach.play_axis``) while ``teach.playing``
    is true (see the module docstring)."""

    #: Points simulated ahead of the frame shown.
    AHEAD = 6
    #: Longest wait for the page's report that a frame was painted (a hidden tab reports none).
    PAINT_TIMEOUT_S = 1.0

    def __init__(self, app, teach, *, nice: int = 10):
        self.app, self.teach = app, teach
        self.prefetcher = Prefetcher(nice)
        #: Wait for :meth:`painted` between frames (the served app sets it).
        self.wait_for_paint = False
        self.frames = 0
        self.direction = 1
        self._painted = threading.Condition()
        self._painted_frame = 0     # the last frame the page reported painted
        self._stop: threading.Event | None = None
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()
        teach.param.watch(self._on_playing, "playing")

    def _on_playing(self, event) -> None:
        if event.new:
            self.start()
        else:
            self.stop()

    def start(self) -> None:
        with self._lock:
            if self._thread is not None and self._thread.is_alive() and not self._stop.is_set():
                return
            self._stop = stop = threading.Event()
            self._thread = threading.Thread(target=self._run, args=(stop,), name="player",
                                            daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Pause: no frame after the one being computed; the prefetch queue is dropped."""
        with self._lock:
            if self._stop is not None:
                self._stop.set()
        with self._painted:
            self._painted.notify_all()
        self.prefetcher.cancel()

    def close(self) -> None:
        self.stop()
        self.prefetcher.close()

    def painted(self, frame: int) -> None:
        """The page has painted frame number ``frame`` (:attr:`frames` when it was set; the
        view tags each published point with it, and the page sends it back once painted)."""
        with self._painted:
            self._painted_frame = max(self._painted_frame, frame)
            self._painted.notify_all()

    def _wait_painted(self, frame: int) -> None:
        deadline = time.monotonic() + self.PAINT_TIMEOUT_S
        with self._painted:
            while self._painted_frame < frame and not self._stop.is_set():
                left = deadline - time.monotonic()
                if left <= 0:
                    return
                self._painted.wait(left)

    def upcoming(self, value: float, direction: int, n: int) -> list[float]:
        """The next ``n`` values of the player's axis after ``value`` going ``direction``."""
        _, lo, hi, step = play_grid(self.teach, self.app)
        out = []
        for _ in range(n):
            value, direction = next_frame(value, direction, step, lo, hi)
            out.append(value)
        return out

    def _run(self, stop: threading.Event) -> None:
        app, teach = self.app, self.teach
        turned = False
        while not stop.is_set():
            t0 = time.monotonic()
            name, lo, hi, step = play_grid(teach, app)
            value, direction = next_frame(getattr(app, name), self.direction, step, lo, hi)
            if not teach.play_loop and turned and direction > 0:
                break            # back at the start of the way down: one round trip done
            turned |= direction < 0
            self.direction = direction
            self._prefetch(name, value, direction)
            self.frames += 1
            setattr(app, name, value)    # computes the point here; published on the page's loop
            t1 = time.monotonic()
            if self.wait_for_paint:
                # one frame in flight: this one is computed and sent while the page paints
                # the previous one, whose report is awaited before the next is computed
                self._wait_painted(self.frames - 1)
            rest = 1.0 / teach.play_fps - (time.monotonic() - t0)
            if rest > 0:
                stop.wait(rest)
        if not stop.is_set():
            app.dispatch(lambda: setattr(teach, "playing", False))

    def _prefetch(self, name: str, value: float, direction: int) -> None:
        app = self.app
        try:
            jobs = [side_inputs(app, v, app.damping)[:2] if name == "ric_um" else
                    side_inputs(app, app.ric_um, app.damping, **{name: v})[:2]
                    for v in self.upcoming(value, direction, self.AHEAD)]
        except ValueError:
            jobs = []            # settings the point refuses: the frame says why
        self.prefetcher.want(jobs)
