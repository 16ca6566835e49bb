"""Hand-drawn matrices with exact answers for every measure (RecurrenceAnalysis.jl style).

Every expected value below was counted by hand from the drawn matrix (the counts are written
next to them) and is given as an exact Fraction, or as an entropy −Σ p ln p of hand-counted
probabilities. Nothing here is produced by the code under test.
"""

import math
from fractions import Fraction as F

import numpy as np
import pytest

import bearing_app as ba

NAN = math.nan


def H(*probs):
    """−Σ p ln p of hand-counted probabilities (Fractions that sum to 1)."""
    assert sum(probs) == 1
    return -sum(float(p) * math.log(float(p)) for p in probs)


def _m(rows):
    return np.array([[int(c) for c in r.split()] for r in rows], dtype=np.uint8)


# A: 6×6, zero diagonal. Upper-triangle recurrences: (0,1) (1,2) (2,3) (0,3) (0,4) (1,5).
A = _m(["0 1 0 1 1 0",
        "1 0 1 0 0 1",
        "0 1 0 1 0 0",
        "1 0 1 0 0 0",
        "1 0 0 0 0 0",
        "0 1 0 0 0 0"])
# K = 12; crp w = 1: (N − w)(N − w + 1) = 5·6 = 30.
# diagonals: k=1 → run of 3; k=3 → run of 1; k=4 → run of 2; mirrored: P(3)=P(2)=P(1)=2.
# columns (= rows): runs 1,2 | 1,1,1 | 1,1 | 1,1 | 1 | 1  → P(1)=10, P(2)=1.
# T1 gaps: col0 rows 1,3,4 → 2,1; col1 0,2,5 → 2,3; col2 1,3 → 2; col3 0,2 → 2 → 12/6.
# T2 restarts (run starts not in row 0): col0 1,3 → 2; col1 2,5 → 3; col2 1,3 → 2 → 7/3.
# RTE, diagonal set to 1: inner white runs col0 row 2 (d=2), col1 rows 3-4 (d=3),
#   col3 row 1 (d=2), col4 rows 1-3 (d=4), col5 rows 2-4 (d=4): p = 2/5, 1/5, 2/5; T_max = 4.
# network: no triangle; degrees 3,3,2,2,1,1 (Σk² = 28).
A_CRP = dict(RR=F(2, 5), DET=F(10, 12), L=F(10, 4), Lmax=3, ENTR=H(F(1, 2), F(1, 2)),
             LAM=F(2, 12), TT=F(2, 1), Vmax=2, T1=F(12, 6), T2=F(7, 3),
             RTE=H(F(2, 5), F(1, 5), F(2, 5)) / math.log(4), Clust=0, Trans=0)

# B: 5×5, zero diagonal. Upper: (0,1) (0,2) (1,2) (1,3) (2,3) (3,4). Triangles {0,1,2} {1,2,3}.
B = _m(["0 1 1 0 0",
        "1 0 1 1 0",
        "1 1 0 1 0",
        "0 1 1 0 1",
        "0 0 0 1 0"])
# K = 12; crp w = 1: 4·5 = 20. diagonals: k=1 → 4, k=2 → 2 (rows 0,1); P(4)=P(2)=2.
# columns: 2 | 1,2 | 2,1 | 2,1 | 1 → P(1)=4, P(2)=4.
# T1 gaps: col0 1; col1 2,1; col2 1,2; col3 1,2 → 10/7.   T2: only col3 restarts 1,4 → 3.
# RTE: with the diagonal set every white run touches a border → NaN.
# degrees 2,3,3,3,1; (A³)_vv = 2·triangles = 2,4,4,2,0 → tr = 12, Σk² = 32, Σk(k−1) = 20.
# C_v: 2/2, 4/6, 4/6, 2/6 (node 4 has k = 1).
B_CRP = dict(RR=F(12, 20), DET=F(12, 12), L=F(12, 4), Lmax=4, ENTR=H(F(1, 2), F(1, 2)),
             LAM=F(8, 12), TT=F(8, 4), Vmax=2, T1=F(10, 7), T2=F(3, 1), RTE=NAN,
             Clust=(F(1) + F(2, 3) + F(2, 3) + F(1, 3)) / 4, Trans=F(12, 32))
B_CRP_L3 = dict(B_CRP, DET=F(8, 12), L=F(8, 2), ENTR=0.0)           # lmin = 3: only the 4s

# B + I under "pyunicorn" (w = 1; the LOI stays): ΣR = 17, N² = 25.
# diagonals without the LOI: as B.  columns of B + I: 3 | 4 | 4 | 4 | 2 → P(2)=1, P(3)=1,
# P(4)=3, Σ v·P(v) = 17.  T1: every gap is 1 (12 gaps).  white runs (borders included):
# col0 2, col1 1, col2 1, col3 1, col4 3 → mean 8/5, p = 3/5 (1), 1/5 (2), 1/5 (3).
# Clust over all 5 nodes (C_4 = 0) = (8/3)/5; Trans = 12 / Σk(k−1) = 12/20.
BI_PYU = dict(RR=F(17, 25), DET=F(12, 12), L=F(12, 4), Lmax=4, ENTR=H(F(1, 2), F(1, 2)),
              LAM=F(17, 17), TT=F(17, 5), Vmax=4, T1=F(12, 12), T2=F(8, 5),
              RTE=H(F(3, 5), F(1, 5), F(1, 5)), Clust=F(8, 3) / 5, Trans=F(12, 20))
