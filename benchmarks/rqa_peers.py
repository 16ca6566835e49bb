"""Peer RQA tools timed on a given signal, run in their own interpreter (called by rqa.py).

rqa-analysis needs Python ≥ 3.12 and pyrqa an OpenCL runtime, so they live in a separate
environment (benchmarks/RESULTS.md says how it was set up); this script is started there by
``benchmarks/rqa.py --peer-python PATH`` and prints one JSON line per peer:
{"peer", "version", "times" (s, one per repeat), "values"} or {"peer", "error"}.

    PEER_PYTHON benchmarks/rqa_peers.py SIGNAL.npy M TAU EPS REPEAT [peer ...]

Both peers get the same series (already z-scored by the caller) and the same ε (the fixed-rate
ε of bearing_app's "crp" convention), Euclidean norm, Theiler window 1, lmin = vmin = 2.
"""

from __future__ import annotations

import json
import sys
import time
from importlib.metadata import version

import numpy as np


def _rqa_analysis(x, m, tau, eps):
    from rqa_analysis.utils import rqa_utils_cpp as cpp

    ds = cpp.rqa_dist(x, x, dim=m, lag=tau)
    _, rs, _, err = cpp.rqa_stats(ds["d"], rescale=0, rad=eps, diag_ignore=1, minl=2,
                                  rqa_mode="auto")
    if err:
        raise RuntimeError(f"rqa-analysis error code {err}")
    return {k: float(v) for k, v in rs.items() if isinstance(v, (int, float))}


def _pyrqa(x, m, tau, eps):
    from pyrqa.analysis_type import Classic
    from pyrqa.computation import RQAComputation
    from pyrqa.metric import EuclideanMetric
    from pyrqa.neighbourhood import FixedRadius
    from pyrqa.settings import Settings
    from pyrqa.time_series import TimeSeries

    settings = Settings(TimeSeries(x, embedding_dimension=m, time_delay=tau),
                        analysis_type=Classic, neighbourhood=FixedRadius(eps),
                        similarity_measure=EuclideanMetric, theiler_corrector=1)
    res = RQAComputation.create(settings, verbose=False).run()
    res.min_diagonal_line_length = 2
    res.min_vertical_line_length = 2
    return {"RR": float(res.recurrence_rate), "DET": float(res.determinism),
            "L": float(res.average_diagonal_line), "LAM": float(res.laminarity)}


PEERS = {"rqa-analysis": ("rqa-analysis", _rqa_analysis), "pyrqa": ("PyRQA", _pyrqa)}


def main(argv):
    path, m, tau, eps, repeat, *names = argv
    x = np.load(path)
    m, tau, eps, repeat = int(m), int(tau), float(eps), int(repeat)
    for name in names or list(PEERS):
        dist, fn = PEERS[name]
        try:
            values = fn(x, m, tau, eps)                 # warm (OpenCL kernels build here)
            times = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                fn(x, m, tau, eps)
                times.append(time.perf_counter() - t0)
            out = {"peer": name, "version": version(dist), "times": times, "values": values}
        except Exception as exc:                         # a peer that cannot run says why
            out = {"peer": name, "error": f"{type(exc).__name__}: {exc}"}
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
