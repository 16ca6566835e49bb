"""ba.mystery_signal: a record at a hidden clearance, reproducible from its seed, sealed."""

import numpy as np
import pytest

import bearing_app as ba
from bearing_app.study.mystery import MYSTERY_RANGES, mystery_signal


def test_the_answer_is_sealed_until_revealed():
    m = mystery_signal(7, duration_s=0.05)
    assert "hidden" in repr(m.answer) and "ric_um" not in repr(m)
    truth = m.answer.reveal()
    assert f"{truth['ric_um']}" in repr(m.answer)
    for key in ("ric_um", "noise_rms_fraction", "t_transient"):
        lo, hi = MYSTERY_RANGES[key]
        assert lo <= truth[key] <= hi
    assert truth["law"] in ("constant", "stepped")


def test_same_seed_same_record_other_seed_other_record():
    a, b, c = (mystery_signal(s, duration_s=0.05) for s in (11, 11, 12))
    np.testing.assert_array_equal(a.signal, b.signal)
    assert a.answer.reveal() == b.answer.reveal() != c.answer.reveal()
    assert not a.signal.flags.writeable


def test_the_noise_free_record_is_the_simulation_at_the_revealed_truth():
    """Rebuilt independently from the revealed values with simulate and the unit scales."""
    m = mystery_signal(3, duration_s=0.05, noise=0.0)
    t = m.answer.reveal()
    s = ba.scales()
    op = ba.OperatingPoint(speed_rpm=m.speed_rpm, load_x_n=m.load_n, ric_um=t["ric_um"])
    p = ba.to_model(op, damping=t["law"])
    n = m.signal.size
    assert n == round(0.05 * 25600)
    tr = ba.simulate(p, ba.SimConfig(dt=s.omega0 / m.fs_hz, n_samples=n,
                                     t_transient=t["t_transient"]))
    np.testing.assert_allclose(m.signal, np.asarray(tr.ax) * s.a0, rtol=1e-15, atol=0)
    assert 6800 <= m.speed_rpm <= 8400 and m.speed_rpm % 10 == 0 and 100 <= m.load_n <= 140


def test_noise_level_is_the_drawn_fraction_of_the_rms():
    clean = mystery_signal(5, duration_s=0.2, noise=0.0).signal
    noisy = mystery_signal(5, duration_s=0.2, noise=0.1).signal
    resid = noisy - clean
    ratio = np.sqrt(np.mean(resid ** 2)) / np.sqrt(np.mean(clean ** 2))
    assert ratio == pytest.approx(0.1, rel=0.05)          # 5120 Gaussian samples: ±2 % sd
    assert abs(np.mean(resid)) < 4 * 0.1 * np.sqrt(np.mean(clean ** 2)) / np.sqrt(resid.size)


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="seed"):
        mystery_signal(-1)
    with pytest.raises(ValueError, match="fs_hz"):
        mystery_signal(1, fs_hz=0)
    with pytest.raises(ValueError, match="duration_s"):
        mystery_signal(1, duration_s=0)
