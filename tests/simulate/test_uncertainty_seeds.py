"""Seed study of the stated uncertainties ("where the method allows, an uncertainty").

Over K seeds of the simulator the normalised errors ``z = (estimate - truth) / u`` of a
result must have an rms in [0.5, 2]. Why the band: with an honest standard uncertainty z
has unit variance, and for K = 12 independent Gaussian z the rms lies in [0.43, 1.66] with
probability 0.998 (``sqrt(chi2_12 / 12)``, 0.1 % and 99.9 % quantiles); below 0.5 u is
overstated about twice, above 2 understated twice, which is what the batch-means
uncertainties were (nominal bias errors 3.8x to 16x u, thermal ~5x, ARW ~3x), and the bias
temperature coefficient's fit residual error (z rms about 0.05). K = 12 keeps
the study under 20 s on this machine (short records: a static run is 600 s warm-up + 600 s
at 50 Hz); the seeds are fixed, so the outcome is reproducible. Truths are the simulator's
(noise-free means, model N and B).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from gyroqual.analysis.procedures import analyze_run
from gyroqual.analysis.results import Result
from gyroqual.analysis.scale_factor import scale_factor_over_temperature, scale_factor_ratiometric
from gyroqual.domain.verdicts import DecisionRule, Limit, judge_item
from gyroqual.runfiles.meta import RunMeta
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

K_SEEDS = 12
BAND = (0.5, 2.0)
#: A gyro where rate random walk (60 deg/h/sqrt(h)) and quantisation (1e-4 deg) show: the
#: worst case for the batch means of a bias window (16x) and for the ARW line reading.
HARD = GyroParams(quantization_noise_deg=1e-4, rate_random_walk_deg_per_h_per_sqrt_h=60.0)


def _z(kind: str, params: GyroParams, keys: list[str], **options: Any) -> dict[str, np.ndarray]:
    """key[:qualifier] -> the K normalised errors of that result (NaN if no value or no u)."""
    z: dict[str, list[float]] = {k: [] for k in keys}
    for seed in range(500, 500 + K_SEEDS):
        run = simulate(kind, seed=seed, params=params, **options)
        meta = RunMeta.model_validate(run.meta)
        analysis = analyze_run(
            kind, run.channels, conditions=meta.conditions, device=meta.to_device()
        )
        for k in keys:
            key, _, qual = k.partition(":")
            r = next(r for r in analysis.results if r.key == key and (r.qualifier or "") == qual)
            truth = run.truth[key]["value"]
            if isinstance(truth, dict):
                truth = truth[qual]
            ok = r.value is not None and r.uncertainty is not None and r.uncertainty > 0
            z[k].append((r.value - truth) / r.uncertainty if ok else math.nan)  # type: ignore[operator]
    return {k: np.array(v) for k, v in z.items()}


def _check(z: dict[str, np.ndarray]) -> None:
    for k, v in z.items():
        assert np.all(np.isfinite(v)), f"{k}: a seed gave no value or no uncertainty: {v}"
        rms = float(np.sqrt(np.mean(v**2)))
        assert BAND[0] <= rms <= BAND[1], f"{k}: rms z = {rms:.2f} over {K_SEEDS} seeds, z = {v}"


@pytest.mark.parametrize("params", [GyroParams(), HARD], ids=["default", "rrw60"])
def test_static_bias_and_noise_uncertainties(params: GyroParams) -> None:
    keys = ["nominal_bias", "arw", "arw:model_fit"]
    if params is HARD:
        keys.append("bias_instability:model_fit")
    _check(_z("static", params, keys, warmup_s=600.0, data_length_s=600.0, sample_rate_hz=50.0))


def test_thermal_supply_and_power_cycle_uncertainties() -> None:
    thermal = ["bias_temp_sensitivity_min", "bias_temp_sensitivity_max", "bias_hysteresis"]
    # the coefficient's u was the fit's residual error, ~21x the seed spread (the residuals
    # are the bias curve's hysteresis and curvature, the same every time)
    thermal.append("bias_temp_coefficient")
    _check(_z("thermal", GyroParams(), thermal))
    _check(_z("thermal", HARD, ["bias_temp_coefficient"]))  # with rate random walk: wander
    _check(_z("supply_steps", GyroParams(), ["bias_ratiometric_error"]))
    _check(_z("power_cycles", GyroParams(), ["bias_repeatability_min", "bias_repeatability_max"]))


def test_sweep_full_scale_and_linearity_uncertainties() -> None:
    """4.4.6 (5.1.3.6): FullScale and the worst linearity error carry the step means' noise
    propagated through (8)(9); truth: the same formulas on the noise-free step means."""
    _check(_z("rate_sweep", GyroParams(), ["full_scale", "linearity_error_max"]))


@pytest.mark.parametrize("params", [GyroParams(), HARD], ids=["default", "rrw60"])
def test_noise_level_uncertainties(params: GyroParams) -> None:
    """4.4.18 / 4.4.19 (5.4.5.1): the chi-squared (EDF) uncertainty of a band rms; truth: the
    rms of the model PSD over the band (``simulate.procedures.noise_truth``)."""
    keys = ["in_band_noise", "noise_density", "broadband_noise"]
    _check(_z("static", params, keys, warmup_s=600.0, data_length_s=600.0, sample_rate_hz=50.0))


def _sweep(seed: int, *, drop_vdd: bool = False, **options: float) -> tuple[float, float]:
    """(slope, its step-noise uncertainty) of one simulated sweep (5.1.3.1)."""
    run = simulate("rate_sweep", seed=seed, **options)
    meta = RunMeta.model_validate(run.meta)
    channels = {k: v for k, v in run.channels.items() if not (drop_vdd and k == "vdd")}
    r = analyze_run(
        "rate_sweep", channels, conditions=meta.conditions, device=meta.to_device()
    ).result("scale_factor")
    assert r.value is not None
    return r.value, float(r.inputs["slope_u_step_noise"])


def test_scale_factor_temperature_and_ratiometric_uncertainties() -> None:
    """4.4.4 (5.1.3.3 (4)) and 4.4.5 (5.1.3.5 (7)) from K sets of independent sweeps: the
    slopes' step-noise uncertainties propagated through the ratio a_i / aBASE. Truth (hand,
    ``simulate.model``): (aT - aBASE) / aBASE = tc (T - TBASE); (7) = (V / VBASE) e_a (V -
    VBASE) with e_a the model's ``sf_supply_error_per_v``."""
    p = GyroParams()
    temps = [-35.0, -5.0, 25.0, 55.0, 85.0]
    volts = [4.5, 5.0, 5.5]
    var = [p.sf_tempco_per_degc * (t - 25.0) * 100 for t in temps]
    e7 = max(abs(v / 5.0 * p.sf_supply_error_per_v * (v - 5.0) * 100) for v in volts)
    z: dict[str, list[float]] = {"min": [], "max": [], "ratiometric": []}
    for seed in range(700, 700 + K_SEEDS):
        a, u = zip(*(_sweep(seed * 10 + i, temp_degc=t) for i, t in enumerate(temps)), strict=True)
        got = {
            r.key: r
            for r in scale_factor_over_temperature(
                temperatures_degc=temps,
                scale_factors=a,
                a_base=a[2],
                t_base_degc=25.0,
                scale_factor_uncertainties=u,
                a_base_uncertainty=u[2],
                a_base_index=2,
            )
        }
        for side, truth in (("min", min(var)), ("max", max(var))):
            r = got[f"scale_factor_temp_variation_{side}"]
            assert r.uncertainty is not None and r.uncertainty > 0
            assert r.inputs["coverage_factor_k"] == 2.0 and r.inputs["uncertainty_method"]
            z[side].append((r.value - truth) / r.uncertainty)  # type: ignore[operator]
        a, u = zip(
            *(_sweep(seed * 10 + 5 + i, drop_vdd=True, supply_v=v) for i, v in enumerate(volts)),
            strict=True,
        )
        (r,) = scale_factor_ratiometric(
            voltages_v=volts,
            scale_factors=a,
            a_base=a[1],
            v_base_v=5.0,
            scale_factor_uncertainties=u,
            a_base_uncertainty=u[1],
            a_base_index=1,
        )
        assert r.uncertainty is not None and r.uncertainty > 0
        z["ratiometric"].append((r.value - e7) / r.uncertainty)  # type: ignore[operator]
    _check({k: np.array(v) for k, v in z.items()})


