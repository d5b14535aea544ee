"""Bias family, power runs: repeatability (5.3.4.2, 5.3.3.4), drift after power on (5.3.4.3,
(27)) and start-up time (5.3.3.9)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.bias import analyze_power_cycles, analyze_power_on
from gyroqual.analysis.conditions import Conditions, Device

RTOL = 1e-10

# --------------------------------------------------------------------------- power cycles
# 1 Hz record of 3 cycles: on at t = 0, 8, 16 for 6 s each, off for 2 s between (output 0
# while off, as a logger sees an unpowered DUT). Warm-up 2 s, data length 3 s: each cycle's
# window is its samples 2, 3, 4 after power on, holding b - 0.1, b, b + 0.1; the other on
# samples are 50 (warm-up transient and tail) so a wrong window shows.
#   b = 1.0, 1.3, 0.5 -> mean 0.9333...; deviations 0.0667, 0.3667, -0.4333
#   min = -0.4333 (cycle 3), max = +0.3667 (cycle 2)
#   u_i = std([-0.1, 0, 0.1], ddof=1)/sqrt(3) = 0.1/sqrt(3) for every cycle;
#   u(d_i) = sqrt(u^2 (1 - 2/k) + k u^2 / k^2) = u sqrt(2/3) for k = 3
BIASES = (1.0, 1.3, 0.5)


def cycles_record() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    out, power = [], []
    for b in BIASES:
        out += [50.0, 50.0, b - 0.1, b, b + 0.1, 50.0, 0.0, 0.0]
        power += [1, 1, 1, 1, 1, 1, 0, 0]
    return np.arange(len(out), dtype=float), np.array(out), np.array(power, dtype=float)


CYCLE_COND = Conditions(warmup_time_s=2.0, data_length_s=3.0, repeats=3)


def test_repeatability_hand_case() -> None:
    t, y, p = cycles_record()
    res = analyze_power_cycles(t_s=t, out=y, power=p, conditions=CYCLE_COND, device=Device())
    lo, hi = res.result("bias_repeatability_min"), res.result("bias_repeatability_max")
    mean = sum(BIASES) / 3
    assert lo.status == hi.status == "ok"
    assert (lo.item, lo.clause, lo.unit) == ("4.4.14", "5.3.3.4", "deg/s")
    assert_allclose(lo.value, 0.5 - mean, rtol=RTOL)
    assert_allclose(hi.value, 1.3 - mean, rtol=RTOL)
    assert lo.inputs["cycle"] == 3 and hi.inputs["cycle"] == 2
    u = 0.1 / math.sqrt(3)
    assert_allclose(lo.uncertainty, u * math.sqrt(2 / 3), rtol=1e-9)
    series = res.series["power_cycles"]
    assert_allclose(series.columns["bias_dps"], BIASES, rtol=RTOL)
    assert_allclose(series.columns["t_on_s"], [0.0, 8.0, 16.0])
    assert lo.inputs["cycles_used"] == 3
    json.dumps(lo.inputs)
    json.dumps(series.to_json())


def test_repeatability_in_v_uses_the_scale_factor() -> None:
    # out = 2.5 + 0.01 * y V with a = 0.01 V/(deg/s): the deviations are those in deg/s.
    t, y, p = cycles_record()
    device = Device(output_unit="V", scale_factor=0.01)
    res = analyze_power_cycles(
        t_s=t, out=2.5 + 0.01 * y, power=p, conditions=CYCLE_COND, device=device
    )
    assert_allclose(res.result("bias_repeatability_max").value, 1.3 - sum(BIASES) / 3, rtol=1e-9)
    with pytest.raises(ValueError, match="scale_factor"):
        analyze_power_cycles(
            t_s=t, out=y, power=p, conditions=CYCLE_COND, device=Device(output_unit="V")
        )


def test_fewer_cycles_than_repeats_is_inconclusive_with_the_values() -> None:
    t, y, p = cycles_record()
    cond = Conditions(warmup_time_s=2.0, data_length_s=3.0, repeats=5)
    hi = analyze_power_cycles(t_s=t, out=y, power=p, conditions=cond, device=Device()).result(
        "bias_repeatability_max"
    )
    assert hi.status == "inconclusive"
    assert "3 cycles found, repeats is 5" in (hi.reason or "")
    assert_allclose(hi.value, 1.3 - sum(BIASES) / 3, rtol=RTOL)


def test_a_single_cycle_cannot_give_repeatability() -> None:
    t, y, p = cycles_record()
    res = analyze_power_cycles(
        t_s=t[:8], out=y[:8], power=p[:8], conditions=Conditions(warmup_time_s=2.0), device=Device()
    )
    r = res.result("bias_repeatability_min")
    assert r.status == "inconclusive" and r.value is None
    assert "repeatability needs 2" in (r.reason or "")


def test_power_must_be_zero_or_one() -> None:
    t, y, p = cycles_record()
    p[5] = 0.5
    with pytest.raises(ValueError, match="power must be 0 or 1; row 5"):
        analyze_power_cycles(t_s=t, out=y, power=p, conditions=CYCLE_COND, device=Device())
    with pytest.raises(ValueError, match="no sample has power == 1"):
        analyze_power_cycles(
            t_s=t, out=y, power=np.zeros_like(p), conditions=CYCLE_COND, device=Device()
        )


def test_noisy_power_cycles() -> None:
    # 6 cycles of 40 s on / 10 s off at 50 Hz; each switch-on draws a bias b_k, then white
    # noise sigma = 0.05 deg/s. Warm-up 10 s, data length 25 s: 1250 samples per mean, so each
    # per-cycle bias carries 0.05/sqrt(1250) = 1.4e-3 deg/s; the deviations are allowed 5 of
    # them (and the deviation formula carries the mean's share).
    rng = np.random.default_rng(7)
    fs = 50.0
    b = np.array([0.12, 0.05, 0.20, 0.09, 0.15, 0.02])
    outs, powers = [], []
    for bk in b:
        n_on, n_off = int(40 * fs), int(10 * fs)
        on = bk + 0.05 * rng.standard_normal(n_on)
        on[: int(10 * fs)] += np.linspace(2.0, 0.0, int(10 * fs))  # warm-up to be dropped
        outs += [on, np.zeros(n_off)]
        powers += [np.ones(n_on), np.zeros(n_off)]
    y, p = np.concatenate(outs), np.concatenate(powers)
    t = np.arange(y.size) / fs
    cond = Conditions(warmup_time_s=10.0, data_length_s=25.0, repeats=6)
    res = analyze_power_cycles(t_s=t, out=y, power=p, conditions=cond, device=Device())
    dev = b - b.mean()
    se = 0.05 / math.sqrt(25 * fs)
    lo, hi = res.result("bias_repeatability_min"), res.result("bias_repeatability_max")
    assert lo.status == hi.status == "ok"
    assert abs(lo.value - dev.min()) < 5 * se  # type: ignore[operator]
    assert abs(hi.value - dev.max()) < 5 * se  # type: ignore[operator]
    assert hi.inputs["cycle"] == 3 and lo.inputs["cycle"] == 6


# --------------------------------------------------------------------------- power on
# 1 Hz, 20 samples from power on, deg/s: a start-up transient 10, 5, 0, 0, then 0.9, 1.1,
# 2, 2, 2.6, 2.2, then 2 for the rest. reference_time 2 s (2 samples), band 1.2 deg/s.
#   final bias = mean of the last 2 samples = 2
#   outside |y - 2| > 1.2: samples 0..3 (10, 5, 0, 0); 0.9 is 1.1 away: inside
#   -> start-up time = t[4] - t_on = 4 s, u = 1/sqrt(12) s
#   reference from the start-up: mean(0.9, 1.1) = 1.0, u = std(ddof=1)/sqrt(2) = 0.1
#   2-sample moving means from sample 4: 1.0, 1.55, 2, 2.3, 2.4, 2.1, 2, ... -> drift =
#   |2.4 - 1| = 1.4, by the window of samples 8, 9 (centre t = 8.5 s); u = sqrt(2) * 0.1
ON = np.array([10, 5, 0, 0, 0.9, 1.1, 2, 2, 2.6, 2.2] + [2.0] * 10)
T_ON = np.arange(20.0)
ON_COND = Conditions(reference_time_s=2.0, data_length_s=20.0, reference_output_band_dps=1.2)


def test_power_on_hand_case() -> None:
    res = analyze_power_on(t_s=T_ON, out=ON, conditions=ON_COND, device=Device())
    st = res.result("startup_time")
    assert st.status == "ok"
    assert (st.item, st.clause, st.unit) == ("4.4.22", "5.3.3.9", "s")
    assert_allclose(st.value, 4.0, rtol=RTOL)
    assert_allclose(st.uncertainty, 1 / math.sqrt(12), rtol=RTOL)
    dr = res.result("bias_drift_power_on")
    assert dr.status == "ok"
    assert (dr.item, dr.clause, dr.unit) == ("4.4.17", "5.3.3.5", "deg/s")
    assert_allclose(dr.value, 1.4, rtol=RTOL)
    assert_allclose(dr.uncertainty, math.sqrt(2) * 0.1, rtol=1e-9)
    assert_allclose(dr.inputs["reference_dps"], 1.0, rtol=RTOL)
    assert dr.inputs["reference_start_s"] == 4.0
    assert_allclose(dr.inputs["t_max_s"], 8.5, rtol=RTOL)
    s = res.series["power_on"]
    assert_allclose(s.columns["bias_dps"][:3], [1.0, 1.55, 2.0], rtol=RTOL)
    assert_allclose(s.columns["t_s"][:3], [4.5, 5.5, 6.5], rtol=RTOL)
    json.dumps(dr.inputs)
    json.dumps(st.inputs)


def test_power_on_without_band_references_the_power_on_instant() -> None:
    # No band: start-up time inconclusive; the reference is the first 2 samples as printed,
    # mean(10, 5) = 7.5; moving means 7.5, 2.5, 0, 0.45, 1, ... -> drift = 7.5 at the window of
    # samples 2, 3 (centre 2.5 s).
    cond = Conditions(reference_time_s=2.0, data_length_s=20.0)
    res = analyze_power_on(t_s=T_ON, out=ON, conditions=cond, device=Device())
    st = res.result("startup_time")
    assert st.status == "inconclusive"
    assert "reference_output_band_dps" in (st.reason or "")
    dr = res.result("bias_drift_power_on")
    assert_allclose(dr.value, 7.5, rtol=RTOL)
    assert_allclose(dr.inputs["t_max_s"], 2.5, rtol=RTOL)
    assert dr.inputs["reference_start"].startswith("at power on")


def test_power_column_sets_the_power_on_instant() -> None:
    # Five unpowered samples (0) before the same record: every time shifts by 5 s, the
    # results (times since power on) do not change.
    y = np.concatenate((np.zeros(5), ON))
    t = np.arange(25.0) + 100.0
    p = np.concatenate((np.zeros(5), np.ones(20)))
    res = analyze_power_on(t_s=t, out=y, conditions=ON_COND, device=Device(), power=p)
    assert_allclose(res.result("startup_time").value, 4.0, rtol=RTOL)
    assert_allclose(res.result("bias_drift_power_on").value, 1.4, rtol=RTOL)
    assert res.result("startup_time").inputs["power_on_s"] == 105.0


def test_output_that_never_settles_gives_no_startup_time() -> None:
    y = ON.copy()
    y[-2] = 10.0  # leaves the band inside the final window
    st = analyze_power_on(t_s=T_ON, out=y, conditions=ON_COND, device=Device()).result(
        "startup_time"
    )
    assert st.status == "inconclusive" and st.value is None
    assert "never settled" in (st.reason or "")


def test_reference_time_is_required_and_shorter_than_the_window() -> None:
    with pytest.raises(ValueError, match=r"conditions\.reference_time_s is required"):
        analyze_power_on(t_s=T_ON, out=ON, conditions=Conditions(), device=Device())
    with pytest.raises(ValueError, match=r"reference_time_s \(30\.0 s\) must be shorter"):
        analyze_power_on(
            t_s=T_ON, out=ON, conditions=Conditions(reference_time_s=30.0), device=Device()
        )


def test_short_record_makes_both_results_inconclusive() -> None:
    cond = Conditions(reference_time_s=2.0, data_length_s=60.0, reference_output_band_dps=1.2)
    res = analyze_power_on(t_s=T_ON, out=ON, conditions=cond, device=Device())
    for key in ("startup_time", "bias_drift_power_on"):
        r = res.result(key)
        assert r.status == "inconclusive"
        assert "data_length_s is 60" in (r.reason or "")


def test_noisy_power_on() -> None:
    # 100 Hz, 300 s from power on, deg/s: start-up transient 40 exp(-t/0.05 s), warm-up drift
    # 0.08 (1 - exp(-t/60 s)), white noise sigma = 0.02 deg/s. Band 2 deg/s, reference 1 s.
    # Start-up: the transient falls to the band when 40 exp(-t/0.05) = 2 (drift and noise are
    # < 2 % of the band there): t = 0.05 ln(20) = 0.150 s; the last noisy crossing may move it
    # by a few samples: allowed 0.03 s.
    # Drift: reference over [ts, ts + 1 s] with ts = start-up; its mean holds the transient's
    # tail (40 * 0.05 * exp(-ts/0.05) / 1 s, about 0.1 deg/s) and the drift there. The truth
    # is the largest |1 s moving mean - reference| of the noise-free signal from ts on
    # (computed below: the tail makes the reference high, so it is reached just after the
    # reference window, not at the end of the drift). The noise of a 1 s mean is
    # 0.02/10 = 2e-3 deg/s and the maximum over ~30000 windows sits up to about 4 of them
    # off: allowed 0.01 deg/s.
    rng = np.random.default_rng(3)
    fs = 100.0
    t = np.arange(int(300 * fs)) / fs
    drift = 0.08 * (1 - np.exp(-t / 60.0))
    y = 0.3 + 40 * np.exp(-t / 0.05) + drift + 0.02 * rng.standard_normal(t.size)
    cond = Conditions(reference_time_s=1.0, data_length_s=300.0, reference_output_band_dps=2.0)
    res = analyze_power_on(t_s=t, out=y, conditions=cond, device=Device())
    st = res.result("startup_time")
    assert st.status == "ok"
    assert abs(st.value - 0.05 * math.log(20)) < 0.03  # type: ignore[operator]
    ts = float(st.value)  # type: ignore[arg-type]
    win = (t >= ts) & (t < ts + 1.0)
    clean = 0.3 + 40 * np.exp(-t / 0.05) + drift
    ref_truth = float(np.mean(clean[win]))
    moving = np.convolve(clean[t >= ts], np.ones(100) / 100, mode="valid")
    dr = res.result("bias_drift_power_on")
    assert dr.status == "ok"
    assert abs(dr.value - np.max(np.abs(moving - ref_truth))) < 0.01  # type: ignore[operator]
