"""Simulated DUTs the plateau finder and the cross-axis bias must not get wrong.

Thermal loops (IEC 62047-20 5.3.4.4 e) with unequal legs (each leg in m steps of its own
size), odd step orders and a plateau held off its planned level; cross-axis runs (5.2.5)
whose zero-rate output steps between the x and y mountings. Each run's results either
recover the simulator's truth within the tolerances of ``tolerances.py`` or are
inconclusive with the reason that names what is wrong.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gyroqual.analysis.procedures import analyze_run
from gyroqual.cli.analyze import result_json
from gyroqual.runfiles.meta import RunMeta
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import SimulatedRun, simulate, thermal_profile

_spec = importlib.util.spec_from_file_location(
    "simulate_tolerances", Path(__file__).with_name("tolerances.py")
)
assert _spec is not None and _spec.loader is not None
tolerances = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tolerances)

THERMAL = ("bias_temp_sensitivity_min", "bias_temp_sensitivity_max", "bias_temp_coefficient")


def _analyse(run: SimulatedRun) -> dict[str, dict[str, Any]]:
    meta = RunMeta.model_validate(run.meta)
    analysis = analyze_run(
        run.kind, run.channels, conditions=meta.conditions, device=meta.to_device()
    )
    return {r.key: result_json(r) for r in analysis.results}


def _recovers(run: SimulatedRun, params: GyroParams) -> list[str]:
    """Every result with a truth is ok and within its tolerance; the keys checked."""
    results = _analyse(run)
    info = {**run.info, "sample_rate_hz": run.sample_rate_hz}
    for key, t in run.truth.items():
        r = results[key]
        assert r["status"] == "ok", f"{key}: {r['reason']}"
        assert r["uncertainty"] is not None and r["uncertainty"] > 0, key
        tol, why = tolerances.tolerance(
            key, None, t["value"], r, params, run.meta["conditions"], info
        )
        err = r["value"] - t["value"]
        assert abs(err) <= tol, f"{key} = {r['value']:.6g}, truth {t['value']:.6g} ({why})"
    return sorted(run.truth)


def test_thermal_profile_with_unequal_legs() -> None:
    # TBASE 25, TMAX 85, TMIN -40, m = 3: hot steps (85 - 25)/3 = 20, cold (25 + 40)/3 = 65/3.
    levels = thermal_profile(25, 85, -40, 20, cold_step=65 / 3)
    expected = [25, 45, 65, 85, 65, 45, 25, 25 - 65 / 3, 25 - 130 / 3, -40]
    expected += [25 - 130 / 3, 25 - 65 / 3, 25]
    np.testing.assert_allclose(levels, expected, atol=1e-12)


@pytest.mark.parametrize("plan", ["extremes", "temperatures"])
def test_unequal_legs_recover_the_truth(plan: str) -> None:
    """m = 3 per leg, 20 degC hot steps and 21.67 degC cold steps, stated as TMAX/TMIN/m or
    as the profile in time order: every plateau is found at its own level, no
    temp_step_degc needed, and the truth comes back."""
    params = GyroParams()
    run = simulate("thermal", seed=5, params=params, t_min_degc=-40.0, steps_per_leg=3, plan=plan)
    assert "temp_step_degc" not in run.meta["conditions"]
    assert run.info["steps_degc"] == {"hot": 20.0, "cold": 65.0 / 3.0}
    assert _recovers(run, params) == sorted([*THERMAL, "bias_hysteresis"])
    inputs = _analyse(run)["bias_temp_coefficient"]["inputs"]
    np.testing.assert_allclose(inputs["levels_degc"], run.info["levels_degc"], atol=1e-9)
    # The three TBASE plateaus (start, after the hot leg, after the cold leg) stay apart.
    assert inputs["legs"].count(0) == 1 and len(inputs["levels_degc"]) == 13


def _all_inconclusive_naming(results: dict[str, Any], *fragments: str) -> None:
    """Every thermal result and the hysteresis is inconclusive, its reason naming each of
    ``fragments``."""
    for key in (*THERMAL, "bias_hysteresis"):
        r = results[key]
        assert r["status"] == "inconclusive", key
        for text in fragments:
            assert text in r["reason"], (key, text)


def test_unequal_legs_on_a_grid_plan_are_never_mislabelled() -> None:
    """The same loop stated only as a 20 degC grid from TBASE (5, -15, -35 degC below it):
    the cold-leg plateaus (3.33, -18.33, -40 degC) lie off the grid by more than the 1 degC
    tolerance; they are named and every result is inconclusive, never a number at the wrong
    level with status ok."""
    run = simulate("thermal", seed=5, t_min_degc=-40.0, steps_per_leg=3, plan="grid")
    results = _analyse(run)
    _all_inconclusive_naming(
        results,
        "measured 3.3",
        "off its planned level 5 degC",
        "measured -18.3",
        "planned level -15 degC",
        "measured -40.00 degC is off its planned level -35 degC",
    )
    off = results["bias_temp_coefficient"]["inputs"]["off_label_plateaus"]
    assert len(off) == 5  # 3.33 and -18.33 twice each, -40 once
    assert all(o["t_stop_s"] > o["t_start_s"] for o in off)


def test_odd_step_order_recovers_the_truth() -> None:
    """Levels out of the usual order (a hot leg that overshoots and comes back, a cold leg
    visited from the bottom first): matched in time order to the stated profile."""
    params = GyroParams()
    levels = [25.0, 65.0, 45.0, 85.0, 25.0, -35.0, 5.0, -15.0, 25.0]
    run = simulate("thermal", seed=8, params=params, levels_degc=levels)
    assert _recovers(run, params) == sorted([*THERMAL, "bias_hysteresis"])
    legs = _analyse(run)["bias_hysteresis"]["inputs"]["legs"]
    assert legs == [0, 1, -1, 1, -1, -1, 1, -1, 1]


def test_a_plateau_off_its_label_is_not_used_as_it() -> None:
    """Plateau 8 of the loop (planned -15 degC on the way down) held at -17.5 degC: it is
    named with its time span and measured temperature and every result is inconclusive."""
    levels = thermal_profile(25, 85, -35, 20)
    offsets = [0.0] * len(levels)
    offsets[8] = -2.5
    run = simulate("thermal", seed=3, plateau_offsets_degc=offsets)
    assert run.info["off_label_plateaus"] == [
        {"plateau": 8, "level_degc": -15.0, "held_degc": -17.5}
    ]
    results = _analyse(run)
    _all_inconclusive_naming(
        results, "measured -17.5", "planned level -15 degC", "t = ", "temp_tolerance_degc = 1"
    )
    off = results["bias_hysteresis"]["inputs"]["off_label_plateaus"]
    assert len(off) == 1 and abs(off[0]["temp_degc"] + 17.5) < 0.05
    # A chamber tolerance of 3 degC (stated) accepts it: the truth, now at the temperature
    # really held, comes back.
    params = GyroParams()
    run = simulate("thermal", seed=3, params=params, plateau_offsets_degc=offsets)
    run.meta["conditions"]["temp_tolerance_degc"] = 3.0
    results = _analyse(run)
    assert all(results[k]["status"] == "ok" for k in (*THERMAL, "bias_hysteresis"))


def test_fewer_plateaus_than_planned() -> None:
    """The record stops during the last ramp (the final TBASE plateau is missing): 12 of 13
    planned plateaus, every result inconclusive with that reason."""
    run = simulate("thermal", seed=4)
    t = run.channels["t"]
    keep = t < t[-1] - 150.0  # the last 120 s plateau and the end of its ramp
    run.channels.update({k: v[keep] for k, v in run.channels.items()})
    results = _analyse(run)
    for key in (*THERMAL, "bias_hysteresis"):
        r = results[key]
        assert r["status"] == "inconclusive", key
        assert "12 of 13 planned plateaus found" in r["reason"]
        assert "25 degC (plateau 13 of the plan)" in r["reason"]


def test_cross_axis_remount_bias_step() -> None:
    """The zero-rate output steps by 0.5 deg/s between the x and y mountings and only +w is
    applied (no -w to cancel a bias error): each axis's own rest step gives the truth. One
    bias averaged over both rests would be off by 0.25 deg/s, i.e. 0.25 % at 100 deg/s,
    far beyond the tolerance (4 x 0.002 % = 0.008 %)."""
    params = GyroParams(cross_axis_kx=0.01, cross_axis_ky=-0.02)
    run = simulate(
        "cross_axis", seed=6, params=params, rates_dps=[100.0], remount_bias_step_dps=0.5
    )
    assert _recovers(run, params) == ["cross_axis_kx", "cross_axis_ky", "cross_axis_max"]
    results = _analyse(run)
    a = params.scale_factor_out_per_dps
    b_x = results["cross_axis_kx"]["inputs"]["bias"]
    b_y = results["cross_axis_ky"]["inputs"]["bias"]
    # The two mountings' zero-rate outputs differ by the step, in output units (a * 0.5).
    assert abs((b_y - b_x) - 0.5 * a) < 0.01 * a


def test_slow_ramps_and_a_grid_plan_recover_the_truth() -> None:
    """A chamber ramping at 1 degC/min (20 min per 20 degC step, longer than the 120 s
    holds) stated only as a 20 degC grid: the ramps, which stay within the 0.5 degC
    stillness band of a running mean for up to a minute, are not plateaus (their trend is
    the whole band), and the 13 plateaus on the grid give the truth."""
    params = GyroParams()
    run = simulate(
        "thermal", seed=9, params=params, ramp_degc_per_min=1.0, sample_rate_hz=2.0, plan="grid"
    )
    assert set(run.meta["conditions"]) >= {"temp_step_degc"}
    assert "temperatures_degc" not in run.meta["conditions"]
    assert _recovers(run, params) == sorted([*THERMAL, "bias_hysteresis"])
    inputs = _analyse(run)["bias_hysteresis"]["inputs"]
    assert inputs["plateaus"] == 13 and inputs["unplanned_plateaus"] == []
