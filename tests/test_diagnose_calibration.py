"""The calibration of a diagnosis's posterior on its own reference
(bearing_app.study.calibration, docs/diagnose.md §3.1), on synthetic ensembles whose law is
known: fresh records drawn from that law, never seen by the calibration, check its claim."""

import numpy as np
import pytest

from bearing_app.study.cache import ResultCache
from bearing_app.study.calibration import TARGET, TEMPERS, Calibration, calibrate
from bearing_app.study.diagnosis import posterior_summary
from bearing_app.study.reference import Density, Reference

GRID = np.arange(1.0, 51.0, 1.0)
NAMES = ("a", "b", "c")


def _curves(r):
    return np.stack([0.1 * r, np.sin(r / 8.0), 0.02 * (r - 25.0) ** 2 / 10], axis=-1)


def _run(rng, r, k, sd, jump):
    """``k`` windows of one run at clearance ``r``: the curve, plus an offset common to the run
    and to all three quantifiers (``jump``: the run lands on another stretch of the motion),
    plus independent window scatter ``sd``."""
    offset = jump * rng.standard_normal() * np.array([1.0, -1.0, 1.0])
    return _curves(np.full(k, r)) + offset + sd * rng.standard_normal((k, 3))


def _reference(seed, jump, k=8, sd=0.15):
    rng = np.random.default_rng(seed)
    vals = np.stack([_run(rng, r, k, sd, jump) for r in GRID])
    return Reference(GRID, vals, NAMES, {"seed": seed, "jump": jump})


def _coverage(ref, lam, w=7, n=150, seed=99, jump=0.0):
    dens = Density(ref)
    rng = np.random.default_rng(seed)
    prior = np.full(GRID.size, 1 / GRID.size)
    hits = 0
    for _ in range(n):
        r = rng.uniform(5, 45)
        y = _run(rng, r, w, 0.15, jump)
        ll = dens.score(dens.standardise(y))[0]
        lo, hi = posterior_summary(GRID, lam * ll, prior)["interval_um"]
        hits += lo <= r <= hi
    return hits / n


def test_run_offsets_shared_by_the_measures_need_tempering_and_get_it():
    """Runs that jump together in all three quantifiers: the diagonal run-to-run variance
    counts one jump three times, so the untempered interval is too narrow on fresh records;
    the λ found on the reference's own runs brings fresh records' coverage near 90 %."""
    ref = _reference(seed=1, jump=0.2)
    cal = calibrate(ref, 7)
    assert cal.temper < 1.0 and cal.reached and cal.coverage >= TARGET
    assert cal.coverage_untempered < TARGET
    before, after = _coverage(ref, 1.0, jump=0.2), _coverage(ref, cal.temper, jump=0.2)
    assert before < 0.8 and after >= 0.8 and after > before + 0.1, (before, after, cal)


def test_an_exact_density_is_tempered_little():
    """Without run offsets the hierarchical Gaussian is the true law up to its estimates:
    the held-out runs need at most a mild temper, and fresh records stay covered."""
    ref = _reference(seed=2, jump=0.0)
    cal = calibrate(ref, 7)
    assert cal.temper >= 0.4, cal
    assert _coverage(ref, cal.temper) >= 0.8


def test_the_temper_is_the_largest_candidate_reaching_the_target():
    ref = _reference(seed=3, jump=0.2)
    cal = calibrate(ref, 7)
    k = TEMPERS.index(cal.temper)
    assert k > 0                      # tempered: the next larger candidate fell short
    # the next larger candidate's held-out coverage, recomputed by rebuilding it here
    from bearing_app.study import calibration as c
    hits = [c._held_out_hits(ref, i, 7, np.array([TEMPERS[k - 1], cal.temper]))
            for i in range(1, GRID.size - 1)]
    cov = np.mean(np.array([h for h in hits if h is not None]), axis=0)
    assert cov[0] < TARGET <= cov[1] and cov[1] == pytest.approx(cal.coverage)


def test_longer_records_than_the_reference_are_tempered_no_sharper_than_k_windows():
    cal = Calibration(0.3, 8, 0.9, 0.5, 98, True)
    assert cal.for_windows(5) == 0.3 and cal.for_windows(8) == 0.3
    assert cal.for_windows(32) == pytest.approx(0.3 * 8 / 32)


def test_the_calibration_is_cached_with_the_reference(tmp_path):
    ref = _reference(seed=4, jump=0.05)
    store = ResultCache(tmp_path)
    first = calibrate(ref, 7, store)
    again = calibrate(ref, 7, ResultCache(tmp_path))          # from disk
    assert again == first and first == calibrate(ref, 7)
    assert calibrate(ref, 99, store).windows == 8             # at most the reference's K