# B + I under "crp" with w = 0: the LOI is a line of length 5: P(5)=1, P(4)=2, P(2)=2.
# T2: no column has two restarts → NaN. Network as B (A = R^w with a zero diagonal).
BI_CRP_W0 = dict(RR=F(17, 25), DET=F(17, 17), L=F(17, 5), Lmax=5,
                 ENTR=H(F(1, 5), F(2, 5), F(2, 5)), LAM=F(17, 17), TT=F(17, 5), Vmax=4,
                 T1=F(12, 12), T2=NAN, RTE=NAN, Clust=B_CRP["Clust"], Trans=F(12, 32))

# D: 8×8 of ones with a Theiler window w = 2 ("crp"): R^w_ij = [|i − j| ≥ 2].
D = np.ones((8, 8), dtype=np.uint8)
# K = 2(6+5+4+3+2+1) = 42 = (8 − 2)(8 − 2 + 1). Diagonals k = 2..7: lengths 6..1, twice each.
# columns: 6 | 5 | 1,4 | 2,3 | 3,2 | 4,1 | 5 | 6 → P(1..6) = 2 each.
# T1 gap sums/counts per column: 5/5, 4/4, 7/4, 7/4, 7/4, 7/4, 4/4, 5/5 → 46/34.
# T2: no column restarts twice → NaN.  RTE: every inner white run has d = 2 → T_max < 3 → NaN.
# (A³)_vv by hand: 20, 12, 14, 14, 14, 14, 12, 20 (tr 120); degrees 6,5,5,5,5,5,5,6 (Σk² 222);
# C_v = 20/30, 12/20, 14/20 ×4, 12/20, 20/30.
D_CRP_W2 = dict(RR=F(42, 42), DET=F(40, 42), L=F(40, 10), Lmax=6,
                ENTR=H(*[F(1, 5)] * 5), LAM=F(40, 42), TT=F(40, 10), Vmax=6, T1=F(46, 34),
                T2=NAN, RTE=NAN,
                Clust=(2 * F(20, 30) + 2 * F(12, 20) + 4 * F(14, 20)) / 8, Trans=F(120, 222))

# Z: 5×5 zeros. I5: the 5×5 identity.
Z = np.zeros((5, 5), dtype=np.uint8)
I5 = np.eye(5, dtype=np.uint8)
Z_CRP = dict(RR=0, DET=NAN, L=0, Lmax=0, ENTR=0.0, LAM=NAN, TT=NAN, Vmax=0, T1=NAN, T2=NAN,
             RTE=NAN, Clust=NAN, Trans=NAN)
# pyunicorn: every column is one white line of length 5; all C_v = 0.
Z_PYU = dict(Z_CRP, T2=F(5), RTE=0.0, Clust=0)
# I5 under pyunicorn: no off-LOI line (DET = 0/0); 5 vertical lines of length 1 (LAM = 0/5,
# Vmax = 1: pyunicorn's longest line of any length). White runs: 4 | 1,3 | 2,2 | 3,1 | 4 →
# mean 20/8, four lengths twice each.
I5_PYU = dict(RR=F(5, 25), DET=NAN, L=0, Lmax=0, ENTR=0.0, LAM=F(0, 5), TT=NAN, Vmax=1,
              T1=NAN, T2=F(20, 8), RTE=H(*[F(1, 4)] * 4), Clust=0, Trans=NAN)
# I5 under crp with w = 0: the LOI is one line of length 5; no vertical line ≥ 2 → Vmax = 0.
I5_CRP_W0 = dict(RR=F(5, 25), DET=F(5, 5), L=F(5), Lmax=5, ENTR=0.0, LAM=F(0, 5), TT=NAN,
                 Vmax=0, T1=NAN, T2=NAN, RTE=NAN, Clust=NAN, Trans=NAN)

CASES = {
    "A-crp": (A, dict(theiler=1), A_CRP),
    "B-crp": (B, dict(theiler=1), B_CRP),
    "B-crp-lmin3": (B, dict(theiler=1, lmin=3), B_CRP_L3),
    "B+I-pyunicorn": (B + I5, dict(theiler=1, convention="pyunicorn"), BI_PYU),
    "B+I-crp-w0": (B + I5, dict(theiler=0), BI_CRP_W0),
    "B+I-crp-w1-is-B": (B + I5, dict(theiler=1), B_CRP),     # w = 1 removes the LOI
    "D-crp-w2": (D, dict(theiler=2), D_CRP_W2),
    "zeros-crp": (Z, dict(theiler=1), Z_CRP),
    "zeros-pyunicorn": (Z, dict(theiler=1, convention="pyunicorn"), Z_PYU),
    "identity-pyunicorn": (I5, dict(theiler=1, convention="pyunicorn"), I5_PYU),
    "identity-crp-w0": (I5, dict(theiler=0), I5_CRP_W0),
}


@pytest.mark.parametrize("name", list(CASES))
def test_hand_drawn_matrix(name):
    matrix, kwargs, expected = CASES[name]
    assert set(expected) == set(ba.MEASURES)
    got = ba.rqa_from_matrix(matrix, **kwargs)
    for key in ba.MEASURES:
        want = float(expected[key])
        if math.isnan(want):
            assert math.isnan(got[key]), (key, got[key])
        else:
            assert got[key] == pytest.approx(want, rel=1e-14, abs=1e-15), key


def test_bool_input_and_theiler_band_clearing():
    """D given as bool with w = 2 equals the same matrix with the band already cleared."""
    band = np.abs(np.subtract.outer(np.arange(8), np.arange(8))) >= 2
    a = ba.rqa_from_matrix(D.astype(bool), theiler=2)
    b = ba.rqa_from_matrix(band, theiler=2)
    assert a.to_dict() == pytest.approx(b.to_dict(), nan_ok=True)
    assert np.array_equal(a.recurrence.matrix, band)
