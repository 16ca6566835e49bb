"""``panel serve --setup`` script: import the UI and warm every numba kernel before the first
session, so the first page and the first slider move don't pay for imports or compilation."""

import time

t0 = time.perf_counter()
from bearing_app.warmup import warm_up, without_numba_blas_probe  # noqa: E402

with without_numba_blas_probe():   # 0.3–0.4 s less of server start (see its docstring)
    import bearing_app.ui.app  # noqa: E402,F401  (panel, bokeh models, the kernels)
    warm_up()
print(f"bearing_app: UI imported and kernels warm in {time.perf_counter() - t0:.1f} s", flush=True)
