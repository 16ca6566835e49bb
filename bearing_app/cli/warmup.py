"""``bearing-app warmup``: compile (or load from numba's cache) every kernel, and calibrate
:func:`~bearing_app.recurrence.cost.rqa_cost` on this machine."""

from __future__ import annotations

import sys
import time


def add_parser(sub) -> None:
    p = sub.add_parser("warmup", help="compile and cache every numba kernel")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..warmup import compile_bytecode, warm_up

    compile_bytecode()
    if not args.quiet:
        print("compiling / loading numba kernels:", file=sys.stderr)
    times = warm_up(verbose=not args.quiet)
    from ..recurrence.cost import calibrate

    t0 = time.perf_counter()
    calibrate()                       # rqa_cost's coefficients for this machine
    times["rqa cost calibration"] = time.perf_counter() - t0
    if not args.quiet:
        print(f"  {'rqa cost calibration':<28s} {times['rqa cost calibration'] * 1e3:8.1f} ms",
              file=sys.stderr)
    if not args.quiet:
        print(f"done in {sum(times.values()):.2f} s", file=sys.stderr)
    return 0