def test_resolution_uncertainty_covers_the_truth() -> None:
    """4.4.25 (5.6): the result is one of the tested increments, so over seeds it does not
    scatter (no spread to compare u with); what u must do is cover the grid: the truth (the
    same rule on the noise-free output, ``simulate.procedures.resolution_truth``) lies
    within U = 2 u of the value for every seed, and u is at least the rms distance
    (d_found - d_below) / sqrt(3) of the reported upper end from the bracketed threshold."""
    for seed in range(800, 800 + K_SEEDS):
        run = simulate("resolution", seed=seed)
        meta = RunMeta.model_validate(run.meta)
        r = analyze_run(
            "resolution", run.channels, conditions=meta.conditions, device=meta.to_device()
        ).result("resolution")
        assert r.status == "ok" and r.value is not None and r.uncertainty is not None
        below, found = r.inputs["resolution_interval_dps"]
        assert found == r.value
        assert r.uncertainty >= (found - below) / math.sqrt(3.0)
        assert abs(r.value - run.truth["resolution"]["value"]) <= 2.0 * r.uncertainty


def _judged_results() -> list[Result]:
    """One real result of each item that gained an uncertainty (simulated runs, seed 900)."""
    out: list[Result] = []
    for kind, keys, options in (
        ("rate_sweep", ("linearity_error_max",), {}),
        (
            "static",
            ("in_band_noise", "broadband_noise"),
            {"warmup_s": 600.0, "data_length_s": 600.0, "sample_rate_hz": 50.0},
        ),
        ("resolution", ("resolution",), {}),
    ):
        run = simulate(kind, seed=900, **options)
        meta = RunMeta.model_validate(run.meta)
        analysis = analyze_run(
            kind, run.channels, conditions=meta.conditions, device=meta.to_device()
        )
        out.extend(analysis.result(k) for k in keys)
    temps = [-35.0, 25.0, 85.0]
    a, u = zip(*(_sweep(910 + i, temp_degc=t) for i, t in enumerate(temps)), strict=True)
    out.extend(
        r
        for r in scale_factor_over_temperature(
            temperatures_degc=temps,
            scale_factors=a,
            a_base=a[1],
            scale_factor_uncertainties=u,
            a_base_uncertainty=u[1],
            a_base_index=1,
        )
        if r.key == "scale_factor_temp_variation_max"
    )
    volts = [4.5, 5.0, 5.5]
    a, u = zip(
        *(_sweep(920 + i, drop_vdd=True, supply_v=v) for i, v in enumerate(volts)), strict=True
    )
    out.extend(
        scale_factor_ratiometric(
            voltages_v=volts,
            scale_factors=a,
            a_base=a[1],
            v_base_v=5.0,
            scale_factor_uncertainties=u,
            a_base_uncertainty=u[1],
            a_base_index=1,
        )
    )
    return out


