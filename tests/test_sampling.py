"""A rate in kHz and a window in ms ↔ the model's Δτ and N (bearing_app.dynamics.sampling),
checked against the scales written out by hand (docs/model.md §3)."""

import math

import pytest

from bearing_app.dynamics.params import Bearing
from bearing_app.dynamics.sampling import from_model, from_rate


def _omega0(b=Bearing()):
    return math.sqrt(b.k_b * math.sqrt(b.x0_um * 1e-6) / b.mass_kg)


def test_the_default_grid_is_11_kHz_and_137_ms():
    s = from_model(0.2, 1520)
    assert s.rate_khz == pytest.approx(_omega0() / 0.2 / 1e3)
    assert 11.0 < s.rate_khz < 11.2 and s.window_ms == pytest.approx(1520 / s.rate_khz)


def test_both_ways_agree_and_follow_the_bearing():
    s = from_rate(25.6, 100.0)
    assert s.n_samples == 2560 and s.dt == pytest.approx(_omega0() / 25600.0)
    back = from_model(s.dt, s.n_samples)
    assert back.rate_khz == pytest.approx(25.6) and back.window_ms == pytest.approx(100.0)
    light = Bearing(mass_kg=3.0)
    assert from_rate(25.6, 100.0, light).dt == pytest.approx(_omega0(light) / 25600.0)
    assert "Δτ" in s.text() and "kHz" in s.text()


@pytest.mark.parametrize("kw, fragment", [
    ({"rate_khz": 0.0, "window_ms": 100.0}, "rate_khz"),
    ({"rate_khz": 0.1, "window_ms": 100.0}, "rate_khz = 0.1 kHz gives Δτ"),
    ({"rate_khz": 25.6, "window_ms": 1.0}, "window_ms = 1 ms"),
    ({"rate_khz": 25.6, "window_ms": -1.0}, "window_ms"),
])
def test_refusals_name_the_parameter(kw, fragment):
    with pytest.raises(ValueError, match=fragment):
        from_rate(**kw)
