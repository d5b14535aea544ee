"""Bias family: ratiometric error over supply steps (5.3.4.4 f, (26)) and linear g
sensitivity from a tilt run (5.3.4.5, 5.3.3.8, (28))."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis._earth_rate import OMEGA_E_DPS
from gyroqual.analysis.bias import analyze_supply_steps, analyze_tilt, combine_g_sensitivity
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result

RTOL = 1e-10

# --------------------------------------------------------------------------- supply steps
# VBASE = 5.0 V, steps 4.5, 5.0, 5.5 V, 1 Hz, 10 samples each (first 2 settle, output 99),
# two ramp samples between steps (output 99). Bias (V): 2.26, 2.5, 2.735.
#   (26) numerator b_Vi - bBASE Vi/VBASE: 4.5 V: 2.26 - 2.5 * 0.9 = +0.010 V
#                                         5.5 V: 2.735 - 2.5 * 1.1 = -0.015 V
#   ratio (26): +0.010/2.5 = +0.4 %, -0.015/2.5 = -0.6 %
#   result: largest magnitude, 0.015 V at 5.5 V (signed -0.015 in inputs)
VOLTS = (4.5, 5.0, 5.5)
BIAS_V = (2.26, 2.5, 2.735)


def supply_record(ramps: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    vdd: list[float] = []
    out: list[float] = []
    for i, (v, b) in enumerate(zip(VOLTS, BIAS_V, strict=True)):
        if i and ramps:
            vdd += list(np.linspace(VOLTS[i - 1], v, 4)[1:-1])
            out += [99.0, 99.0]
        vdd += [v] * 10
        out += [99.0] * 2 + [b] * 8
    return np.arange(len(vdd), dtype=float), np.array(out), np.array(vdd)


SUPPLY_COND = Conditions(v_base_v=5.0, voltages_v=VOLTS, settle_time_s=2.0)


def test_ratiometric_error_hand_case() -> None:
    t, y, vdd = supply_record()
    device = Device(output_unit="V", ratiometric=True)
    res = analyze_supply_steps(t_s=t, out=y, vdd_v=vdd, conditions=SUPPLY_COND, device=device)
    r = res.result("bias_ratiometric_error")
    assert r.status == "ok"
    assert (r.item, r.clause, r.unit) == ("4.4.13", "5.3.3.3", "V")
    assert_allclose(r.value, 0.015, rtol=1e-9)
    assert_allclose(r.inputs["worst_signed_v"], -0.015, rtol=1e-9)
    assert r.inputs["worst_vdd_v"] == 5.5
    assert_allclose(r.inputs["ratio_pct_per_step"], [0.4, 0.0, -0.6], atol=1e-12)
    s = res.series["supply_steps"]
    assert_allclose(s.columns["bias"], BIAS_V, rtol=RTOL)
    assert_allclose(s.columns["error_v"], [0.01, 0.0, -0.015], atol=1e-12)
    json.dumps(r.inputs)
    json.dumps(s.to_json())


def test_supply_steps_found_without_a_voltage_list() -> None:
    # No voltages_v: the steps are found from vdd itself (one-sample ramps are dropped as
    # transitions); the same numbers come out.
    t, y, vdd = supply_record(ramps=False)
    cond = Conditions(v_base_v=5.0, settle_time_s=2.0)
    r = analyze_supply_steps(
        t_s=t, out=y, vdd_v=vdd, conditions=cond, device=Device(output_unit="V")
    ).result("bias_ratiometric_error")
    assert r.status == "ok"
    assert_allclose(r.value, 0.015, rtol=1e-9)


def test_ratiometric_error_is_for_analogue_output_only() -> None:
    t, y, vdd = supply_record()
    res = analyze_supply_steps(
        t_s=t, out=y, vdd_v=vdd, conditions=SUPPLY_COND, device=Device(output_unit="LSB")
    )
    r = res.result("bias_ratiometric_error")
    assert r.status == "inconclusive"
    assert "analogue" in (r.reason or "")
    # The per-step biases are still there for the plot.
    assert_allclose(res.series["supply_steps"].columns["bias"], BIAS_V, rtol=RTOL)


def test_no_vbase_plateau_is_inconclusive() -> None:
    t, y, vdd = supply_record()
    cond = Conditions(v_base_v=3.3, voltages_v=VOLTS, settle_time_s=2.0)
    r = analyze_supply_steps(
        t_s=t, out=y, vdd_v=vdd, conditions=cond, device=Device(output_unit="V")
    ).result("bias_ratiometric_error")
    assert r.status == "inconclusive"
    assert "v_base_v = 3.3" in (r.reason or "")
    with pytest.raises(ValueError, match=r"conditions\.v_base_v is required"):
        analyze_supply_steps(
            t_s=t, out=y, vdd_v=vdd, conditions=Conditions(), device=Device(output_unit="V")
        )


def test_noisy_ratiometric_part() -> None:
    # Ratiometric analogue part: bias(V) = Z (V/VBASE) (1 + e (V - VBASE)) with Z = 2.5 V,
    # e = 0.004 /V; supply steps 4.5 .. 5.5 V by 0.25 V (measured with 2 mV noise), 60 s at
    # 20 Hz each, 5 s settle, output noise 1 mV. (26) numerator = Z (V/VBASE) e (V - VBASE):
    # largest at 5.5 V: 2.5 * 1.1 * 0.004 * 0.5 = 5.5e-3 V. Each plateau mean carries
    # 1e-3/sqrt(1100) = 3e-5 V; allowed 2e-4 V.
    rng = np.random.default_rng(5)
    fs, z, e, vb = 20.0, 2.5, 0.004, 5.0
    levels = (5.0, 4.5, 4.75, 5.0, 5.25, 5.5, 5.0)
    vdd = np.concatenate([v + 0.002 * rng.standard_normal(int(60 * fs)) for v in levels])
    set_v = np.repeat(levels, int(60 * fs))
    y = z * (set_v / vb) * (1 + e * (set_v - vb)) + 1e-3 * rng.standard_normal(set_v.size)
    t = np.arange(y.size) / fs
    cond = Conditions(v_base_v=vb, voltages_v=(4.5, 4.75, 5.0, 5.25, 5.5), settle_time_s=5.0)
    r = analyze_supply_steps(
        t_s=t, out=y, vdd_v=vdd, conditions=cond, device=Device(output_unit="V", ratiometric=True)
    ).result("bias_ratiometric_error")
    assert r.status == "ok"
    assert abs(r.value - 2.5 * 1.1 * 0.004 * 0.5) < 2e-4  # type: ignore[operator]
    assert r.inputs["worst_vdd_v"] == pytest.approx(5.5, abs=1e-3)


# --------------------------------------------------------------------------- tilt
# Angles -90, -45, 0, 45, 90 deg, 1 Hz, 10 samples each (3 settle, output 99).
# Bias b = 0.1 + 0.02 sin(gamma) + 0.005 cos(gamma) deg/s.
#   (28) Alin = sin(gamma) g = [-1, -s, 0, s, 1], s = sqrt(2)/2; sum Alin = 0, sum Alin^2 = 3
#   slope over Alin = sum(Alin b)/3 = 0.02 * 3 / 3 = 0.02 (the cos term is even in gamma,
#   Alin odd: sum(Alin cos) = 0); intercept = 0.1 + 0.005 * mean(cos) = 0.1 + 0.005 (1 + 2s)/5
#   residuals r = 0.005 (cos - mean(cos)); se = sqrt(sum r^2 / 3 / 3)
#   two-term fit: k_sin = 0.02, k_cos = 0.005 exactly
ANGLES = (-90.0, -45.0, 0.0, 45.0, 90.0)


def tilt_record(angles: tuple[float, ...] = ANGLES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    tilt: list[float] = []
    out: list[float] = []
    for a in angles:
        g = math.radians(a)
        tilt += [a] * 10
        out += [99.0] * 3 + [0.1 + 0.02 * math.sin(g) + 0.005 * math.cos(g)] * 7
    return np.arange(len(tilt), dtype=float), np.array(out), np.array(tilt)


def test_tilt_hand_case_parallel() -> None:
    t, y, tilt = tilt_record()
    cond = Conditions(gravity_orientation="parallel", tilt_step_deg=45.0, settle_time_s=3.0)
    res = analyze_tilt(t_s=t, out=y, tilt_deg=tilt, conditions=cond, device=Device())
    r = res.result("g_sensitivity_parallel")
    assert r.status == "ok"
    assert (r.item, r.clause, r.unit) == ("4.4.16", "5.3.3.8", "(deg/s)/g")
    assert_allclose(r.value, 0.02, rtol=1e-9)
    s = math.sqrt(2) / 2
    cos = np.array([0.0, s, 1.0, s, 0.0])
    assert_allclose(r.inputs["intercept_dps"], 0.1 + 0.005 * cos.mean(), rtol=1e-9)
    resid = 0.005 * (cos - cos.mean())
    assert_allclose(r.uncertainty, math.sqrt(np.sum(resid**2) / 3 / 3), rtol=1e-8)
    assert_allclose(r.inputs["k_sin_dps_per_g"], 0.02, rtol=1e-8)
    assert_allclose(r.inputs["k_cos_dps_per_g"], 0.005, rtol=1e-8)
    assert "sin(gamma)" in r.inputs["formula"]
    series = res.series["tilt"]
    assert_allclose(series.columns["alin_g"], [-1, -s, 0, s, 1], atol=1e-15)
    assert_allclose(series.columns["tilt_deg"], ANGLES)
    json.dumps(r.inputs)
    json.dumps(series.to_json())


def test_tilt_parallel_removes_the_earth_rate_along_the_tilting_axis() -> None:
    # Site at 30 deg N, input axis horizontal facing north (az = 0) at gamma = 0 and raised
    # toward the zenith by gamma: its Earth-rate component is
    # OMEGA (cos 30 cos(gamma) + sin 30 sin(gamma)). Output = 0.1 + 0.02 sin(gamma) + that.
    # Removed per angle: slope 0.02 exactly. Not removed (no latitude): the sin part adds
    # OMEGA sin 30 = OMEGA/2 to the slope (the cos part is even in gamma and drops out over
    # the symmetric angles), so the slope is 0.02 + OMEGA/2.
    g = np.radians(np.repeat(ANGLES, 10))
    earth = OMEGA_E_DPS * (math.cos(math.radians(30)) * np.cos(g) + 0.5 * np.sin(g))
    y = 0.1 + 0.02 * np.sin(g) + earth
    t, tilt = np.arange(y.size, dtype=float), np.degrees(g)
    cond = Conditions(
        gravity_orientation="parallel",
        tilt_step_deg=45.0,
        latitude_deg=30.0,
        input_axis="horizontal",
        azimuth_deg=0.0,
    )
    r = analyze_tilt(t_s=t, out=y, tilt_deg=tilt, conditions=cond, device=Device()).result(
        "g_sensitivity_parallel"
    )
    assert_allclose(r.value, 0.02, rtol=1e-9)
    assert_allclose(r.inputs["intercept_dps"], 0.1, rtol=1e-9)
    assert "sin(lat)*sin(gamma)" in r.inputs["earth_rate_formula"]
    bare = Conditions(gravity_orientation="parallel", tilt_step_deg=45.0)
    r = analyze_tilt(t_s=t, out=y, tilt_deg=tilt, conditions=bare, device=Device()).result(
        "g_sensitivity_parallel"
    )
    assert_allclose(r.value, 0.02 + OMEGA_E_DPS / 2, rtol=1e-9)
    assert r.inputs["earth_rate_formula"].startswith("none")


def test_tilt_orthogonal_in_lsb_and_without_a_step() -> None:
    # out = 10 b LSB with a = 10 LSB/(deg/s): same slope in deg/s; no tilt_step_deg, the
    # plateaus are found from the steps of the tilt channel.
    t, y, tilt = tilt_record()
    cond = Conditions(gravity_orientation="orthogonal", settle_time_s=3.0)
    r = analyze_tilt(
        t_s=t, out=10 * y, tilt_deg=tilt, conditions=cond, device=Device("LSB", scale_factor=10.0)
    ).result("g_sensitivity_orthogonal")
    assert r.status == "ok"
    assert_allclose(r.value, 0.02, rtol=1e-9)


def test_tilt_needs_the_orientation_and_two_angles() -> None:
    t, y, tilt = tilt_record()
    with pytest.raises(ValueError, match=r"conditions\.gravity_orientation"):
        analyze_tilt(t_s=t, out=y, tilt_deg=tilt, conditions=Conditions(), device=Device())
    t1, y1, tilt1 = tilt_record((30.0,))
    r = analyze_tilt(
        t_s=t1,
        out=y1,
        tilt_deg=tilt1,
        conditions=Conditions(gravity_orientation="parallel"),
        device=Device(),
    ).result("g_sensitivity_parallel")
    assert r.status == "inconclusive"
    assert "a slope needs 2" in (r.reason or "")


def test_noisy_tilt() -> None:
    # Angles -90..90 by 30 deg, 30 s at 10 Hz each, 5 s settle; bias 0.2 + 0.008 sin(gamma)
    # with white noise 0.02 deg/s. Each plateau mean: 250 samples, 1.26e-3 deg/s; sum of
    # sin^2 over the 7 angles = 3.5, so the slope's standard error is 1.26e-3/sqrt(3.5) =
    # 6.8e-4 (deg/s)/g; allowed 4e-3 (about 6 of them). The fit's own se must be of that
    # order (within a factor 0.3..3: 5 degrees of freedom).
    rng = np.random.default_rng(9)
    fs = 10.0
    angles = np.arange(-90.0, 91.0, 30.0)
    tilt = np.repeat(angles, int(30 * fs))
    y = 0.2 + 0.008 * np.sin(np.radians(tilt)) + 0.02 * rng.standard_normal(tilt.size)
    t = np.arange(y.size) / fs
    cond = Conditions(gravity_orientation="orthogonal", tilt_step_deg=30.0, settle_time_s=5.0)
    r = analyze_tilt(t_s=t, out=y, tilt_deg=tilt, conditions=cond, device=Device()).result(
        "g_sensitivity_orthogonal"
    )
    se = 0.02 / math.sqrt(250) / math.sqrt(3.5)
    assert abs(r.value - 0.008) < 4e-3  # type: ignore[operator]
    assert 0.3 * se < r.uncertainty < 3 * se  # type: ignore[operator]


# --------------------------------------------------------------------------- combination


def g(key: str, value: float, status: str = "ok") -> Result:
    return Result(
        key,
        "4.4.16",
        "5.3.3.8",
        value,
        "(deg/s)/g",
        0.001,
        status=status,  # type: ignore[arg-type]
        reason=None if status == "ok" else "test",
    )


def test_combine_takes_the_larger_magnitude() -> None:
    r = combine_g_sensitivity(
        parallel=g("g_sensitivity_parallel", 0.02),
        orthogonal=g("g_sensitivity_orthogonal", -0.03),
    )
    assert r.key == "g_sensitivity" and r.status == "ok"
    assert_allclose(r.value, 0.03, rtol=RTOL)
    assert r.inputs["used"] == "orthogonal"
    assert r.uncertainty == 0.001


def test_combine_with_one_missing_is_a_lower_bound() -> None:
    r = combine_g_sensitivity(parallel=g("g_sensitivity_parallel", -0.02), orthogonal=None)
    assert r.status == "inconclusive"
    assert_allclose(r.value, 0.02, rtol=RTOL)
    assert "lower bound" in (r.reason or "")
    r = combine_g_sensitivity(
        parallel=g("g_sensitivity_parallel", 0.02),
        orthogonal=g("g_sensitivity_orthogonal", 0.05, "inconclusive"),
    )
    assert r.status == "inconclusive"
    assert "orthogonal" in (r.reason or "")


def test_combine_rejects_another_key() -> None:
    with pytest.raises(ValueError, match="parallel must be a g_sensitivity_parallel result"):
        combine_g_sensitivity(parallel=g("g_sensitivity_orthogonal", 0.02), orthogonal=None)


def test_a_tilt_that_never_holds_has_no_plateau() -> None:
    # A continuous sweep -90 -> 90 deg, one sample per angle, no tilt_step_deg.
    t = np.arange(100.0)
    r = analyze_tilt(
        t_s=t,
        out=np.zeros(100),
        tilt_deg=np.linspace(-90.0, 90.0, 100),
        conditions=Conditions(gravity_orientation="parallel"),
        device=Device(),
    ).result("g_sensitivity_parallel")
    assert r.status == "inconclusive"
    assert "0 tilt plateau(s)" in (r.reason or "")


def test_a_stated_voltage_without_plateau_makes_the_error_inconclusive() -> None:
    t, y, vdd = supply_record()
    cond = Conditions(v_base_v=5.0, voltages_v=(*VOLTS, 6.0), settle_time_s=2.0)
    r = analyze_supply_steps(
        t_s=t, out=y, vdd_v=vdd, conditions=cond, device=Device(output_unit="V")
    ).result("bias_ratiometric_error")
    assert r.status == "inconclusive"
    assert "6.0" in (r.reason or "") and "voltages_v" in (r.reason or "")
    assert_allclose(r.value, 0.015, rtol=1e-9)