def test_guarded_rule_works_on_the_items_that_gained_an_uncertainty() -> None:
    """ISO 14253-1 with U = 2 u: a max limit 1.5 u above the value is a pass under the simple
    rule and inconclusive under the guarded one; 3 u above, a guarded pass; 3 u below, a
    guarded fail. For 4.4.4, 4.4.5, 4.4.6, 4.4.18, 4.4.19 and 4.4.25."""
    results = _judged_results()
    assert sorted({r.item for r in results}) == sorted(
        ["4.4.4", "4.4.5", "4.4.6", "4.4.18", "4.4.19", "4.4.25"]
    )
    for r in results:
        assert r.status == "ok" and r.value is not None and r.uncertainty is not None
        assert r.uncertainty > 0 and r.inputs["uncertainty_method"], r.key
        v, u = abs(r.value), r.uncertainty

        def verdict(limit_max: float, rule: DecisionRule, r: Result = r) -> str:
            return judge_item(Limit(r.item, r.unit, max=limit_max), (r,), rule=rule).verdict

        assert verdict(v + 1.5 * u, "simple") == "pass", r.key
        assert verdict(v + 1.5 * u, "guarded") == "inconclusive", r.key
        assert verdict(v + 3.0 * u, "guarded") == "pass", r.key
        assert verdict(v - 3.0 * u, "guarded") == "fail", r.key


def test_unequal_legs_and_remounted_cross_axis_uncertainties() -> None:
    """The thermal loop with unequal legs (m = 3: 20 degC hot and 21.67 degC cold steps,
    stated as TMAX/TMIN/m) and a cross-axis run with one-sided rates whose zero-rate output
    steps by 0.5 deg/s between mountings: each axis's u combines its step means' and its own
    rest step's standard errors."""
    thermal = ["bias_temp_sensitivity_min", "bias_temp_sensitivity_max", "bias_hysteresis"]
    thermal.append("bias_temp_coefficient")
    legs = {"t_min_degc": -40.0, "steps_per_leg": 3, "plan": "extremes"}
    _check(_z("thermal", GyroParams(), thermal, **legs))
    remount = {"rates_dps": [100.0], "remount_bias_step_dps": 0.5}
    params = GyroParams(cross_axis_kx=0.01, cross_axis_ky=-0.02)
    _check(_z("cross_axis", params, ["cross_axis_kx", "cross_axis_ky"], **remount))
