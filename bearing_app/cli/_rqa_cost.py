"""The cost of one ``rqa`` before it runs: --max-seconds, --measures, the memory limit and the
progress bar (the prediction: :func:`bearing_app.recurrence.cost.rqa_cost`, docs/rqa.md §6)."""

from __future__ import annotations

import argparse
import sys
import threading
import time
from contextlib import contextmanager

from ._options import CliError

__all__ = ["DEFAULT_MAX_SECONDS", "PROGRESS_ABOVE", "add_cost_args", "check_cost", "progress"]

#: Refuse an RQA predicted to take longer (the user raises it with --max-seconds).
DEFAULT_MAX_SECONDS = 60.0
#: Show a progress bar for an RQA predicted to take longer than this.
PROGRESS_ABOVE = 2.0


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds > 0")
    return value


def _measures(text: str) -> tuple:
    from ..recurrence.names import check_measures

    names = [k.strip() for k in text.split(",") if k.strip()]
    try:
        return check_measures(names)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).replace("measures = ", "", 1)) from None


def add_cost_args(p) -> None:
    from ..recurrence.names import MEASURES

    g = p.add_argument_group("cost (docs/rqa.md §6)")
    g.add_argument("--measures", type=_measures, default=None, metavar="LIST",
                   help=f"comma-separated measures to compute, of {','.join(MEASURES)}; "
                        "default all 13. Leaving out Clust,Trans saves the only part that "
                        "grows like N³")
    g.add_argument("--max-seconds", type=_seconds, default=DEFAULT_MAX_SECONDS, metavar="S",
                   help=f"refuse an RQA predicted to take longer than S seconds, default "
                        f"{DEFAULT_MAX_SECONDS:g}; a progress bar is shown above "
                        f"{PROGRESS_ABOVE:g} s predicted")


def check_cost(n_samples: int, settings, measures, max_seconds: float, what: str):
    """The predicted :class:`~bearing_app.recurrence.cost.RQACost`; CliError if it needs more
    memory than the machine has or more time than ``max_seconds``."""
    from ..recurrence.cost import available_memory, rqa_cost
    from ..recurrence.thresholds import FixedRecurrenceRate

    rate = isinstance(settings.threshold, FixedRecurrenceRate)
    cost = rqa_cost(n_samples, settings.m, settings.tau, measures,
                    rr=settings.threshold.rate if rate else 0.05, fixed_rate=rate)
    n_vec = n_samples - (settings.m - 1) * settings.tau
    head = f"{what}, i.e. N = {n_vec} RQA vectors with m = {settings.m}, τ = {settings.tau}"
    have = available_memory()
    if have is not None and cost.bytes > have:
        raise CliError(f"{head}: the RQA would need {cost.bytes / 1e9:.3g} GB (its recurrence "
                       f"matrix alone is N²/8 bytes), more than the {have / 1e9:.3g} GB this "
                       "machine has available; select a window with --start and --length")
    if cost.seconds > max_seconds:
        slow = ("" if measures is not None and not {"Clust", "Trans"} & set(measures) else
                "; leaving out Clust and Trans (--measures) saves most of it")
        raise CliError(f"{head}: the RQA is predicted to take {cost.seconds:.3g} s, more than "
                       f"--max-seconds {max_seconds:g}; raise --max-seconds or select a window "
                       f"with --start and --length{slow}")
    return cost


@contextmanager
def progress(predicted: float, stream=None):
    """A bar on stderr that fills with the elapsed share of the predicted time (the kernels
    report nothing while they run), when the prediction exceeds :data:`PROGRESS_ABOVE`."""
    if predicted <= PROGRESS_ABOVE:
        yield
        return
    stream = stream or sys.stderr
    done = threading.Event()
    t0 = time.perf_counter()

    def draw(final=False):
        elapsed = time.perf_counter() - t0
        share = 1.0 if final else min(elapsed / predicted, 0.99)
        bar = "#" * int(30 * share)
        stream.write(f"\rRQA [{bar:<30s}] {elapsed:5.1f} s of ~{predicted:.0f} s predicted")
        stream.flush()

    def loop():
        while not done.wait(0.5):
            draw()

    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
        draw(final=True)
        stream.write("\n")
