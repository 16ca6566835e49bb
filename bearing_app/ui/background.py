"""The app's background sweep: one thread, debounced, cancellable, results handed to the page.

:class:`SweepRunner` serves one :class:`~bearing_app.ui.state.AppState` (param only, no panel
here either). Every change of a sweep input calls :meth:`~SweepRunner.request`: the running
sweep is cancelled at once (its threads free the cores for the new point) and a new one starts
when the inputs have been still for :attr:`~SweepRunner.debounce_s`, so a slider drag of twenty
values costs one sweep. Every result, progress step and error reaches the state through its
``dispatch`` (the session's event loop when served), and only if no newer sweep was asked for
in the meantime: a cancelled or superseded sweep never overwrites the curves.

With more than one window or with surrogates, a sweep runs in two passes: first the one-window
sweep (as fast as ever, and usually cached), published as soon as it is done, then the sweep of
all windows and surrogates, whose result replaces it with the median lines and their bands. The
progress bar covers both, each pass weighted by its number of RQAs.
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import threading
import time

from ..study.sweep import sweep

__all__ = ["SweepRunner"]


class SweepRunner:
    """Runs the sweep of ``state.sweep_inputs()`` and publishes through ``state``."""

    def __init__(self, state, *, debounce_s: float, nice: int, progress_interval_s: float):
        self.state = state
        self.debounce_s = debounce_s
        self.nice = nice
        self.progress_interval_s = progress_interval_s
        self._lock = threading.Lock()
        self._generation = 0
        self._cancel: threading.Event | None = None
        self._timer: threading.Timer | None = None
        self._thread: threading.Thread | None = None
        self._closed = False

    def _supersede(self) -> int:
        """Cancel what runs or waits, and return the generation of the next sweep."""
        if self._cancel is not None:
            self._cancel.set()
        if self._timer is not None:
            self._timer.cancel()
        self._generation += 1
        return self._generation

    def request(self) -> None:
        """The inputs changed: cancel the running sweep now, start a new one once they have been
        still for :attr:`debounce_s`."""
        with self._lock:
            if self._closed:
                return
            gen = self._supersede()
            timer = threading.Timer(self.debounce_s, self._start_later, args=(gen,))
            timer.daemon = True
            self._timer = timer
        self.state.dispatch(lambda: self.state.sweep_pending_changed(gen))
        timer.start()

    def _start_later(self, gen: int) -> None:
        self.state.dispatch(lambda: self.start(gen))

    def start(self, gen: int | None = None) -> None:
        """Start the sweep of the current inputs now (``gen``: only if no newer request came)."""
        state = self.state
        with self._lock:
            if self._closed or (gen is not None and gen != self._generation):
                return
            if gen is None:
                gen = self._supersede()
            self._timer = None
            try:
                inputs, settings = state.sweep_inputs(), state.settings_dict()
            except ValueError as exc:
                error = str(exc)
            else:
                error = None
                cancel = threading.Event()
                self._cancel = cancel
                t = threading.Thread(target=self._work, args=(gen, inputs, settings, cancel),
                                     name=f"sweep-{gen}", daemon=True)
                self._thread = t
        if error is not None:     # outside the lock: the state's watchers may ask for more
            state.sweep_failed(gen, error)
            return
        state.sweep_started(gen)
        t.start()

    def current(self, gen: int) -> bool:
        return gen == self._generation and not self._closed

    def _work(self, gen, inputs, settings, cancel) -> None:
        state = self.state
        last = [-math.inf]

        def progress(done, total):
            # at most every progress_interval_s: each update is a message and a re-layout of
            # the progress bar and status line of the page
            now = time.monotonic()
            if self.current(gen) and (now - last[0] >= self.progress_interval_s
                                      or done == total):
                last[0] = now
                state.dispatch(lambda: state.sweep_progressed(gen, done / total))

        n_win, n_sur = inputs.get("windows", 1), inputs.get("surrogates", 0)
        two_pass = n_win > 1 or n_sur > 0
        share = 1.0 / (1.0 + n_win * (1 + n_sur)) if two_pass else 1.0

        def first(done, total):
            progress(done * share, total)

        def second(done, total):
            progress(total * share + done * (1.0 - share), total)

        try:
            run = dict(progress=first, cancel=cancel, workers=state.sweep_workers, nice=self.nice)
            if two_pass:
                curves = sweep(**{**inputs, "windows": 1, "surrogates": 0}, **run)
                if self.current(gen):
                    state.dispatch(lambda: state.sweep_curves_ready(gen, curves, settings))
                run["progress"] = second
            res = sweep(**inputs, **run)
            res.explained_table()   # its intervals (~0.1 s) here, not on the page's event loop
        except cf.CancelledError:
            return
        except Exception as exc:  # noqa: BLE001 - reported in the page
            msg = str(exc) if isinstance(exc, ValueError) else \
                f"Unexpected error ({type(exc).__name__}): {exc}"
            if self.current(gen):
                state.dispatch(lambda: state.sweep_failed(gen, msg))
            return
        if self.current(gen):
            state.dispatch(lambda: state.sweep_finished(gen, res, settings))

    def close(self) -> None:
        """Stop for good: cancel what runs or waits; nothing is published afterwards."""
        with self._lock:
            self._supersede()
            self._closed = True

    def wait(self, timeout: float = 60.0) -> bool:
        """Block until a requested sweep has started and finished (tests, notebooks)."""
        deadline = time.monotonic() + timeout
        timer = self._timer
        if timer is not None:
            timer.join(max(0.0, deadline - time.monotonic()))
        t = self._thread
        if t is not None:
            t.join(max(0.0, deadline - time.monotonic()))
            return not t.is_alive()
        return True
