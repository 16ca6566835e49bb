"""The structures each measure counts (recurrence.structures) against tests/naive.py, and the
measures recomputed from them: the picture of a measure and its number cannot disagree.

Seeded signals of tests/rqa_signals.py, both conventions, several m, τ, Theiler windows
(0: the LOI is a line, 3: a band of the plot is empty), lmin and vmin.
"""

import math
from collections import Counter

import numpy as np
import pytest

import bearing_app as ba
import naive
from bearing_app.recurrence.structures import (KINDS, line_segments, structure_of,
                                               triangle_sample)
from rqa_signals import SIGNALS


def _cases():
    rng = np.random.default_rng(2024)
    names = list(SIGNALS)
    return [dict(name=names[k % len(names)], n=int(rng.integers(60, 130)),
                 m=int(rng.integers(1, 5)), tau=int(rng.integers(1, 4)),
                 theiler=int((0, 1, 3)[k % 3]), convention=("crp", "pyunicorn")[k % 2],
                 lmin=int(rng.choice([1, 2, 3])), vmin=int(rng.choice([1, 2, 3])),
                 rate=float(rng.choice([0.05, 0.1, 0.2])))
            for k in range(12)]


CASES = _cases()
IDS = [f"{c['name']}-n{c['n']}-w{c['theiler']}-{c['convention']}" for c in CASES]


def _matrix(c):
    x = SIGNALS[c["name"]](c["n"])
    rec, _ = naive.rqa_recurrence_matrix(x, c["m"], c["tau"], rate=c["rate"],
                                         theiler=c["theiler"], convention=c["convention"])
    res = ba.rqa_from_matrix(rec, lmin=c["lmin"], vmin=c["vmin"], theiler=c["theiler"],
                             convention=c["convention"])
    return rec, res


def _triples(seg):
    return sorted(zip(seg.row.tolist(), seg.col.tolist(), seg.length.tolist()))


def _close(a, b):
    if math.isnan(b):
        return math.isnan(a)
    return abs(a - b) <= 1e-12 * max(1.0, abs(b))


def _entropy(lengths):
    counts = np.array(list(Counter(lengths.tolist()).values()), dtype=float)
    if counts.size == 0:
        return 0.0
    p = counts / counts.sum()
    return float(-(p * np.log(p)).sum())


@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_every_kind_equals_the_naive_structures(c):
    rec, res = _matrix(c)
    include_loi = c["convention"] == "crp"
    for kind in KINDS:
        for min_length in (1, 2, 4):
            got = _triples(line_segments(res.recurrence, kind, min_length))
            assert got == naive.rqa_line_segments(rec, kind, min_length, include_loi), \
                (kind, min_length)


@pytest.mark.parametrize("c", CASES, ids=IDS)
def test_the_measures_recomputed_from_the_structures(c):
    """Counting what is drawn gives the measure: DET = Σ lengths ≥ lmin / K and so on."""
    _, res = _matrix(c)
    rp, K = res.recurrence, res.recurrence.recurrence_count
    crp = c["convention"] == "crp"
    diag = line_segments(rp, "diagonal", c["lmin"])
    every_diag = line_segments(rp, "diagonal", 1)
    assert _close(diag.total / every_diag.total if every_diag.total else math.nan, res["DET"])
    assert _close(diag.total / len(diag) if len(diag) else 0.0, res["L"])
    assert _close(_entropy(diag.length), res["ENTR"])
    longest = every_diag.length.max(initial=0) if not crp else diag.length.max(initial=0)
    assert longest == res["Lmax"]
    vert = line_segments(rp, "vertical", c["vmin"])
    assert line_segments(rp, "vertical", 1).total == K          # every point on one line
    assert _close(vert.total / K if K else math.nan, res["LAM"])
    assert _close(vert.total / len(vert) if len(vert) else math.nan, res["TT"])
    gaps = line_segments(rp, "gaps", 1)
    assert _close(gaps.total / len(gaps) if len(gaps) else math.nan, res["T1"])
    if crp:
        restarts = line_segments(rp, "restarts", 1)
        assert _close(restarts.total / len(restarts) if len(restarts) else math.nan, res["T2"])
        d = line_segments(rp, "rpde", 1).length
        t_max = d.max(initial=0)
        rte = _entropy(d) / math.log(t_max) if t_max >= 3 else math.nan
        assert _close(rte, res["RTE"])
    else:
        white = line_segments(rp, "white", 1)
        assert _close(white.total / len(white) if len(white) else math.nan, res["T2"])
        assert _close(_entropy(white.length), res["RTE"])


