"""Parameters, validation and unit conversion (docs/model.md §1, §3; paper Table I)."""

import math

import pytest

import bearing_app as ba
from bearing_app.dynamics.params import field_specs, is_close_params
from bearing_app.dynamics.units import accel_si, omega_to_rpm, rpm_to_omega, sampling_rate_hz, scales


def test_scales_of_the_6309():
    s = scales()
    assert s.x0 == 20e-6
    # ω0 = sqrt(K_b x0^(1/2) / m), F0 = K_b x0^(3/2), c0 = m ω0 (docs/model.md §3)
    assert s.omega0 == pytest.approx(math.sqrt(1.32e10 * math.sqrt(20e-6) / 11.96), rel=1e-15)
    assert s.omega0 == pytest.approx(2222, rel=1e-3)
    assert s.f0 == pytest.approx(1181, rel=1e-3)
    assert s.c0 == pytest.approx(26_570, rel=1e-4)
    assert s.a0 == pytest.approx(s.x0 * s.omega0 ** 2, rel=1e-15)


@pytest.mark.parametrize("ric, ric_um", [(0.05, 1.0), (2.5, 50.0), (0.75, 15.0), (2.1, 42.0)])
def test_table_I_clearance_pairs(ric, ric_um):
    op = ba.to_physical(ba.ModelParams(ric=ric))
    assert op.ric_um == ric_um
    assert ba.to_model(ba.OperatingPoint(ric_um=ric_um)).ric == ric


def test_table_I_eccentricity_pair():
    assert ba.to_physical(ba.ModelParams(ecc=0.1)).ecc_um == 2.0
    assert ba.to_model(ba.OperatingPoint(ecc_um=2.0)).ecc == 0.1


def test_table_I_damping_pairs():
    # Table I prints 265.7 N·s/m for 0.01; the exact product with m = 11.96 kg is 265.71.
    assert round(ba.to_physical(ba.ModelParams(c=0.01)).damping_ns_m, 1) == 265.7
    # 0.1: Table I prints 2657.0 (ten times the rounded 265.7); m·ω0·0.1 = 2657.1.
    assert ba.to_physical(ba.ModelParams(c=0.1)).damping_ns_m == pytest.approx(2657.0, abs=0.2)
    assert ba.to_model(ba.OperatingPoint(damping_ns_m=265.7)).c == pytest.approx(0.01, rel=1e-4)


def test_round_trip_model_physical_model():
    p = ba.ModelParams(omega=1.3, fx=0.07, fy=-0.02, ecc=0.3, ric=1.7, c=0.05, a_in=0.01,
                       n_in=7, a_out=0.02, n_out=11)
    assert is_close_params(ba.to_model(ba.to_physical(p)), p)


def test_speed_and_sampling_conversions():
    assert omega_to_rpm(rpm_to_omega(3000.0)) == pytest.approx(3000.0, rel=1e-14)
    # Δτ = 0.1 ↔ ω0/0.1 ≈ 22 kHz; Δτ = 0.01 ↔ 222 kHz
    assert sampling_rate_hz(0.1) == pytest.approx(22_217, rel=1e-3)
    assert sampling_rate_hz(0.01) == pytest.approx(222_167, rel=1e-3)
    assert accel_si(1.0) == pytest.approx(98.716, rel=1e-4)


@pytest.mark.parametrize("field, value, fragment", [
    ("ric", -0.1, "ModelParams.ric = -0.1 is outside the allowed range [0, 5]"),
    ("z", 2, "ModelParams.z = 2 is outside the allowed range [3, 64]"),
    ("gamma", 1.0, "ModelParams.gamma = 1 is outside the allowed range (0, 1)"),
    ("gamma", 0.0, "(0, 1)"),
    ("omega", float("nan"), "ModelParams.omega = nan must be finite"),
    ("fx", float("inf"), "ModelParams.fx = inf must be finite"),
    ("c", -1e-3, "ModelParams.c = -0.001 is outside"),
    ("n_in", 2.5, "ModelParams.n_in = 2.5 must be an integer"),
    ("ecc", "0.1", "must be a real number"),
])
def test_model_params_reject_bad_values(field, value, fragment):
    with pytest.raises(ValueError) as e:
        ba.ModelParams(**{field: value})
    assert fragment in str(e.value)


@pytest.mark.parametrize("field, value, fragment", [
    ("dt", 0.0, "SimConfig.dt = 0 is outside the allowed range [1e-06, 10]"),
    ("dt", -0.01, "SimConfig.dt"),
    ("n_samples", 99, "SimConfig.n_samples = 99 is outside the allowed range [100,"),
    ("rtol", 0.0, "SimConfig.rtol = 0 is outside"),
    ("atol", -1.0, "SimConfig.atol = -1 is outside"),
    ("t_transient", float("nan"), "SimConfig.t_transient = nan must be finite"),
    ("max_steps", 0, "SimConfig.max_steps = 0 is outside"),
])
def test_sim_config_rejects_bad_values(field, value, fragment):
    with pytest.raises(ValueError) as e:
        ba.SimConfig(**{field: value})
    assert fragment in str(e.value)


def test_physical_bounds_are_images_of_model_bounds():
    spec = field_specs(ba.OperatingPoint)["ric_um"]
    assert (spec.lo, spec.hi) == (0.0, 100.0)
    with pytest.raises(ValueError, match=r"OperatingPoint.ric_um = 120 is outside .* \(µm\)"):
        ba.OperatingPoint(ric_um=120.0)


def test_bearing_geometry_checked():
    with pytest.raises(ValueError, match="ball_diameter_mm"):
        ba.Bearing(ball_diameter_mm=80.0)
    assert ba.Bearing().gamma == ba.ModelParams().gamma


def test_to_physical_refuses_another_bearing():
    with pytest.raises(ValueError, match="do not describe this Bearing"):
        ba.to_physical(ba.ModelParams(z=9))


def test_replace_revalidates():
    p = ba.ModelParams()
    assert p.replace(ric=1.0).ric == 1.0
    with pytest.raises(ValueError, match="ric"):
        p.replace(ric=-1.0)


def test_from_dict_rejects_unknown_keys():
    with pytest.raises(ValueError, match="unknown parameter"):
        ba.ModelParams.from_dict({"ric": 0.5, "clearance": 1})
    assert ba.ModelParams.from_dict(ba.ModelParams().to_dict()) == ba.ModelParams()


def test_to_dict_is_dataclasses_asdict_so_cache_keys_do_not_move():
    import dataclasses
    for obj in (ba.ModelParams(ric=0.3), ba.SimConfig(), ba.Bearing()):
        d = obj.to_dict()
        assert d == dataclasses.asdict(obj) and list(d) == list(dataclasses.asdict(obj))
        assert all(isinstance(v, (int, float, str, bool)) for v in d.values())   # shallow is enough
