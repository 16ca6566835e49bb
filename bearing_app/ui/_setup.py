"""``panel serve --setup`` script: import the UI and warm every numba kernel before the first
session, so the first page and the first slider move don't pay for imports or compilation."""

import time

t0 = time.perf_counter()
from bearing_app.warmup import warm_up, without_numba_blas_probe  # noqa: E402

# numba initialises its compiler when the first kernel loads (here, _bitset's): without the
# BLAS probe that is 0.3–0.4 s sooner (see the docstring). Only that is inside the block, so an
# import of scipy.linalg elsewhere would still work.
with without_numba_blas_probe():
    import bearing_app.recurrence._bitset  # noqa: E402,F401
import bearing_app.ui.app  # noqa: E402,F401  (panel, bokeh models, the other kernels)

warm_up()
# Ctrl-C: the sweeps stop at their next piece instead of finishing first
from bearing_app._priority import stop_at_exit  # noqa: E402

stop_at_exit()
print(f"bearing_app: UI imported and kernels warm in {time.perf_counter() - t0:.1f} s", flush=True)
