"""Make the next start fast: compile (or load from numba's on-disk cache) every kernel, and
write the package's bytecode.

The app calls :func:`warm_up` at server start; ``bearing-app warmup`` calls it from the shell,
and ``bearing-app serve`` calls :func:`compile_bytecode` before it starts ``panel serve``.
"""

from __future__ import annotations

import contextlib
import importlib
import sys
import time
from pathlib import Path

# Each entry: module and the function in it that exercises its kernels on a tiny input.
_STEPS = [
    ("bearing_app.dynamics.damping", "_warm"),
    ("bearing_app.dynamics.integrator", "_warm"),
    ("bearing_app.recurrence.measures", "_warm"),
    ("bearing_app.recurrence.surrogates", "_warm"),
]

#: numba's BLAS probe imports this module (and with it all of scipy.linalg).
_BLAS_PROBE = "scipy.linalg.cython_blas"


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


def compile_bytecode() -> bool:
    """Write the ``.pyc`` files of the package where they are missing or stale.

    Python never writes them where ``PYTHONDONTWRITEBYTECODE`` is set (as on this project's CI
    machines), and then compiles the ~35 modules from source at every start: ~0.15 s of the
    server's start. Reading an existing ``.pyc`` is allowed there. Returns False if the package
    directory is not writable (nothing else happens then)."""
    import compileall

    try:
        # quiet=2: not even errors (a read-only install would print one per module)
        return bool(compileall.compile_dir(Path(__file__).parent, quiet=2))
    except OSError:
        return False


@contextlib.contextmanager
def without_numba_blas_probe():
    """Load numba without its BLAS probe; only for a process that loads our kernels and runs
    no other numba code (the app server: ``bearing_app/ui/_setup.py``).

    When numba first initialises its compiler it imports ``scipy.linalg.cython_blas`` to see
    whether ``np.dot`` and friends can be compiled. That import runs all of
    ``scipy.linalg``'s ``__init__`` (with SciPy 1.17 including an array-API shim that touches
    every NumPy submodule): 0.3–0.4 s of the server's start, for a capability none of our
    kernels uses (``tests/test_warmup.py`` compiles every kernel from scratch this way).
    Inside this block that import fails, so numba records "no BLAS" for the process; the
    marker is removed afterwards, so a later ``import scipy.linalg`` works as usual."""
    if "numba.np.arraymath" in sys.modules or _BLAS_PROBE in sys.modules:
        yield   # numba is initialised already, or SciPy's BLAS is loaded: nothing to save
        return
    sys.modules[_BLAS_PROBE] = None   # import → ModuleNotFoundError, parents not imported
    try:
        yield
    finally:
        if _BLAS_PROBE in sys.modules and sys.modules[_BLAS_PROBE] is None:
            del sys.modules[_BLAS_PROBE]
