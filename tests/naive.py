"""Slow, obviously-correct references (in the style of stumpy's tests/naive.py).

Each function transcribes a formula of docs/model.md or docs/rqa.md as directly as
possible, in plain Python/NumPy, with no attempt at speed. The kernels must equal these.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

# ----------------------------------------------------------------------------------------------
# The bearing model (docs/model.md §3), written straight from the equations.
# ----------------------------------------------------------------------------------------------


def model_rhs(t, s, p):
    """d/dτ (X, Y, X′, Y′) with per-ball trig exactly as printed in docs/model.md §3
    (clearance ric + ric_rate·τ)."""
    X, Y, VX, VY = s
    wc = 0.5 * p.omega * (1.0 - p.gamma)
    fx_c = fy_c = 0.0
    for i in range(1, p.z + 1):
        psi = 2.0 * math.pi * (i - 1) / p.z + wc * t
        delta = (X * math.cos(psi) + Y * math.sin(psi) - (p.ric + p.ric_rate * t)
                 - p.a_in * math.sin(p.n_in * (psi - p.omega * t))
                 - p.a_out * math.sin(p.n_out * psi))
        q = max(delta, 0.0) ** 1.5
        fx_c += q * math.cos(psi)
        fy_c += q * math.sin(psi)
    ax = p.fx + p.ecc * p.omega ** 2 * math.cos(p.omega * t) - fx_c - p.c * VX
    ay = p.fy + p.ecc * p.omega ** 2 * math.sin(p.omega * t) - fy_c - p.c * VY
    return [VX, VY, ax, ay]


def reference_trajectory(p, t_transient, dt, n, rtol=1e-12, atol=1e-14, method="DOP853"):
    """scipy solve_ivp on :func:`model_rhs`; returns t, state (4, n) and X″, Y″ at the samples."""
    t_eval = t_transient + np.arange(n) * dt
    sol = solve_ivp(model_rhs, (0.0, t_eval[-1]), [0.0, 0.0, 0.0, 0.0], method=method,
                    t_eval=t_eval, rtol=rtol, atol=atol, args=(p,))
    assert sol.success, sol.message
    acc = np.array([model_rhs(t, sol.y[:, k], p)[2:] for k, t in enumerate(sol.t)]).T
    return sol.t, sol.y, acc[0], acc[1]


def contact_count(p, t, X, Y):
    """Number of balls with δ̃_i > 0."""
    wc = 0.5 * p.omega * (1.0 - p.gamma)
    n = 0
    for i in range(1, p.z + 1):
        psi = 2.0 * math.pi * (i - 1) / p.z + wc * t
        delta = (X * math.cos(psi) + Y * math.sin(psi) - (p.ric + p.ric_rate * t)
                 - p.a_in * math.sin(p.n_in * (psi - p.omega * t))
                 - p.a_out * math.sin(p.n_out * psi))
        n += delta > 0.0
    return n


# ----------------------------------------------------------------------------------------------
# Recurrence analysis (docs/rqa.md)
# ----------------------------------------------------------------------------------------------
#
# Each function below is a literal transcription of one rule of docs/rqa.md (section numbers in the
# docstrings), written with plain loops over a dense 0/1 matrix so that it is easy to check by
# eye. The two conventions are spelled out as explicit branches on the name ("crp" or
# "pyunicorn"), independently of bearing_app.recurrence.conventions.


def rqa_zscore(x, ddof):
    """(x − mean)/std with mean = fsum(x)/n, std = sqrt(fsum((x − mean)²)/(n − ddof))."""
    n = len(x)
    mean = math.fsum(float(v) for v in x) / n
    devs = [float(v) - mean for v in x]
    std = math.sqrt(math.fsum(d * d for d in devs) / (n - ddof))
    return np.array([d / std for d in devs])


def rqa_embed(x, m, tau):
    """v_i = (x_i, x_{i+τ}, …, x_{i+(m−1)τ}), i = 0..N−1, N = n − (m−1)τ (docs/rqa.md §1)."""
    n_vec = len(x) - (m - 1) * tau
    return np.array([[float(x[i + k * tau]) for k in range(m)] for i in range(n_vec)])


def rqa_distance(u, v, metric):
    """‖u − v‖: a sequential loop over the coordinates, then sqrt for the Euclidean norm."""
    s = 0.0
    for a, b in zip(u, v):
        d = abs(float(a) - float(b))
        if metric == "euclidean":
            s += d * d
        elif metric == "manhattan":
            s += d
        elif metric == "max":
            s = max(s, d)
        else:
            raise ValueError(metric)
    return math.sqrt(s) if metric == "euclidean" else s


def rqa_distance_matrix(emb, metric):
    n = len(emb)
    dist = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            dist[i, j] = rqa_distance(emb[i], emb[j], metric)
    return dist


def rqa_recurrence_matrix(x, m, tau, *, eps=None, rate=None, metric="euclidean", theiler=1,
                          convention="crp", normalize=None):
    """R^w and the ε used, by a full sort of the distances (docs/rqa.md §1, §3).

    crp: z-score with the sample std (MATLAB's std, as crqa does); fixed ε: d < ε; fixed rate q:
    ε = the ⌈q·M⌉-th smallest of the distances of the M pairs i < j with j − i ≥ w (i ≤ j when
    w = 0), and d ≤ ε; R^w_ij = 0 where |i − j| < w.
    pyunicorn: z-score with the population std if asked; fixed ε: d < ε; fixed rate q:
    ε = sorted(all N² distances)[int(q·(N² − 1))], d < ε; the band 0 < |i − j| < w is cleared,
    the line of identity is kept.
    """
    assert (eps is None) != (rate is None)
    if normalize is None:
        normalize = convention == "crp"
    x = np.asarray(x, dtype=float)
    if normalize:
        x = rqa_zscore(x, 1 if convention == "crp" else 0)
    emb = rqa_embed(x, m, tau)
    n = len(emb)
    dist = rqa_distance_matrix(emb, metric)
    if eps is not None:
        rec = dist < eps
    elif convention == "crp":
        pairs = [dist[i, j] for i in range(n) for j in range(n) if j >= i and j - i >= theiler]
        assert len(pairs) == (n - theiler) * (n - theiler + 1) // 2
        k = math.ceil(rate * len(pairs))
        eps = sorted(pairs)[k - 1]
        rec = dist <= eps
    else:
        flat = sorted(dist.ravel())
        eps = flat[int(rate * (n * n - 1))]
        rec = dist < eps
    rec = rec.astype(np.int64)
    for i in range(n):
        for j in range(n):
            if abs(i - j) < theiler and (convention == "crp" or i != j):
                rec[i, j] = 0
    return rec, float(eps)


def rqa_runs(cells, value=1):
    """Lengths of the maximal runs of ``value`` in a sequence of 0/1 cells."""
    runs, k = [], 0
    for c in cells:
        if c == value:
            k += 1
        elif k:
            runs.append(k)
            k = 0
    if k:
        runs.append(k)
    return runs


def rqa_diagonal_lines(rec, include_loi):
    """{l: P(l)}: diagonal lines of every offset j − i (both triangles), the LOI if asked."""
    n = len(rec)
    hist = {}
    for k in range(-(n - 1), n):
        if k == 0 and not include_loi:
            continue
        cells = [rec[i, i + k] for i in range(n) if 0 <= i + k < n]
        for length in rqa_runs(cells):
            hist[length] = hist.get(length, 0) + 1
    return hist


def rqa_vertical_lines(rec):
    """{v: P(v)}: maximal runs of 1 in each column."""
    hist = {}
    for j in range(len(rec)):
        for length in rqa_runs([rec[i, j] for i in range(len(rec))]):
            hist[length] = hist.get(length, 0) + 1
    return hist


def rqa_white_vertical_lines(rec):
    """{w: count}: maximal runs of 0 in each column, those touching the borders included."""
    hist = {}
    for j in range(len(rec)):
        for length in rqa_runs([rec[i, j] for i in range(len(rec))], value=0):
            hist[length] = hist.get(length, 0) + 1
    return hist


def _nan_ratio(num, den):
    return num / den if den else math.nan


def _entropy(counts):
    """−Σ p ln p of a histogram {value: count}; 0 for an empty histogram (an empty sum)."""
    total = sum(counts.values())
    return -sum((c / total) * math.log(c / total) for c in counts.values() if c)


def rqa_T1(rec):
    diffs = []
    for j in range(len(rec)):
        rows = [i for i in range(len(rec)) if rec[i, j]]
        diffs += [b - a for a, b in zip(rows, rows[1:])]
    return sum(diffs) / len(diffs) if diffs else math.nan


def rqa_T2_crp(rec):
    diffs = []
    n = len(rec)
    for j in range(n):
        starts = [i for i in range(1, n) if rec[i, j] == 1 and rec[i - 1, j] == 0]
        diffs += [b - a for a, b in zip(starts, starts[1:])]
    return sum(diffs) / len(diffs) if diffs else math.nan


def rqa_RTE_crp(rec):
    """docs/rqa.md §2 RTE: diagonal set to 1, inner white runs, d = length + 1, / ln T_max."""
    n = len(rec)
    r1 = rec.copy()
    for i in range(n):
        r1[i, i] = 1
    ds = {}
    for j in range(n):
        col = [r1[i, j] for i in range(n)]
        i = 0
        while i < n:
            if col[i] == 0:
                start = i
                while i < n and col[i] == 0:
                    i += 1
                end = i - 1
                if start > 0 and end < n - 1:
                    d = end - start + 2
                    ds[d] = ds.get(d, 0) + 1
            else:
                i += 1
    if not ds or max(ds) < 3:
        return math.nan
    return _entropy(ds) / math.log(max(ds))


def rqa_network(rec):
    """A = R with zero diagonal; (degrees k, diag(A³), ΣA², tr A³) with dense products."""
    a = np.array(rec, dtype=np.int64)
    np.fill_diagonal(a, 0)
    a2 = a @ a
    a3 = a2 @ a
    return a.sum(axis=0), np.diag(a3).copy(), int(a2.sum()), int(np.trace(a3))


def rqa_measures(rec, *, theiler=1, lmin=2, vmin=2, convention="crp"):
    """The 13 measures of docs/rqa.md §2 ("crp") or §3 ("pyunicorn") from R^w."""
    rec = np.asarray(rec, dtype=np.int64)
    n = len(rec)
    K = int(rec.sum())
    out = {}
    if convention == "crp":
        out["RR"] = K / ((n - theiler) * (n - theiler + 1)) if theiler >= 1 else K / n ** 2
        diag = rqa_diagonal_lines(rec, include_loi=True)
    else:
        out["RR"] = K / n ** 2
        diag = rqa_diagonal_lines(rec, include_loi=False)
    vert = rqa_vertical_lines(rec)

    long_d = {l: c for l, c in diag.items() if l >= lmin}
    long_v = {v: c for v, c in vert.items() if v >= vmin}
    out["DET"] = _nan_ratio(sum(l * c for l, c in long_d.items()),
                            sum(l * c for l, c in diag.items()))
    out["L"] = (sum(l * c for l, c in long_d.items()) / sum(long_d.values())) if long_d else 0.0
    if convention == "crp":
        out["Lmax"] = float(max(long_d, default=0))
    else:
        out["Lmax"] = float(max(diag, default=0))
    out["ENTR"] = _entropy(long_d)
    out["LAM"] = _nan_ratio(sum(v * c for v, c in long_v.items()),
                            sum(v * c for v, c in vert.items()))
    out["TT"] = _nan_ratio(sum(v * c for v, c in long_v.items()), sum(long_v.values()))
    if convention == "crp":
        out["Vmax"] = float(max(long_v, default=0))
    else:
        out["Vmax"] = float(max(vert, default=0))
    out["T1"] = rqa_T1(rec)
    if convention == "crp":
        out["T2"] = rqa_T2_crp(rec)
        out["RTE"] = rqa_RTE_crp(rec)
    else:
        white = rqa_white_vertical_lines(rec)
        out["T2"] = _nan_ratio(sum(w * c for w, c in white.items()), sum(white.values()))
        out["RTE"] = _entropy(white)
    k, a3, sum_a2, tr_a3 = rqa_network(rec)
    if convention == "crp":
        cv = [a3[v] / (k[v] * (k[v] - 1)) for v in range(n) if k[v] >= 2]
        out["Clust"] = sum(cv) / len(cv) if cv else math.nan
        out["Trans"] = _nan_ratio(tr_a3, sum_a2)
    else:
        cv = [a3[v] / (k[v] * (k[v] - 1)) if k[v] >= 2 else 0.0 for v in range(n)]
        out["Clust"] = sum(cv) / n
        out["Trans"] = _nan_ratio(tr_a3, int(sum(kv * (kv - 1) for kv in k)))
    order = ("RR", "DET", "L", "Lmax", "ENTR", "LAM", "TT", "Vmax", "T1", "T2", "RTE", "Clust",
             "Trans")
    return {key: float(out[key]) for key in order}


def rqa_line_segments(rec, kind, min_length=1, include_loi=True):
    """The structures of recurrence.structures.KINDS as a sorted list of (row, col, length),
    read off a dense 0/1 matrix cell by cell (docs/rqa.md §2, §3)."""
    rec = np.asarray(rec, dtype=np.int64)
    n = len(rec)
    out = []

    def runs(cells, value):
        """(first index, length) of each maximal run of ``value``."""
        found, start = [], None
        for k, c in enumerate(list(cells) + [1 - value]):
            if c == value and start is None:
                start = k
            elif c != value and start is not None:
                found.append((start, k - start))
                start = None
        return found

    if kind == "diagonal":
        for k in range(-(n - 1), n):
            if k == 0 and not include_loi:
                continue
            rows = [i for i in range(n) if 0 <= i + k < n]
            for first, length in runs([rec[i, i + k] for i in rows], 1):
                out.append((rows[first], rows[first] + k, length))
    for j in range(n if kind != "diagonal" else 0):
        col = [int(rec[i, j]) for i in range(n)]
        if kind == "vertical":
            out += [(r, j, length) for r, length in runs(col, 1)]
        elif kind == "gaps":                              # successive recurrent rows
            ones = [i for i in range(n) if col[i]]
            out += [(a, j, b - a) for a, b in zip(ones, ones[1:])]
        elif kind == "restarts":                          # run starts after a 0, not row 0
            starts = [i for i in range(1, n) if col[i] == 1 and col[i - 1] == 0]
            out += [(a, j, b - a) for a, b in zip(starts, starts[1:])]
        elif kind == "rpde":                              # LOI set, inner white runs, d = run + 1
            col[j] = 1
            out += [(r - 1, j, length + 1) for r, length in runs(col, 0)
                    if r > 0 and r + length < n]
        elif kind == "white":
            out += [(r, j, length) for r, length in runs(col, 0)]
    return sorted(t for t in out if t[2] >= min_length)


def rqa_pair_values(x, m, tau, metric, kmin):
    """(i, j, s) for all pairs j − i ≥ kmin, vectorised over pairs but with the same arithmetic as
    rqa_distance: a sequential loop over the coordinates (squared sum for the Euclidean norm,
    before the square root). For large N, where rqa_distance_matrix is too slow."""
    x = np.asarray(x, dtype=float)
    n_vec = len(x) - (m - 1) * tau
    i, j = np.triu_indices(n_vec, kmin)
    s = np.zeros(len(i))
    for c in range(m):
        d = np.abs(x[i + c * tau] - x[j + c * tau])
        if metric == "euclidean":
            s = s + d * d
        elif metric == "manhattan":
            s = s + d
        else:
            s = np.maximum(s, d)
    return i, j, s


# ----------------------------------------------------------------------------------------------
# One-way ANOVA (the share of variance between clearances), two passes, straight from the
# definitions: the grand mean first, then the sums of squares.
# ----------------------------------------------------------------------------------------------


def eta_squared(groups):
    """(η², F) of a one-way ANOVA: η² = SS_between / SS_total, F = (SS_b/(k−1)) / (SS_w/(N−k))."""
    values = [float(v) for g in groups for v in g]
    n, k = len(values), len(groups)
    grand = math.fsum(values) / n
    ss_total = math.fsum((v - grand) ** 2 for v in values)
    ss_between = 0.0
    ss_within = 0.0
    for g in groups:
        mean = math.fsum(float(v) for v in g) / len(g)
        ss_between += len(g) * (mean - grand) ** 2
        ss_within += math.fsum((float(v) - mean) ** 2 for v in g)
    f = (ss_between / (k - 1)) / (ss_within / (n - k))
    return ss_between / ss_total, f


# ----------------------------------------------------------------------------------------------
# iAAFT surrogates (Schreiber & Schmitz 1996), one surrogate at a time, full argsort each round
# (a stable one: equal values are ranked by position).
# ----------------------------------------------------------------------------------------------


def iaaft(x, n_surrogates, seed, max_iter):
    x = np.asarray(x, dtype=float)
    n = x.size
    xs, amp = np.sort(x), np.abs(np.fft.rfft(x))
    rng = np.random.default_rng(seed)
    start = np.argsort(rng.random((n_surrogates, n)), axis=1)
    out = np.empty((n_surrogates, n))
    for i in range(n_surrogates):
        order = start[i]
        s = np.empty(n)
        s[order] = xs
        for _ in range(max_iter):
            spec = np.fft.rfft(s)
            spec = amp * np.exp(1j * np.angle(spec))
            new = np.argsort(np.fft.irfft(spec, n), kind="stable")
            s = np.empty(n)
            s[new] = xs
            if np.array_equal(new, order):
                break
            order = new
        out[i] = s
    return out


def count_distinct(pts, tol):
    """Greedy distinct points within tol (max-norm), one comparison at a time."""
    reps = []
    for q in [list(map(float, p)) for p in pts]:
        if not any(max(abs(a - b) for a, b in zip(r, q)) <= tol for r in reps):
            reps.append(q)
    return len(reps)


def section_period(pts, tol, max_period):
    """The smallest n ≤ max_period, n ≤ len/2, with |p_(k+n) − p_k| ≤ tol (max-norm) for all k."""
    pts = [list(map(float, p)) for p in pts]
    for n in range(1, min(max_period, len(pts) // 2) + 1):
        if all(max(abs(a - b) for a, b in zip(pts[k + n], pts[k])) <= tol
               for k in range(len(pts) - n)):
            return n
    return 0
