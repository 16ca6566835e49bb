"""``bearing-app warmup``: compile (or load from numba's cache) every kernel."""

from __future__ import annotations

import sys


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
    if not args.quiet:
        print(f"done in {sum(times.values()):.2f} s", file=sys.stderr)
    return 0
