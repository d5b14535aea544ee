"""Resolution (IEC 62047-20 5.6.3, 5.6.4) on staircases with known steps and noise."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.resolution import analyze_resolution, moving_average

# The simulated device: a rate loop that resolves the sensed rate to Q = 0.01 deg/s (its
# output is round(x / Q) * Q), then an output stage with a = 100 LSB/(deg/s), a zero-rate
# output of 50 LSB and white output noise added AFTER the quantiser (so noise does not dither
# the quantiser and the steps below Q / 2 really do not show in the mean).
Q_DPS = 0.01
A_LSB = 100.0
BIAS_LSB = 50.0
BASE_DPS = 10.0  # a multiple of Q: base rate reads exactly 10.00 deg/s
LSB = Device(output_unit="LSB", scale_factor=A_LSB, scale_factor_source="measured")

# The staircase base / base + d / base / base + d2 ... with these increments d (deg/s).
# Hand calculation of the quantised output change for each (5.6.3, 50 % rule):
#   d = 0.002, 0.004: round((10 + d)/0.01) = 1000 -> output change 0    -> response 0    (fails)
#   d = 0.006:        round(1000.6) = 1001      -> change 0.01 -> response 1.667 (qualifies)
#   d = 0.008:        1001 -> 0.01/0.008 = 1.25;  d = 0.01: 1; d = 0.02: 1; d = 0.05: 1
# (no d is an odd multiple of Q/2, so no rounding tie). Resolution = 0.006 deg/s.
INCREMENTS_DPS = (0.002, 0.004, 0.006, 0.008, 0.01, 0.02, 0.05)
EXPECTED_DPS = 0.006

FS_HZ = 100.0
STEP_S = 20.0
NOISE_DPS = 0.005  # rms per sample
# Filter 1 s and settling 1 s drop 199 of the 2000 samples of a step: each step level is a
# mean of 1801 filtered samples. The moving average's samples are correlated, but its mean
# over the step still averages about 1800 independent samples, so the difference of two step
# levels has sd about 0.005 * sqrt(2 / 1800) = 1.7e-4 deg/s. For d = 0.002 the response then
# has sd 0.083: the 0.5 threshold is 6 sd away; for d = 0.006 the response is 1.667 +/- 0.03.
SETTLE = Conditions(settle_time_s=1.0, resolution_filter_s=1.0)


def staircase(
    increments: tuple[float, ...], noise_dps: float, seed: int = 7
) -> dict[str, np.ndarray]:
    levels = [BASE_DPS]
    for d in increments:
        levels += [BASE_DPS + d, BASE_DPS]
    n_step = int(STEP_S * FS_HZ)
    rate = np.repeat(levels, n_step)
    t = np.arange(rate.size) / FS_HZ
    sensed = np.round(rate / Q_DPS) * Q_DPS
    rng = np.random.default_rng(seed)
    out = BIAS_LSB + A_LSB * (sensed + noise_dps * rng.standard_normal(rate.size))
    return {"t_s": t, "rate_dps": rate, "out": out}


def test_quantised_staircase_gives_the_first_step_that_resolves() -> None:
    res = analyze_resolution(**staircase(INCREMENTS_DPS, NOISE_DPS), conditions=SETTLE, device=LSB)
    (r,) = res.results
    assert (r.key, r.item, r.clause, r.unit, r.status) == (
        "resolution",
        "4.4.25",
        "5.6",
        "deg/s",
        "ok",
    )
    # The increments are set values: the result is one of them, exactly (10.006 - 10.0 is
    # 0.006000000000000227 in floating point; a datasheet limit of 0.006 must still pass).
    assert r.value == EXPECTED_DPS
    tested = {round(x["increment_dps"], 6): x for x in r.inputs["increments_tested"]}
    assert [tested[d]["qualifies"] for d in INCREMENTS_DPS] == [
        False,
        False,
        True,
        True,
        True,
        True,
        True,
    ]
    # Every increment is applied twice (up, then back down to the base).
    assert all(x["count"] == 2 for x in tested.values())
    # Responses of the hand calculation, within 5 sd (5 * 1.7e-4 / d) of the noise.
    assert_allclose(tested[0.006]["min_response"], 0.01 / 0.006, atol=5 * 1.7e-4 / 0.006)
    assert_allclose(tested[0.004]["min_response"], 0.0, atol=5 * 1.7e-4 / 0.004)
    assert "100 samples" in r.inputs["filter"]
    assert r.inputs["scale_factor"] == A_LSB
    assert r.inputs["bounded_by_smallest_tested"] is False
    s = res.series["resolution"]
    assert s.columns["increment_dps"].size == 2 * len(INCREMENTS_DPS)
    # The filtered noise within a step: white noise through a 100-sample moving average has
    # sd 0.005 / sqrt(100) = 5e-4 deg/s; the per-step sample sd of 1801 correlated values
    # scatters by about 10 % (18 independent windows).
    assert_allclose(np.median(s.columns["filtered_noise_dps"]), NOISE_DPS / 10, rtol=0.25)
    json.dumps(s.to_json())
    json.dumps(dict(r.inputs))


def test_in_band_noise_sets_the_minimum_resolution() -> None:
    rec = staircase(INCREMENTS_DPS, NOISE_DPS)
    # 5.6.3: Out,resolution = 0.006 <= Noise,RMS = 0.02 -> minimum resolution = 0.02 deg/s.
    res = analyze_resolution(**rec, conditions=SETTLE, device=LSB, in_band_noise_dps=0.02)
    (r,) = res.results
    assert_allclose(r.value, 0.02, rtol=1e-12)
    assert r.inputs["limited_by"] == "in-band noise"
    assert_allclose(r.inputs["out_resolution_dps"], EXPECTED_DPS, rtol=1e-9)
    # Out,resolution = 0.006 > Noise,RMS = 0.001 -> minimum resolution = 0.006 deg/s.
    res = analyze_resolution(**rec, conditions=SETTLE, device=LSB, in_band_noise_dps=0.001)
    assert_allclose(res.results[0].value, EXPECTED_DPS, rtol=1e-9)
    assert res.results[0].inputs["limited_by"] == "increment"


def test_noise_too_large_to_decide_is_inconclusive_not_a_lucky_number() -> None:
    # Same staircase, noise 0.2 deg/s rms: a step level (1900 steady samples) has standard
    # error 0.2 / sqrt(1900) = 4.6e-3 deg/s, a change 6.5e-3. The response to d = 0.004 is
    # then 0 +/- 1.6 and to d = 0.006 1.67 +/- 1.1: whether they pass 50 % is noise luck.
    rec = staircase(INCREMENTS_DPS, 0.2, seed=3)
    res = analyze_resolution(**rec, conditions=SETTLE, device=LSB)
    (r,) = res.results
    assert r.status == "inconclusive" and r.value is None
    assert "noise too large to decide" in (r.reason or "")
    u = res.series["resolution"].columns["response_u"]
    d = np.abs(res.series["resolution"].columns["increment_dps"])
    assert_allclose(u[np.isclose(d, 0.004)], 0.2 * np.sqrt(2 / 1900) / 0.004, rtol=0.1)


def test_filter_is_recorded_when_none_is_stated() -> None:
    res = analyze_resolution(
        **staircase(INCREMENTS_DPS, NOISE_DPS), conditions=Conditions(), device=LSB
    )
    (r,) = res.results
    assert_allclose(r.value, EXPECTED_DPS, rtol=1e-9)
    assert r.inputs["filter"].startswith("none stated")


def test_points_file_rule_smallest_increment_above_which_all_qualify() -> None:
    # One row per step, already averaged (no t): output in deg/s (unit scale factor).
    # Changes: +0.01 -> +0.008 (response 0.8, qualifies), back -0.01 -> -0.008 (0.8);
    # +0.02 -> +0.006 (0.3, fails), back -0.02 -> -0.006 (0.3); +0.05 -> +0.05 (1), back (1).
    # 0.01 qualifies by itself, but 0.02 above it does not: resolution = 0.05 deg/s.
    rate = [0.0, 0.01, 0.0, 0.02, 0.0, 0.05, 0.0]
    out = [0.0, 0.008, 0.0, 0.006, 0.0, 0.05, 0.0]
    res = analyze_resolution(rate_dps=rate, out=out, conditions=Conditions(), device=Device())
    (r,) = res.results
    assert_allclose(r.value, 0.05, rtol=1e-12)
    assert r.inputs["layout"] == "points"
    resp = res.series["resolution"].columns["response"]
    assert_allclose(resp, [0.8, 0.8, 0.3, 0.3, 1.0, 1.0], rtol=1e-9)


def test_points_file_repeated_rate_is_not_an_increment() -> None:
    # Rows 0 and 1 repeat 0 deg/s (no increment there); 0 -> 0.01 moves the output by 0.01.
    res = analyze_resolution(
        rate_dps=[0.0, 0.0, 0.01], out=[0.0, 0.001, 0.011], conditions=Conditions(), device=Device()
    )
    (r,) = res.results
    assert_allclose(r.value, 0.01, rtol=1e-12)
    assert r.inputs["bounded_by_smallest_tested"] is True
    assert res.series["resolution"].columns["increment_dps"].size == 1


def test_inconclusive_when_no_increment_moves_the_output() -> None:
    rec = staircase((0.002, 0.004), NOISE_DPS)
    res = analyze_resolution(**rec, conditions=SETTLE, device=LSB)
    (r,) = res.results
    assert r.status == "inconclusive" and r.value is None
    assert "0.004" in (r.reason or "")


def test_inconclusive_with_a_single_step() -> None:
    t = np.arange(300) / FS_HZ
    res = analyze_resolution(
        t_s=t, rate_dps=np.full(300, 1.0), out=np.full(300, 150.0), conditions=SETTLE, device=LSB
    )
    (r,) = res.results
    assert r.status == "inconclusive"
    assert "1 step(s)" in (r.reason or "")


def test_bad_input_names_the_parameter() -> None:
    rec = staircase((0.01,), NOISE_DPS)
    with pytest.raises(ValueError, match="scale_factor is required"):
        analyze_resolution(**rec, conditions=SETTLE, device=Device(output_unit="LSB"))
    with pytest.raises(ValueError, match="in_band_noise_dps"):
        analyze_resolution(**rec, conditions=SETTLE, device=LSB, in_band_noise_dps=-1.0)
    rec["out"][5] = np.nan
    with pytest.raises(ValueError, match="out must be finite; sample 5"):
        analyze_resolution(**rec, conditions=SETTLE, device=LSB)


def test_moving_average_by_hand() -> None:
    # Trailing mean of 3: (1+2+3)/3 = 2, (2+3+4)/3 = 3, (3+4+8)/3 = 5.
    assert_allclose(moving_average(np.array([1.0, 2, 3, 4, 8]), 3), [np.nan, np.nan, 2, 3, 5])
    assert_allclose(moving_average(np.array([1.0, 2]), 1), [1, 2])
    with pytest.raises(ValueError, match="k must be >= 1"):
        moving_average(np.array([1.0]), 0)


def test_ratiometric_output_is_normalised_before_the_steps_are_read() -> None:
    # An analogue ratiometric gyro (a = 0.0067 V/(deg/s), zero-rate output 2.5 V at VBASE =
    # 5 V) whose supply alternates 4.9 / 5.1 V from step to step: the raw output moves by
    # 2.5 V * 0.02 = 0.05 V (7.5 deg/s equivalent) with every step, far more than any rate
    # increment. (31): y = yRAW * VBASE / VSUPPLY restores the quantised staircase exactly.
    rec = staircase(INCREMENTS_DPS, NOISE_DPS)
    n_step = int(STEP_S * FS_HZ)
    vdd = np.repeat(np.resize([4.9, 5.1], 2 * len(INCREMENTS_DPS) + 1), n_step)
    sensed = (rec["out"] - BIAS_LSB) / A_LSB  # the quantised rate plus noise, deg/s
    raw = (2.5 + 0.0067 * sensed) * vdd / 5.0
    dev = Device(output_unit="V", scale_factor=0.0067, ratiometric=True)
    cond = Conditions(settle_time_s=1.0, resolution_filter_s=1.0, v_base_v=5.0)
    res = analyze_resolution(
        t_s=rec["t_s"], rate_dps=rec["rate_dps"], out=raw, vdd_v=vdd, conditions=cond, device=dev
    )
    (r,) = res.results
    assert r.value == EXPECTED_DPS
    assert r.inputs["ratiometric_normalisation"].startswith("y = yRAW * VBASE / Vsupply")
    # Without the supply column the supply's 0.05 V moves with every increment (up with the
    # rate, down with it back): every increment "responds" by about 7.5 / d, so the smallest
    # one tested, 0.002 deg/s, passes: a wrong resolution, and inputs say why.
    res = analyze_resolution(
        t_s=rec["t_s"], rate_dps=rec["rate_dps"], out=raw, conditions=cond, device=dev
    )
    assert res.results[0].value == 0.002
    assert "no vdd column" in res.results[0].inputs["ratiometric_normalisation"]
