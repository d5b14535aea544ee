"""Scale factor family (IEC 62047-20 5.1): hand-computed sweeps, holds and multi-run cases."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result
from gyroqual.analysis.scale_factor import (
    analyze_rate_hold,
    analyze_rate_sweep,
    scale_factor_over_temperature,
    scale_factor_ratiometric,
)

# Every expected number is exact arithmetic on a few points; only floating-point rounding
# (a few ulp of values of order 1..1e3) separates computed and hand values.
RTOL = 1e-10

# The hand sweep: x = -100, -50, 0, 50, 100 deg/s, y = 2x + 1 LSB with +5 LSB added at
# x = 100 (d = [0, 0, 0, 0, 5]):
#   sxx = 2 * (100^2 + 50^2) = 25000, sum(x d) = 500 -> a = 2 + 500/25000 = 2.02 LSB/(deg/s)
#   mean(d) = 1, mean(x) = 0                          -> b = 1 + 1 = 2 LSB
#   residuals = d - (0.02 x + 1) = [1, 0, -1, -2, 2]; SS = 10, dof = 3, s^2 = 10/3
#   se(a) = sqrt(s^2 / sxx) = sqrt(1/7500); se(b) = sqrt(s^2 / 5) = sqrt(2/3)
#   FullScale = y(100) - y(-100) = 206 - (-199) = 405 LSB (9)
#   L = residuals / 405 * 100 %; worst |L| = 2/405*100 % (at x = 50 and x = 100)
#   CW (x > 0): (50, 101), (100, 206)  -> aCW = 105/50 = 2.1
#   CCW (x < 0): (-100, -199), (-50, -99) -> aCCW = 100/50 = 2.0
#   aTYP = 2: symmetry (17) = (2.1 - 2.0)/2 * 100 = 5 %; initial variation (3) = 1 %
X = np.array([-100.0, -50.0, 0.0, 50.0, 100.0])
Y = 2 * X + 1 + np.array([0.0, 0.0, 0.0, 0.0, 5.0])
LSB = Device(output_unit="LSB", nominal_scale_factor=2.0)


def by_key(results: tuple[Result, ...]) -> dict[str, Result]:
    return {r.key: r for r in results}


def check_hand_sweep(res: dict[str, Result]) -> None:
    assert_allclose(res["scale_factor"].value, 2.02, rtol=RTOL)
    assert res["scale_factor"].unit == "LSB/(deg/s)"
    assert (res["scale_factor"].item, res["scale_factor"].clause) == ("4.4.2", "5.1.3.1")
    assert_allclose(res["scale_factor"].uncertainty, np.sqrt(1 / 7500), rtol=RTOL)
    assert_allclose(res["offset"].value, 2.0, rtol=RTOL)
    assert res["offset"].unit == "LSB"
    assert_allclose(res["offset"].uncertainty, np.sqrt(2 / 3), rtol=RTOL)
    assert_allclose(res["full_scale"].value, 405.0, rtol=RTOL)
    assert_allclose(res["linearity_error_max"].value, 2 / 405 * 100, rtol=RTOL)
    assert res["linearity_error_max"].item == "4.4.6"
    assert_allclose(res["scale_factor_cw"].value, 2.1, rtol=RTOL)
    assert_allclose(res["scale_factor_ccw"].value, 2.0, rtol=RTOL)
    # Two points per side: the line passes through both, no standard error is left.
    assert res["scale_factor_cw"].uncertainty is None
    assert_allclose(res["symmetry_error"].value, 5.0, rtol=RTOL)
    assert_allclose(res["initial_scale_factor_variation"].value, 1.0, rtol=RTOL)
    # Standard error of (3): se(a) / aTYP * 100.
    assert_allclose(
        res["initial_scale_factor_variation"].uncertainty, np.sqrt(1 / 7500) / 2 * 100, rtol=RTOL
    )
    for r in res.values():
        assert r.status == "ok"
        json.dumps(dict(r.inputs))


def test_points_file_by_hand() -> None:
    out = analyze_rate_sweep(rate_dps=X, out=Y, conditions=Conditions(), device=LSB)
    check_hand_sweep(by_key(out.results))
    # two steps each side: stated, below the n >= 5 that 5.1.3.1 prefers
    sf = by_key(out.results)["scale_factor"].inputs
    assert (sf["steps_cw"], sf["steps_ccw"], sf["steps_as_5_1_3_1"]) == (2, 2, False)
    s = out.series["sweep"]
    assert_allclose(
        s.columns["linearity_error_pct"], np.array([1, 0, -1, -2, 2]) / 405 * 100, atol=1e-12
    )
    assert_allclose(s.columns["fit"], 2.02 * X + 2.0, rtol=RTOL)
    assert_allclose([s.meta["cw"]["slope"], s.meta["ccw"]["slope"]], [2.1, 2.0], rtol=RTOL)
    json.dumps(s.to_json())


def test_time_series_drops_settling_and_averages() -> None:
    # Each step: 10 samples at dt = 0.5 s (exact in binary). The first 4 (2.0 s = settle
    # time) carry a 1e4 LSB transient that must be dropped; the other 6 are y_i +/- 0.1
    # alternating, mean y_i, sample std sqrt(6 * 0.01 / 5) = sqrt(0.012).
    wiggle = np.array([1e4, 1e4, 1e4, 1e4, 0.1, -0.1, 0.1, -0.1, 0.1, -0.1])
    rate = np.repeat(X, 10)
    out = np.repeat(Y, 10) + np.tile(wiggle, X.size)
    t = np.arange(rate.size) * 0.5
    res = analyze_rate_sweep(
        rate_dps=rate, out=out, t_s=t, conditions=Conditions(settle_time_s=2.0), device=LSB
    )
    check_hand_sweep(by_key(res.results))
    s = res.series["sweep"]
    assert_allclose(s.columns["out_mean"], Y, rtol=RTOL)
    assert_allclose(s.columns["n"], 6)
    assert_allclose(s.columns["out_std"], np.sqrt(0.012), rtol=1e-9)


def test_time_axis_from_sample_rate() -> None:
    # Same record without t_s: 2 Hz sample rate gives the same dt = 0.5 s.
    wiggle = np.array([1e4, 1e4, 1e4, 1e4, 0.1, -0.1, 0.1, -0.1, 0.1, -0.1])
    res = analyze_rate_sweep(
        rate_dps=np.repeat(X, 10),
        out=np.repeat(Y, 10) + np.tile(wiggle, X.size),
        conditions=Conditions(settle_time_s=2.0, sample_rate_hz=2.0),
        device=LSB,
    )
    check_hand_sweep(by_key(res.results))


def test_ratiometric_normalisation_with_vdd() -> None:
    # A ratiometric device at VBASE = 5 V: raw output y_raw = y * Vsupply / VBASE (the inverse
    # of (18)). The steps were logged at supplies 4, 4.5, 5, 5.5, 6 V; normalising with the
    # measured vdd must return the hand sweep exactly.
    vdd = np.array([4.0, 4.5, 5.0, 5.5, 6.0])
    raw = Y * vdd / 5.0
    dev = Device(output_unit="LSB", nominal_scale_factor=2.0, ratiometric=True)
    res = analyze_rate_sweep(
        rate_dps=X, out=raw, vdd_v=vdd, conditions=Conditions(v_base_v=5.0), device=dev
    )
    r = by_key(res.results)
    check_hand_sweep(r)
    assert r["scale_factor"].inputs["ratiometric_normalisation"].startswith("y = yRAW")
    # Without normalisation (device not ratiometric) the raw data give their own slope:
    # raw = [-159.2, -89.1, 1, 111.1, 247.2], sum(x raw) = 15920 + 4455 + 0 + 5555 + 24720
    # = 50650, / sxx 25000 = 2.026.
    plain = by_key(
        analyze_rate_sweep(
            rate_dps=X, out=raw, vdd_v=vdd, conditions=Conditions(), device=LSB
        ).results
    )
    assert_allclose(plain["scale_factor"].value, 2.026, rtol=RTOL)


def test_ratiometric_without_vbase_names_the_field() -> None:
    dev = Device(output_unit="V", ratiometric=True)
    with pytest.raises(ValueError, match=r"conditions\.v_base_v"):
        analyze_rate_sweep(
            rate_dps=X, out=Y, vdd_v=np.full(5, 5.0), conditions=Conditions(), device=dev
        )


def test_ratiometric_without_vdd_is_recorded() -> None:
    dev = Device(output_unit="V", ratiometric=True)
    res = by_key(analyze_rate_sweep(rate_dps=X, out=Y, conditions=Conditions(), device=dev).results)
    assert "not applied" in res["scale_factor"].inputs["ratiometric_normalisation"]
    assert res["scale_factor"].unit == "V/(deg/s)"
    assert res["offset"].unit == "V"


def test_dps_output_units_and_missing_atyp() -> None:
    # A deg/s output: dimensionless scale factor, offset in deg/s. No aTYP: (3) and (17)
    # cannot be computed and say why.
    res = by_key(
        analyze_rate_sweep(rate_dps=X, out=Y, conditions=Conditions(), device=Device()).results
    )
    assert res["scale_factor"].unit == "(deg/s)/(deg/s)"
    assert res["offset"].unit == "deg/s"
    for key in ("symmetry_error", "initial_scale_factor_variation"):
        assert res[key].status == "inconclusive"
        assert "nominal_scale_factor" in res[key].reason


def test_one_sided_sweep_has_no_ccw_line() -> None:
    # Rates 0, 50, 100 only: y = 2x + 1 exactly, so a = 2, b = 1, FullScale = 201 - 1 = 200.
    x = np.array([0.0, 50.0, 100.0])
    res = by_key(
        analyze_rate_sweep(rate_dps=x, out=2 * x + 1, conditions=Conditions(), device=LSB).results
    )
    assert_allclose([res["scale_factor"].value, res["offset"].value], [2.0, 1.0], rtol=RTOL)
    assert_allclose(res["full_scale"].value, 200.0, rtol=RTOL)
    assert res["scale_factor_cw"].status == "ok"
    assert res["scale_factor_ccw"].status == "inconclusive"
    assert "CCW" in res["scale_factor_ccw"].reason
    assert res["symmetry_error"].status == "inconclusive"


def test_too_few_points_is_inconclusive() -> None:
    res = analyze_rate_sweep(
        rate_dps=[-100.0, 100.0], out=[-199.0, 201.0], conditions=Conditions(), device=LSB
    )
    assert {r.status for r in res.results} == {"inconclusive"}
    assert all("at least 3" in r.reason for r in res.results)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rate_dps": [], "out": []}, "rate_dps is empty"),
        ({"rate_dps": X, "out": Y[:4]}, "out has 4 samples"),
        ({"rate_dps": X, "out": np.r_[Y[:2], np.nan, Y[3:]]}, "out must be finite; sample 2"),
        ({"rate_dps": X, "out": Y, "t_s": [0.0, 1.0, 1.0, 2.0, 3.0]}, "t_s must increase"),
        ({"rate_dps": X, "out": Y, "t_s": [0.0, 1.0]}, "t_s has 2 samples"),
    ],
)
def test_sweep_bad_input(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        analyze_rate_sweep(**kwargs, conditions=Conditions(), device=LSB)


# ----------------------------------------------------------------------- rate hold (10)(11)


def hold_record() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # Rest (x = 0) for 8 samples, then +100 deg/s for 16 samples, dt = 0.25 s.
    # On the hold: y = 201 + [+1, -1, +1, -1, ...] LSB, so mean 201 and rms deviation 1.
    rate = np.r_[np.zeros(8), np.full(16, 100.0)]
    out = np.r_[np.ones(8), 201.0 + np.tile([1.0, -1.0], 8)]
    return rate, out, np.arange(rate.size) * 0.25


def test_stability_of_alternating_sequence() -> None:
    # delta = rms / FullScale * 100 = 1 / 400 * 100 = 0.25 % (FullScale passed as 400 LSB);
    # standard error of the rms from s = 16 samples: 0.25 / sqrt(2 * 15).
    rate, out, t = hold_record()
    res = analyze_rate_hold(
        rate_dps=rate,
        out=out,
        t_s=t,
        conditions=Conditions(),
        device=LSB,
        full_scale=400.0,
        full_scale_source="sweep run 7",
    )
    (r,) = res.results  # the rest plateau is not a held rate
    assert r.key == "scale_factor_stability" and r.qualifier == "x=100 deg/s"
    assert (r.item, r.clause, r.unit) == ("4.4.7", "5.1.3.7", "%")
    assert_allclose(r.value, 0.25, rtol=RTOL)
    assert_allclose(r.uncertainty, 0.25 / np.sqrt(30), rtol=RTOL)
    assert r.inputs["full_scale_source"] == "sweep run 7"
    assert_allclose(res.series["hold"].columns["stability_pct"], [0.25], rtol=RTOL)
    # the samples over time for the figure: the 16 held samples as deviations +/-1 LSB from
    # their mean, +/-0.25 % of the 400 LSB full scale, whose rms is the stability
    trace = res.series["hold_trace"].columns
    assert_allclose(trace["out_dev"], np.tile([1.0, -1.0], 8), rtol=RTOL)
    assert_allclose(trace["deviation_pct"], np.tile([0.25, -0.25], 8), rtol=RTOL)
    assert_allclose(np.sqrt(np.mean(trace["deviation_pct"] ** 2)), r.value, rtol=RTOL)
    assert_allclose(trace["t_s"], t[8:], rtol=RTOL)
    assert set(trace["rate_dps"]) == {100.0}


def test_stability_with_interval_r_and_samples_s() -> None:
    # r = 0.5 s = 2 samples: each y_ij averages a (+1, -1) pair, so the fast alternation
    # vanishes. Add a slow +/-0.5 alternation per pair: block means 201.5, 200.5, ... ->
    # rms 0.5. s = 4 takes the first 4 blocks. FullScale from the device:
    # 2 * 100 deg/s * 2 LSB/(deg/s) = 400 LSB -> delta = 0.5 / 400 * 100 = 0.125 %.
    rate, out, t = hold_record()
    out[8:] += np.repeat(np.tile([0.5, -0.5], 4), 2)
    dev = Device(output_unit="LSB", scale_factor=2.0, measurement_range_dps=100.0)
    cond = Conditions(stability_sample_interval_s=0.5, stability_samples=4)
    (r,) = analyze_rate_hold(rate_dps=rate, out=out, t_s=t, conditions=cond, device=dev).results
    assert_allclose(r.value, 0.125, rtol=RTOL)
    assert r.inputs["n_samples"] == 4
    assert "2 * measurement_range_dps" in r.inputs["full_scale_source"]
    # s = 9 blocks do not fit in the 8 available: inconclusive, saying so.
    cond9 = Conditions(stability_sample_interval_s=0.5, stability_samples=9)
    (r9,) = analyze_rate_hold(rate_dps=rate, out=out, t_s=t, conditions=cond9, device=dev).results
    assert r9.status == "inconclusive" and "only 8 of s = 9" in r9.reason


def test_stability_without_full_scale_is_inconclusive() -> None:
    rate, out, t = hold_record()
    (r,) = analyze_rate_hold(
        rate_dps=rate, out=out, t_s=t, conditions=Conditions(), device=LSB
    ).results
    assert r.status == "inconclusive" and "FullScale unknown" in r.reason


def test_stability_two_held_rates_and_only_rest() -> None:
    # +100 and -100 deg/s holds, each +/-1 alternating: 0.25 % each with FullScale 400.
    rate = np.r_[np.full(8, 100.0), np.full(8, -100.0)]
    out = np.r_[201 + np.tile([1.0, -1.0], 4), -199 + np.tile([1.0, -1.0], 4)]
    t = np.arange(16) * 0.25
    res = analyze_rate_hold(
        rate_dps=rate, out=out, t_s=t, conditions=Conditions(), device=LSB, full_scale=400.0
    )
    assert [r.qualifier for r in res.results] == ["x=100 deg/s", "x=-100 deg/s"]
    assert_allclose([r.value for r in res.results], [0.25, 0.25], rtol=RTOL)
    (rest,) = analyze_rate_hold(
        rate_dps=np.zeros(8),
        out=np.ones(8),
        t_s=t[:8],
        conditions=Conditions(),
        device=LSB,
        full_scale=400.0,
    ).results
    assert rest.status == "inconclusive" and "rest" in rest.reason


def test_hold_needs_time_axis() -> None:
    rate, out, _ = hold_record()
    with pytest.raises(ValueError, match="t_s is required"):
        analyze_rate_hold(
            rate_dps=rate, out=out, conditions=Conditions(), device=LSB, full_scale=400.0
        )


# ----------------------------------------------------------------------- multi-run (4)(6)(7)


def test_scale_factor_over_temperature_by_hand() -> None:
    # T = -15, 25, 65 degC (centred on 25, spacing 40); aT = 1.98, 2.00, 2.03; aBASE = 2.
    # (4): (aT - aBASE)/aBASE = -1 %, 0 %, +1.5 % -> min -1 % at -15, max 1.5 % at 65.
    # (6): dx = [-40, 0, 40], sxx = 3200, sxy = 40 * (2.03 - 1.98) = 2.0
    #      slope = 2/3200 = 6.25e-4 per degC -> / aBASE * 100 = 0.03125 %/degC.
    #      residuals = [1, -2, 1] / 600, SS = 6/360000 = 1/60000, dof = 1:
    #      se = sqrt(1/60000/3200) per degC -> / 2 * 100 %/degC.
    res = by_key(
        scale_factor_over_temperature(
            temperatures_degc=[-15.0, 25.0, 65.0],
            scale_factors=[1.98, 2.0, 2.03],
            a_base=2.0,
            t_base_degc=25.0,
        )
    )
    assert_allclose(res["scale_factor_temp_variation_min"].value, -1.0, rtol=RTOL)
    assert res["scale_factor_temp_variation_min"].inputs["at_temperature_degc"] == -15.0
    assert_allclose(res["scale_factor_temp_variation_max"].value, 1.5, rtol=RTOL)
    c = res["scale_factor_temp_coefficient"]
    assert (c.item, c.clause, c.unit) == ("4.4.4", "5.1.3.4", "%/degC")
    assert_allclose(c.value, 0.03125, rtol=RTOL)
    assert_allclose(c.uncertainty, np.sqrt(1 / 60000 / 3200) / 2 * 100, rtol=1e-9)


def test_temperature_coefficient_needs_two_temperatures() -> None:
    res = by_key(
        scale_factor_over_temperature(temperatures_degc=[25.0], scale_factors=[2.0], a_base=2.0)
    )
    assert res["scale_factor_temp_coefficient"].status == "inconclusive"


def test_ratiometric_error_by_hand() -> None:
    # V = 4.5, 5, 5.5 V, VBASE = 5 V, aBASE = 2: ideal aV = 2 V/5 = 1.8, 2.0, 2.2.
    # Measured 1.81, 2.00, 2.18 -> (7) e = [0.01, 0, -0.02] / 2 * 100 = [0.5, 0, -1] %.
    # Worst |e| = 1 % at 5.5 V (signed -1 %).
    (r,) = scale_factor_ratiometric(
        voltages_v=[4.5, 5.0, 5.5], scale_factors=[1.81, 2.0, 2.18], a_base=2.0, v_base_v=5.0
    )
    assert (r.key, r.item, r.clause, r.unit) == (
        "scale_factor_ratiometric_error",
        "4.4.5",
        "5.1.3.5",
        "%",
    )
    assert_allclose(r.value, 1.0, rtol=RTOL)
    assert r.inputs["worst_voltage_v"] == 5.5
    assert_allclose(r.inputs["worst_signed_pct"], -1.0, rtol=RTOL)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda: scale_factor_over_temperature(
                temperatures_degc=[], scale_factors=[], a_base=2.0
            ),
            "temperatures_degc is empty",
        ),
        (
            lambda: scale_factor_over_temperature(
                temperatures_degc=[1.0, 2.0], scale_factors=[2.0], a_base=2.0
            ),
            "scale_factors has 1",
        ),
        (
            lambda: scale_factor_over_temperature(
                temperatures_degc=[1.0], scale_factors=[2.0], a_base=0.0
            ),
            "a_base",
        ),
        (
            lambda: scale_factor_ratiometric(
                voltages_v=[5.0], scale_factors=[np.nan], a_base=2.0, v_base_v=5.0
            ),
            "scale_factors must be finite",
        ),
        (
            lambda: scale_factor_ratiometric(
                voltages_v=[5.0], scale_factors=[2.0], a_base=2.0, v_base_v=0.0
            ),
            "v_base_v",
        ),
        (
            lambda: scale_factor_ratiometric(
                voltages_v=[-5.0], scale_factors=[2.0], a_base=2.0, v_base_v=5.0
            ),
            "voltages_v",
        ),
    ],
)
def test_multi_run_bad_input(call, match) -> None:
    with pytest.raises(ValueError, match=match):
        call()
