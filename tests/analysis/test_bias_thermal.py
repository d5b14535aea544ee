"""Bias family, thermal loop (IEC 62047-20 5.3.4.4): temperature sensitivity and coefficient
(5.3.3.6), hysteresis (5.3.3.7) over TBASE-TMAX-TBASE-TMIN-TBASE."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.bias import analyze_thermal
from gyroqual.analysis.conditions import Conditions, Device

RTOL = 1e-10

# Hand loop, TBASE = 25 degC, step 10 degC (m = 2 per half range), TMAX 45, TMIN 5; 1 Hz.
# Each plateau: 20 samples at exactly its temperature; the first 5 (settle_time 5 s) and the
# 4 ramp samples between plateaus (strictly between the levels, beyond the 1 degC tolerance)
# carry output 99 so that a wrong window shows. Biases (deg/s) by plateau:
#   P0 25 start  0.00 | P1 35 up  0.12 | P2 45 up  0.25 | P3 35 down  0.08 | P4 25 down -0.03
#   P5 15 down -0.14  | P6  5 down -0.22 | P7 15 up -0.08 | P8 25 up  0.02
# 5.3.3.6 a, against P0 (the profile starts at TBASE): min -0.22 (at 5), max +0.25 (at 45).
# 5.3.3.7: |up - down| at 35: |0.12 - 0.08| = 0.04; at 25: |0.02 - (-0.03)| = 0.05;
#   at 15: |-0.08 - (-0.14)| = 0.06 -> hysteresis 0.06 at 15 degC.
# 5.3.3.6 b: T - 25 = [0, 10, 20, 10, 0, -10, -20, -10, 0] (mean T = 225/9 = 25),
#   Sxx = 4 * 100 + 2 * 400 = 1200, sum (T - 25) b = 1.2 + 5 + 0.8 + 1.4 + 4.4 + 0.8 = 13.6
#   -> slope 13.6 / 1200 (deg/s)/degC.
LEVELS = (25, 35, 45, 35, 25, 15, 5, 15, 25)
BIASES = (0.0, 0.12, 0.25, 0.08, -0.03, -0.14, -0.22, -0.08, 0.02)
LEGS = (0, 1, 1, -1, -1, -1, -1, 1, 1)
COND = Conditions(t_base_degc=25.0, temp_step_degc=10.0, settle_time_s=5.0, hold_time_s=20.0)


def loop_record(
    levels: tuple[float, ...] = LEVELS, biases: tuple[float, ...] = BIASES, ramp_samples: int = 4
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    temp: list[float] = []
    out: list[float] = []
    for i, (lv, b) in enumerate(zip(levels, biases, strict=True)):
        if i:
            prev = levels[i - 1]
            temp += list(np.linspace(prev, lv, ramp_samples + 2)[1:-1])
            out += [99.0] * ramp_samples
        temp += [float(lv)] * 20
        out += [99.0] * 5 + [b] * 15
    return np.arange(len(temp), dtype=float), np.array(out), np.array(temp)


def test_thermal_loop_hand_case() -> None:
    t, y, temp = loop_record()
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device())
    lo, hi = res.result("bias_temp_sensitivity_min"), res.result("bias_temp_sensitivity_max")
    assert lo.status == hi.status == "ok"
    assert (lo.item, lo.clause, lo.unit) == ("4.4.12", "5.3.3.6", "deg/s")
    assert_allclose(lo.value, -0.22, rtol=RTOL)
    assert lo.inputs["level_degc"] == 5.0
    assert_allclose(hi.value, 0.25, rtol=RTOL)
    assert hi.inputs["level_degc"] == 45.0
    co = res.result("bias_temp_coefficient")
    assert co.status == "ok"
    assert (co.item, co.clause, co.unit) == ("4.4.12", "5.3.3.6", "(deg/s)/degC")
    assert_allclose(co.value, 13.6 / 1200, rtol=RTOL)
    hy = res.result("bias_hysteresis")
    assert hy.status == "ok"
    assert (hy.item, hy.clause, hy.unit) == ("4.4.15", "5.3.3.7", "deg/s")
    assert_allclose(hy.value, 0.06, rtol=RTOL)
    assert hy.inputs["level_degc"] == 15.0
    assert_allclose(hy.inputs["differences_dps"]["35"], 0.04, rtol=RTOL)
    assert_allclose(hy.inputs["differences_dps"]["25"], 0.05, rtol=RTOL)
    # Loop closure: last TBASE (up, 0.02) minus first TBASE (0.00).
    assert_allclose(hy.inputs["loop_closure_dps"], 0.02, rtol=RTOL)
    loop = res.series["thermal_loop"]
    assert_allclose(loop.columns["temp_degc"], LEVELS)
    assert_allclose(loop.columns["bias_dps"], BIASES, atol=1e-15)
    assert_allclose(loop.columns["leg"], LEGS)
    assert loop.units["bias_dps"] == "deg/s"
    for r in res.results:
        json.dumps(r.inputs)
    json.dumps(loop.to_json())


def test_slow_ramp_samples_inside_the_tolerance_are_not_averaged() -> None:
    # 10 ramp samples per 10 degC step: the first and last are 10/11 = 0.91 degC from a
    # level, inside the 1 degC tolerance, and carry output 99. The plateau is trimmed to its
    # core (within tolerance/4 of its median), so they stay out and the hand values hold.
    t, y, temp = loop_record(ramp_samples=10)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device())
    assert_allclose(res.series["thermal_loop"].columns["bias_dps"], BIASES, atol=1e-15)
    assert_allclose(res.result("bias_hysteresis").value, 0.06, rtol=RTOL)


def test_plateau_is_cut_to_the_hold_time() -> None:
    # 40 ramp samples per 10 degC: the first one leaving a level is 10/41 = 0.24 degC away,
    # inside the core band (tolerance/4 = 0.25 degC), with output 99. The plateau is cut to
    # hold_time_s = 20 s from its first core sample, which ends it before that sample. (The
    # arriving ramp sample, 0.24 degC short, is inside the band too: the plateau starts
    # there, one sample early, so the settle time is 6 s here to drop it and the five 99s.)
    t, y, temp = loop_record(ramp_samples=40)
    cond = replace(COND, settle_time_s=6.0)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    assert_allclose(res.series["thermal_loop"].columns["bias_dps"], BIASES, atol=1e-15)


def test_v_output_is_converted_with_the_scale_factor() -> None:
    # out = 2.5 + 0.0067 * b V with a = 0.0067 V/(deg/s): the deg/s results are the same
    # (the constant 2.5/0.0067 deg/s cancels in every difference and slope).
    t, y, temp = loop_record()
    device = Device(output_unit="V", scale_factor=0.0067)
    res = analyze_thermal(
        t_s=t, out=2.5 + 0.0067 * y, temp_degc=temp, conditions=COND, device=device
    )
    assert_allclose(res.result("bias_hysteresis").value, 0.06, rtol=1e-8)
    assert_allclose(res.result("bias_temp_coefficient").value, 13.6 / 1200, rtol=1e-8)
    assert res.result("bias_hysteresis").inputs["scale_factor"] == 0.0067
    with pytest.raises(ValueError, match="scale_factor"):
        analyze_thermal(
            t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device(output_unit="LSB")
        )


def test_profile_without_a_tbase_plateau() -> None:
    # Only the up leg 35 -> 45: no TBASE plateau and no level visited both ways; the slope
    # still exists: (0.25 - 0.12) / 10.
    t, y, temp = loop_record((35, 45), (0.12, 0.25))
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device())
    lo = res.result("bias_temp_sensitivity_min")
    assert lo.status == "inconclusive"
    assert "t_base_degc = 25.0" in (lo.reason or "")
    hy = res.result("bias_hysteresis")
    assert hy.status == "inconclusive"
    assert "ascending and descending" in (hy.reason or "")
    assert_allclose(res.result("bias_temp_coefficient").value, 0.013, rtol=1e-9)


def test_required_conditions_are_named() -> None:
    t, y, temp = loop_record()
    with pytest.raises(ValueError, match=r"conditions\.temp_steps_per_leg \(or temp_step_degc\)"):
        analyze_thermal(
            t_s=t,
            out=y,
            temp_degc=temp,
            conditions=Conditions(t_base_degc=25.0, t_max_degc=45.0, t_min_degc=5.0),
            device=Device(),
        )
    with pytest.raises(ValueError, match="temp_tolerance_degc must be > 0 and below half"):
        analyze_thermal(
            t_s=t,
            out=y,
            temp_degc=temp,
            conditions=replace(COND, temp_tolerance_degc=5.0),
            device=Device(),
        )
    with pytest.raises(ValueError, match=r"conditions\.t_base_degc is required"):
        analyze_thermal(
            t_s=t,
            out=y,
            temp_degc=temp,
            conditions=Conditions(temp_step_degc=10.0),
            device=Device(),
        )
    bad = temp.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="temp_degc must be finite; row 3"):
        analyze_thermal(t_s=t, out=y, temp_degc=bad, conditions=COND, device=Device())


def test_noisy_thermal_loop() -> None:
    # Truth: b(T) = 0.01 (T - 25) deg/s plus hysteresis h/2 = +0.015 after a rise and -0.015
    # after a fall (the start counts as after a rise); chamber temperature noise 0.1 degC
    # rms around each set point, 30 s ramps, 120 s plateaus at 10 Hz of which 20 s settle;
    # white output noise 0.02 deg/s. Each plateau mean: 1000 samples, 0.02/sqrt(1000) =
    # 6.3e-4 deg/s; a difference of two means 8.9e-4: every value is allowed 6e-3 deg/s
    # (about 6 of those). Measured plateau temperatures differ from the set points by
    # 0.1/sqrt(1000) degC: negligible against the 10 degC steps.
    rng = np.random.default_rng(11)
    fs, hold, ramp, h, slope = 10.0, 120.0, 30.0, 0.03, 0.01
    temps: list[np.ndarray] = []
    outs: list[np.ndarray] = []
    direction = 1.0
    for i, lv in enumerate(LEVELS):
        if i:
            prev = LEVELS[i - 1]
            direction = 1.0 if lv > prev else -1.0
            ramp_t = np.linspace(prev, lv, int(ramp * fs) + 2)[1:-1]
            temps.append(ramp_t)
            outs.append(slope * (ramp_t - 25) + 0.5 * rng.standard_normal(ramp_t.size))
        n = int(hold * fs)
        temps.append(lv + 0.1 * rng.standard_normal(n))
        outs.append(slope * (lv - 25) + direction * h / 2 + 0.02 * rng.standard_normal(n))
    temp, y = np.concatenate(temps), np.concatenate(outs)
    t = np.arange(y.size) / fs
    cond = Conditions(t_base_degc=25.0, temp_step_degc=10.0, settle_time_s=20.0, hold_time_s=hold)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    tol = 6e-3
    # min: at 5 degC (after a fall) -0.2 - 0.015 minus the start's +0.015 -> -0.23;
    # max: at 45 degC (after a rise) +0.2 (same hysteresis sign as the start).
    assert abs(res.result("bias_temp_sensitivity_min").value + 0.23) < tol  # type: ignore[operator]
    assert abs(res.result("bias_temp_sensitivity_max").value - 0.20) < tol  # type: ignore[operator]
    assert abs(res.result("bias_hysteresis").value - h) < tol  # type: ignore[operator]
    # Coefficient: the hysteresis term is -h/2 on the down-leg points (35, 25, 15, 5) and +h/2
    # elsewhere; its least-squares slope over T is sum((T - 25) s) h/2 / Sxx
    # = (0 + 10 + 20 - 10 - 0 + 10 + 20 - 10 + 0) * 0.015 / 1200 = 40 * 0.015 / 1200 = 5e-4.
    # Noise on the slope: 0.02/sqrt(1000) / sqrt(1200) = 1.8e-5; allowed 1e-4.
    co = res.result("bias_temp_coefficient")
    assert abs(co.value - (slope + 5e-4)) < 1e-4  # type: ignore[operator]
    assert math.isfinite(co.uncertainty or math.nan)
    assert_allclose(res.series["thermal_loop"].columns["leg"], LEGS)


def test_a_temperature_that_never_holds_gives_inconclusive_results() -> None:
    # A continuous ramp 20 -> 60 degC over 100 s with hold_time 50 s: no plateau at all.
    t = np.arange(100.0)
    res = analyze_thermal(
        t_s=t,
        out=np.zeros(100),
        temp_degc=np.linspace(20.0, 60.0, 100),
        conditions=Conditions(t_base_degc=25.0, temp_step_degc=10.0, hold_time_s=50.0),
        device=Device(),
    )
    assert all(r.status == "inconclusive" and r.value is None for r in res.results)
    assert res.series["thermal_loop"].columns["bias_dps"].size == 0


def test_a_stated_temperature_without_plateau_makes_the_results_inconclusive() -> None:
    # The plan states 55 degC too, the loop never reached it: every result keeps its hand
    # value but is inconclusive (an extreme, and the slope over the range, may be missed).
    t, y, temp = loop_record()
    cond = replace(COND, temperatures_degc=(5.0, 15.0, 25.0, 35.0, 45.0, 55.0))
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    for key, value in (
        ("bias_temp_sensitivity_min", -0.22),
        ("bias_temp_sensitivity_max", 0.25),
        ("bias_hysteresis", 0.06),
    ):
        r = res.result(key)
        assert r.status == "inconclusive", key
        assert "planned temperature(s) 55 degC" in (r.reason or ""), r.reason
        assert_allclose(r.value, value, rtol=RTOL)
        assert r.inputs["plan_problems"] == [r.reason]
    co = res.result("bias_temp_coefficient")
    assert co.status == "inconclusive" and "55 degC" in (co.reason or "")
    assert_allclose(co.value, 13.6 / 1200, rtol=RTOL)


# Unequal legs (5.3.4.4 e: one change is 1/m of that leg's change), m = 2: the hot leg
# 25 -> 45 in 10 degC steps, the cold leg 25 -> 10 in 7.5 degC steps. Same biases as above.
LEVELS_U = (25, 35, 45, 35, 25, 17.5, 10, 17.5, 25)
COND_U = Conditions(
    t_base_degc=25.0,
    t_max_degc=45.0,
    t_min_degc=10.0,
    temp_steps_per_leg=2,
    settle_time_s=5.0,
    hold_time_s=20.0,
)


def test_unequal_legs_without_temp_step() -> None:
    # No temp_step_degc: the levels come from TBASE, TMAX, TMIN and m. Hand values:
    # 5.3.3.6 a against P0: min -0.22 at 10 degC, max +0.25 at 45 degC.
    # 5.3.3.7: at 35 |0.12 - 0.08| = 0.04, at 25 |0.02 - (-0.03)| = 0.05, at 17.5
    #   |-0.08 - (-0.14)| = 0.06 -> 0.06 at 17.5 degC.
    # 5.3.3.6 b: x = T - 25 = [0, 10, 20, 10, 0, -7.5, -15, -7.5, 0], sum x = 10, sum b = 0,
    #   sum x^2 = 100 + 400 + 100 + 56.25 + 225 + 56.25 = 937.5, Sxx = 937.5 - 100/9,
    #   Sxy = sum x b - sum x sum b / 9 = 1.2 + 5 + 0.8 + 1.05 + 3.3 + 0.6 = 11.95.
    t, y, temp = loop_record(levels=LEVELS_U)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND_U, device=Device())
    assert all(r.status == "ok" for r in res.results), [r.reason for r in res.results]
    assert_allclose(res.result("bias_temp_sensitivity_min").value, -0.22, rtol=RTOL)
    assert res.result("bias_temp_sensitivity_min").inputs["level_degc"] == 10.0
    assert_allclose(res.result("bias_temp_sensitivity_max").value, 0.25, rtol=RTOL)
    hy = res.result("bias_hysteresis")
    assert_allclose(hy.value, 0.06, rtol=RTOL)
    assert hy.inputs["level_degc"] == 17.5
    assert_allclose(res.result("bias_temp_coefficient").value, 11.95 / (937.5 - 100 / 9), rtol=RTOL)
    loop = res.series["thermal_loop"]
    assert_allclose(loop.columns["level_degc"], LEVELS_U)
    assert_allclose(loop.columns["leg"], LEGS)
    assert hy.inputs["plan_levels_degc"] == list(LEVELS_U)
    assert "m steps per leg" in hy.inputs["levels_source"]


def test_unequal_legs_on_a_grid_are_named_not_mislabelled() -> None:
    # The same record stated with temp_step_degc = 10 only (the grid 25 + 10 k): the two
    # 17.5 degC plateaus are 2.5 degC off the grid level 15 and the 10 degC one 5 degC off
    # 5 and 15 (more than the 1 degC tolerance). None is taken as a grid level: each is
    # named by its time span (plateaus 5, 6, 7, one every 24 s, 20 samples each: t =
    # 120..139 s, 144..163 s, 168..187 s) and temperature; every result is inconclusive.
    t, y, temp = loop_record(levels=LEVELS_U)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device())
    for r in res.results:
        assert r.status == "inconclusive", r.key
        assert "plateau t = 120..139 s measured 17.50 degC" in (r.reason or ""), r.reason
        assert "plateau t = 168..187 s measured 17.50 degC" in (r.reason or "")
        assert "plateau t = 144..163 s measured 10.00 degC" in (r.reason or "")
        assert "planned level 15 degC" in (r.reason or "")
    off = res.result("bias_hysteresis").inputs["off_label_plateaus"]
    assert [o["t_start_s"] for o in off] == [120.0, 144.0, 168.0]


def test_a_plateau_off_its_planned_level_is_never_used_as_it() -> None:
    # The plan states the profile in time order (LEVELS, TBASE three times); the chamber
    # held the 5 degC plateau (the 7th, t = 144..163 s) at 7.5 degC. It is not reported as
    # the 5 degC one: every result is inconclusive, the reason names its span and
    # temperature. The three TBASE plateaus stay three (legs 0, -1, +1), never merged.
    held = tuple(7.5 if i == 6 else lv for i, lv in enumerate(LEVELS))
    t, y, temp = loop_record(levels=held)
    cond = replace(COND, temp_step_degc=None, temperatures_degc=tuple(float(v) for v in LEVELS))
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    for r in res.results:
        assert r.status == "inconclusive", r.key
        assert "plateau t = 144..163 s measured 7.50 degC is off its planned level 5 degC" in (
            r.reason or ""
        ), r.reason
    loop = res.series["thermal_loop"]
    assert list(loop.columns["level_degc"]) == [25, 35, 45, 35, 25, 15, 15, 25]
    assert list(loop.columns["leg"][[0, 4, 7]]) == [0, -1, 1]


def test_levels_from_the_record_when_the_conditions_state_none() -> None:
    # Only TBASE: every plateau is labelled by its own measured temperature; the hand values
    # of the first test hold.
    t, y, temp = loop_record()
    cond = Conditions(t_base_degc=25.0, settle_time_s=5.0, hold_time_s=20.0)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    assert all(r.status == "ok" for r in res.results)
    assert_allclose(res.result("bias_hysteresis").value, 0.06, rtol=RTOL)
    assert_allclose(res.result("bias_temp_coefficient").value, 13.6 / 1200, rtol=RTOL)
    assert "measured plateau temperatures" in res.result("bias_hysteresis").inputs["levels_source"]


def test_a_sensor_glitch_does_not_split_a_plateau() -> None:
    # One sample 30 degC off in the steady part of the 45 degC plateau (samples 48..67,
    # steady from 53; the glitch at t = 58 s, a thermocouple spike, its output the plateau's
    # bias). Split there, the plateau's second piece (9 s) would be shorter than half the
    # hold time and dropped. The glitch is one sample: the plateau stays one, its measured
    # temperature leaves the spike out (mean within the tolerance of the median: 45 degC, not
    # 45 + 30/15 = 47), and the 9 plateaus and the hand values of the first test hold.
    t, y, temp = loop_record()
    temp[58] += 30.0
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=COND, device=Device())
    assert all(r.status == "ok" for r in res.results), [r.reason for r in res.results]
    loop = res.series["thermal_loop"]
    assert_allclose(loop.columns["bias_dps"], BIASES, atol=1e-15)
    assert_allclose(loop.columns["temp_degc"], LEVELS)
    assert_allclose(res.result("bias_hysteresis").value, 0.06, rtol=RTOL)
    assert_allclose(res.result("bias_temp_coefficient").value, 13.6 / 1200, rtol=RTOL)
    assert res.result("bias_hysteresis").inputs["plateau_spans_s"][2] == [48.0, 67.0]


def test_two_visits_of_one_level_pair_without_stated_levels() -> None:
    # No levels stated; the 35 degC level is held at 34.94 degC going up and 35.06 degC going
    # down (within the 1 degC tolerance of each other): one level (their mean, 35 degC), so
    # its up/down pair still counts for 5.3.3.7 and the hysteresis is the hand value 0.06
    # (at 15 degC); the 35 degC difference is |0.12 - 0.08| = 0.04.
    held = tuple({1: 34.94, 3: 35.06}.get(i, lv) for i, lv in enumerate(LEVELS))
    t, y, temp = loop_record(levels=held)
    cond = Conditions(t_base_degc=25.0, settle_time_s=5.0, hold_time_s=20.0)
    res = analyze_thermal(t_s=t, out=y, temp_degc=temp, conditions=cond, device=Device())
    hy = res.result("bias_hysteresis")
    assert hy.status == "ok"
    assert_allclose(hy.value, 0.06, rtol=RTOL)
    assert_allclose(hy.inputs["differences_dps"]["35"], 0.04, rtol=RTOL)
    assert list(res.series["thermal_loop"].columns["level_degc"][[1, 3]]) == [35.0, 35.0]