def test_a_theiler_window_leaves_its_band_empty():
    x = SIGNALS["noisy_sine"](300)
    res = ba.rqa(x, m=3, tau=2, theiler=5, lmin=2)
    for kind in ("diagonal", "vertical"):
        seg = line_segments(res.recurrence, kind, 1)
        assert len(seg) > 0
        step = (1, 1) if kind == "diagonal" else (1, 0)
        for r, c_, length in _triples(seg):
            for k in range(length):
                assert abs((r + k * step[0]) - (c_ + k * step[1])) >= 5
    diag = line_segments(res.recurrence, "diagonal", 2)
    assert _close(diag.total / res.recurrence.recurrence_count, res["DET"])


def test_the_app_sized_plot_counts_exactly():
    """N = 1500, the app's default size: the count and the lengths equal DET and LAM's."""
    x = SIGNALS["lorenz"](1520)
    res = ba.rqa(x, m=5, tau=5)
    K = res.recurrence.recurrence_count
    diag = line_segments(res.recurrence, "diagonal", 2)
    vert = line_segments(res.recurrence, "vertical", 2)
    assert diag.total / K == pytest.approx(res["DET"], rel=1e-12)
    assert vert.total / K == pytest.approx(res["LAM"], rel=1e-12)
    assert diag.length.max() == res["Lmax"] and vert.length.max() == res["Vmax"]


def test_triangle_sample_is_of_the_network():
    x = SIGNALS["two_tone"](120)
    rec, _ = naive.rqa_recurrence_matrix(x, 2, 3, rate=0.1)
    rp = ba.rqa_from_matrix(rec).recurrence
    t = triangle_sample(rp, 300, seed=4)
    assert len(t) == 300
    a = np.array(rec)
    np.fill_diagonal(a, 0)
    assert np.all(a[t.v, t.u] == 1) and np.all(a[t.v, t.w] == 1)
    assert np.all(t.u < t.w) and np.all(t.u != t.v) and np.all(t.w != t.v)
    assert np.array_equal(t.closed, a[t.u, t.w] == 1)
    assert t.closed.any() and not t.closed.all()
    again = triangle_sample(rp, 300, seed=4)
    assert np.array_equal(again.v, t.v) and np.array_equal(again.w, t.w)
    empty = ba.rqa_from_matrix(np.eye(5, dtype=int)).recurrence
    assert triangle_sample(empty, 10) is None


def test_what_each_measure_is_computed_from():
    assert [structure_of(m) for m in ba.MEASURES] == [
        "points", "diagonal", "diagonal", "diagonal", "diagonal", "vertical", "vertical",
        "vertical", "gaps", "restarts", "rpde", "triangles", "triangles"]
    assert structure_of("T2", "pyunicorn") == "white" == structure_of("RTE", "pyunicorn")


@pytest.mark.parametrize("call, message", [
    (lambda rp: line_segments(np.eye(4), "diagonal"), "recurrence = ndarray must be"),
    (lambda rp: line_segments(rp, "horizontal"), "kind = 'horizontal'"),
    (lambda rp: line_segments(rp, "vertical", 0), "min_length = 0"),
    (lambda rp: line_segments(rp, "vertical", 10**6), "min_length = 1000000"),
    (lambda rp: triangle_sample(rp, 0), "count = 0"),
    (lambda rp: triangle_sample(rp, 5, seed=-1), "seed = -1"),
    (lambda rp: structure_of("DETX"), "measure = 'DETX'"),
])
def test_bad_arguments_are_named(call, message):
    rp = ba.rqa(SIGNALS["sine"](80), m=2, tau=1).recurrence
    with pytest.raises(ValueError, match=message):
        call(rp)
