"""Compile (or load from numba's on-disk cache) every kernel, so the first real call is fast.

The app calls :func:`warm_up` at server start; ``bearing-app warmup`` calls it from the shell.
"""

from __future__ import annotations

import importlib
import time

# Each entry: module and the function in it that exercises its kernels on a tiny input.
_STEPS = [
    ("bearing_app.damping", "_warm"),
    ("bearing_app.simulate", "_warm"),
    ("bearing_app.rqa", "_warm"),
]


def warm_up(verbose: bool = False) -> dict[str, float]:
    """Run every kernel once; return seconds per module (loading from cache takes milliseconds)."""
    times = {}
    for mod_name, fn_name in _STEPS:
        t0 = time.perf_counter()
        mod = importlib.import_module(mod_name)
        getattr(mod, fn_name)()
        times[mod_name] = time.perf_counter() - t0
        if verbose:
            print(f"  {mod_name:<28s} {times[mod_name] * 1e3:8.1f} ms")
    return times
