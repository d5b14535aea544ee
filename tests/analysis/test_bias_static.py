"""Bias family, static record (IEC 62047-20 5.3.4.1): nominal bias (24), initial variation (25)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis._earth_rate import OMEGA_E_DPS
from gyroqual.analysis.bias import analyze_static_bias
from gyroqual.analysis.conditions import Conditions, Device

# Hand cases are exact arithmetic on a few samples: only float rounding separates the values.
RTOL = 1e-10

# Hand record, 1 Hz, t = 0..9 s. Warm-up 2 s, data length 4 s: the window is t = 2, 3, 4, 5
# with y = 1, 2, 3, 4 deg/s; the samples around it are 50 so that a wrong window shows.
#   Out,ave = 2.5 deg/s; fewer than 20 samples -> white-noise u = std(ddof=1)/sqrt(4)
#   std([1, 2, 3, 4], ddof=1) = sqrt(5/3) -> u = sqrt(5/3)/2
#   latitude 30 deg, axis up: Earth rate = OMEGA sin(30 deg) = OMEGA/2 (guide erratum to (24))
T = np.arange(10.0)
Y_DPS = np.array([50, 50, 1, 2, 3, 4, 50, 50, 50, 50], dtype=float)
U_HAND = math.sqrt(5 / 3) / 2
COND = Conditions(warmup_time_s=2.0, data_length_s=4.0, latitude_deg=30.0, input_axis="up")


def test_nominal_bias_hand_case_in_dps() -> None:
    res = analyze_static_bias(t_s=T, out=Y_DPS, conditions=COND, device=Device())
    nb = res.result("nominal_bias")
    assert nb.status == "ok"
    assert (nb.item, nb.clause, nb.unit) == ("4.4.10", "5.3.3.1", "deg/s")
    assert_allclose(nb.value, 2.5 - OMEGA_E_DPS / 2, rtol=RTOL)
    assert_allclose(nb.uncertainty, U_HAND, rtol=RTOL)
    # The inputs name the Earth-rate formula used (physical one) and the printed one.
    assert "sin(lat)" in nb.inputs["earth_rate_formula"]
    assert "cos(lat)" in nb.inputs["earth_rate_standard_formula"]
    assert nb.inputs["earth_rate_subtracted"] is True
    assert nb.inputs["n_samples"] == 4
    assert nb.inputs["out_ave"] == 2.5
    json.dumps(nb.inputs)
    # No nominal_bias on the device: (25) cannot be formed.
    ibv = res.result("initial_bias_variation")
    assert ibv.status == "inconclusive"
    assert "nominal_bias" in (ibv.reason or "")


def test_lsb_output_is_reported_in_lsb_and_converted_for_25() -> None:
    # out = 100 + 10 * y LSB with a = 10 LSB/(deg/s): Out,ave = 100 + 25 = 125 LSB.
    # (24) in output units: 125 - 10 * OMEGA/2 LSB; in deg/s (inputs): 12.5 - OMEGA/2.
    # (25): Out,typ = 120 LSB / 10 = 12 deg/s -> 12.5 - OMEGA/2 - 12 = 0.5 - OMEGA/2 deg/s,
    # with u = (10 * U_HAND) / 10 = U_HAND.
    device = Device(output_unit="LSB", scale_factor=10.0, nominal_bias=120.0)
    res = analyze_static_bias(t_s=T, out=100 + 10 * Y_DPS, conditions=COND, device=device)
    nb = res.result("nominal_bias")
    assert nb.unit == "LSB"
    assert_allclose(nb.value, 125 - 10 * OMEGA_E_DPS / 2, rtol=RTOL)
    assert_allclose(nb.uncertainty, 10 * U_HAND, rtol=RTOL)
    assert_allclose(nb.inputs["nominal_bias_dps"], 12.5 - OMEGA_E_DPS / 2, rtol=RTOL)
    assert nb.inputs["scale_factor"] == 10.0
    ibv = res.result("initial_bias_variation")
    assert ibv.status == "ok"
    assert (ibv.item, ibv.clause, ibv.unit) == ("4.4.11", "5.3.3.2", "deg/s")
    assert_allclose(ibv.value, 0.5 - OMEGA_E_DPS / 2, rtol=RTOL)
    assert_allclose(ibv.uncertainty, U_HAND, rtol=RTOL)
    assert ibv.inputs["out_typ_dps"] == 12.0


def test_v_output_without_scale_factor_is_not_guessed() -> None:
    # 2.5 V + y mV: Out,ave = 2.5025 V, reported in V, Earth rate not subtracted (no a).
    device = Device(output_unit="V", nominal_bias=2.5)
    res = analyze_static_bias(t_s=T, out=2.5 + 1e-3 * Y_DPS, conditions=COND, device=device)
    nb = res.result("nominal_bias")
    assert nb.status == "ok"
    assert nb.unit == "V"
    assert_allclose(nb.value, 2.5025, rtol=RTOL)
    assert nb.inputs["earth_rate_subtracted"] is False
    assert nb.inputs["nominal_bias_dps"] is None
    ibv = res.result("initial_bias_variation")
    assert ibv.status == "inconclusive"
    assert "scale_factor" in (ibv.reason or "")


def test_without_latitude_the_earth_rate_goes_into_the_uncertainty() -> None:
    # Nothing subtracted; u = sqrt(U_HAND^2 + (OMEGA/sqrt(3))^2) (rectangular, half-width OMEGA).
    cond = Conditions(warmup_time_s=2.0, data_length_s=4.0)
    nb = analyze_static_bias(t_s=T, out=Y_DPS, conditions=cond, device=Device()).result(
        "nominal_bias"
    )
    assert nb.status == "ok"
    assert_allclose(nb.value, 2.5, rtol=RTOL)
    assert_allclose(nb.uncertainty, math.sqrt(U_HAND**2 + OMEGA_E_DPS**2 / 3), rtol=RTOL)
    assert nb.inputs["earth_rate_subtracted"] is False
    assert nb.inputs["earth_rate_formula"].startswith("none")


def test_horizontal_axis_east_has_no_earth_rate() -> None:
    # cos(az = 90 deg) = 0: the horizontal component vanishes (5.3.4.4 b: "facing east").
    cond = Conditions(
        warmup_time_s=2.0,
        data_length_s=4.0,
        latitude_deg=52.0,
        input_axis="horizontal",
        azimuth_deg=90.0,
    )
    nb = analyze_static_bias(t_s=T, out=Y_DPS, conditions=cond, device=Device()).result(
        "nominal_bias"
    )
    assert_allclose(nb.value, 2.5, atol=1e-15)
    assert "cos(lat)*cos(az)" in nb.inputs["earth_rate_formula"]


def test_horizontal_axis_without_azimuth_names_the_field() -> None:
    cond = Conditions(latitude_deg=52.0, input_axis="horizontal")
    with pytest.raises(ValueError, match="azimuth_deg"):
        analyze_static_bias(t_s=T, out=Y_DPS, conditions=cond, device=Device())


def test_short_record_white_uncertainty_hand_case() -> None:
    # 10 samples (below the 32 the Allan-based estimate needs) holding 0..9: mean 4.5,
    # std (ddof=1) = sqrt(82.5/9); u = that / sqrt(10), plus the Earth-rate rectangle.
    y = np.arange(10.0)
    t = np.arange(10.0)
    nb = analyze_static_bias(t_s=t, out=y, conditions=Conditions(), device=Device()).result(
        "nominal_bias"
    )
    assert_allclose(nb.value, 4.5, rtol=RTOL)
    u_white = math.sqrt(82.5 / 9) / math.sqrt(10)
    assert_allclose(nb.uncertainty, math.sqrt(u_white**2 + OMEGA_E_DPS**2 / 3), rtol=RTOL)
    assert nb.inputs["uncertainty_method"].startswith("white noise")


def test_record_shorter_than_warmup_plus_data_length_is_inconclusive() -> None:
    # Window from 2 s asks for 100 s, the record has 8 s after warm-up (t = 2..9): the value
    # over what is there is kept (mean of 1, 2, 3, 4, 50, 50, 50, 50 = 26.25) but not ok.
    cond = Conditions(warmup_time_s=2.0, data_length_s=100.0)
    device = Device(nominal_bias=0.0)
    res = analyze_static_bias(t_s=T, out=Y_DPS, conditions=cond, device=device)
    nb = res.result("nominal_bias")
    assert nb.status == "inconclusive"
    assert "data_length_s" in (nb.reason or "")
    assert_allclose(nb.value, 26.25, rtol=RTOL)
    assert res.result("initial_bias_variation").status == "inconclusive"


def test_warmup_longer_than_record_is_inconclusive_without_value() -> None:
    res = analyze_static_bias(
        t_s=T, out=Y_DPS, conditions=Conditions(warmup_time_s=60.0), device=Device()
    )
    nb = res.result("nominal_bias")
    assert nb.status == "inconclusive" and nb.value is None
    assert "warm-up" in (nb.reason or "")


@pytest.mark.parametrize(
    ("t", "y", "match"),
    [
        (np.array([0.0, 1.0, 1.0, 2.0]), np.zeros(4), "t_s must be strictly increasing; row 2"),
        (np.arange(4.0), np.array([0.0, np.nan, 0.0, 0.0]), "out must be finite; row 1"),
        (np.arange(4.0), np.zeros(3), "out must have the shape of t_s"),
    ],
)
def test_bad_input_names_the_array_and_row(t: np.ndarray, y: np.ndarray, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        analyze_static_bias(t_s=t, out=y, conditions=Conditions(), device=Device())


def test_noisy_static_record_recovers_the_bias() -> None:
    # Truth: V output, Z = 2.5 V, a = 6.7 mV/(deg/s), bias beyond Z 0.15 deg/s, white rate
    # noise sigma = 0.05 deg/s per sample at 100 Hz, 20 min after 60 s warm-up, site at
    # 45 deg N with the axis up (Earth rate OMEGA sin 45 adds to the output).
    # Standard error of the mean over n = 120000 samples: 0.05/sqrt(n) = 1.44e-4 deg/s;
    # the test allows 5 of them. The batch-means u estimates it with 9 degrees of freedom
    # (relative spread about 1/sqrt(18) = 24 %): allowed within a factor 0.4..1.8.
    rng = np.random.default_rng(20261216)
    fs, warm, length = 100.0, 60.0, 1200.0
    t = np.arange(int((warm + length) * fs)) / fs
    a, z, b, sigma = 6.7e-3, 2.5, 0.15, 0.05
    earth = OMEGA_E_DPS * math.sin(math.radians(45.0))
    w = b + earth + sigma * rng.standard_normal(t.size)
    w[t < warm] += 3.0  # warm-up transient that must be dropped
    y = z + a * w
    cond = Conditions(warmup_time_s=warm, data_length_s=length, latitude_deg=45.0, input_axis="up")
    device = Device(output_unit="V", scale_factor=a, nominal_bias=z)
    res = analyze_static_bias(t_s=t, out=y, conditions=cond, device=device)
    se = sigma / math.sqrt(length * fs)
    nb, ibv = res.result("nominal_bias"), res.result("initial_bias_variation")
    assert nb.status == ibv.status == "ok"
    assert abs(nb.value - (z + a * b)) < 5 * a * se  # type: ignore[operator]
    assert abs(ibv.value - b) < 5 * se  # type: ignore[operator]
    assert 0.4 * se < ibv.uncertainty < 1.8 * se  # type: ignore[operator]


def test_dps_output_with_a_measured_scale_factor_is_divided_by_it() -> None:
    # A deg/s part whose measured scale factor is 1.25 (deg/s)/(deg/s): Out,ave = 2.5 in
    # output deg/s -> 2.5 / 1.25 = 2 deg/s of rate; (25) against Out,typ = 1.5 / 1.25 = 1.2:
    # 2 - OMEGA/2 - 1.2 = 0.8 - OMEGA/2 deg/s. nominal_bias stays in the output unit:
    # 2.5 - 1.25 * OMEGA/2.
    device = Device(scale_factor=1.25, scale_factor_source="measured", nominal_bias=1.5)
    res = analyze_static_bias(t_s=T, out=Y_DPS, conditions=COND, device=device)
    nb = res.result("nominal_bias")
    assert_allclose(nb.value, 2.5 - 1.25 * OMEGA_E_DPS / 2, rtol=RTOL)
    assert nb.inputs["scale_factor_source"] == "measured"
    assert_allclose(res.result("initial_bias_variation").value, 0.8 - OMEGA_E_DPS / 2, rtol=RTOL)
