"""Round-trip tolerances: how far an analysed result may lie from the bench's truth, and why.

Every tolerance is derived from the noise model of the simulated gyro and the record layout
(window lengths, rates, step counts), not fitted to the outcome. The basic scale is
:func:`diff_sigma`: the standard deviation of the difference between two means of the
noise over windows of length tau, ``sqrt(2) * ADEV(tau)`` exactly for adjacent windows (the
definition of the Allan variance), and a fair bound for the error of one window mean
against the noise-free mean. Most tolerances are 4 of these (a false failure rate well
below 1e-3 per result for Gaussian noise).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import BENCH_LATITUDE_DEG, OMEGA_E_DPS

K_SIGMA = 4.0


def adev_dps(p: GyroParams, tau_s: float) -> float:
    """Allan deviation of the model's noise at tau, deg/s (IEEE 952 C)."""
    return float(np.sqrt(p.allan_variance_dps2(np.array([tau_s]))[0]))


def diff_sigma(p: GyroParams, tau_s: float) -> float:
    """One sigma of the difference of two tau-means of the noise, deg/s."""
    return math.sqrt(2.0) * adev_dps(p, tau_s)


def _sxx(x: np.ndarray) -> float:
    return float(np.sum((x - x.mean()) ** 2))


def _coherent(x: np.ndarray) -> float:
    """Largest LS-slope change per unit error when every point may err by one unit."""
    return float(np.sum(np.abs(x - x.mean())) / _sxx(x))


def tolerance(
    key: str,
    qualifier: str | None,
    truth: float,
    result: Mapping[str, Any],
    p: GyroParams,
    cond: Mapping[str, Any],
    info: Mapping[str, Any],
) -> tuple[float, str]:
    """(absolute tolerance in the result's unit, justification) for one result."""
    a = abs(p.scale_factor_out_per_dps)
    u = result.get("uncertainty")
    settle = float(cond.get("settle_time_s", 0.0))

    # ---- 5.1 rate sweep: step means over step - settle
    if key in {
        "scale_factor",
        "offset",
        "full_scale",
        "linearity_error_max",
        "scale_factor_cw",
        "scale_factor_ccw",
        "symmetry_error",
        "initial_scale_factor_variation",
    }:
        x = np.asarray(cond["rates_dps"], dtype=float)
        window = 10.0 - settle
        s_m = diff_sigma(p, window) * a + p.output_lsb_out / math.sqrt(12.0 * window * 100)
        # flicker and random walk are correlated from step to step, and the sweep runs from
        # CCW to CW in time: bound the slope error coherently, s_m * sum|x - xbar| / Sxx
        s_slope = s_m * _coherent(x)
        s_cw = s_m * _coherent(x[x > 0])
        s_ccw = s_m * _coherent(x[x < 0])
        a_typ = abs(p.nominal_scale_factor_out_per_dps)
        fs_out = 2 * p.measurement_range_dps * a
        why = (
            f"{K_SIGMA} x sigma of a {window:g} s step mean ({s_m:.3g} output units) propagated "
            "coherently (correlated noise)"
        )
        return {
            "scale_factor": (K_SIGMA * s_slope, why + " to the LS slope"),
            "offset": (K_SIGMA * s_m, why),
            "full_scale": (K_SIGMA * math.sqrt(2) * s_m, why + " to a difference of two steps"),
            "linearity_error_max": (K_SIGMA * s_m / fs_out * 100, why + " over FullScale"),
            "scale_factor_cw": (K_SIGMA * s_cw, why + " to the CW slope"),
            "scale_factor_ccw": (K_SIGMA * s_ccw, why + " to the CCW slope"),
            "symmetry_error": (
                K_SIGMA * math.hypot(s_cw, s_ccw) / a_typ * 100,
                why + " to aCW - aCCW",
            ),
            "initial_scale_factor_variation": (K_SIGMA * s_slope / a_typ * 100, why + " over aTYP"),
        }[key]
    if key == "scale_factor_stability":
        s = int(cond["stability_samples"])
        rel = 1.0 / math.sqrt(2.0 * (s - 1))
        return 3.8 * rel * truth, (
            f"an rms of s = {s} interval means scatters by 1/sqrt(2(s-1)) = {rel:.2f} relative "
            "(chi distribution); 3.8 of those"
        )
    # ---- 5.2 cross axis: K from the +w and -w step means (bias cancels)
    if key.startswith("cross_axis_"):
        w = float(cond["input_rate_dps"])
        rates = info.get("rates_dps", [w, -w])
        if abs(sum(rates)) > 1e-9:
            # one-sided rates: K = (y+ - bias)/(a w), bias from the mounting's own rest step
            s_k = diff_sigma(p, 10.0 - settle) / w * 100.0
            return K_SIGMA * s_k + 1e-9, f"{K_SIGMA} x sigma of (y+ - y0)/(a w) in %"
        s_k = diff_sigma(p, 10.0 - settle) / (2.0 * w) * 100.0
        return K_SIGMA * s_k + 1e-9, f"{K_SIGMA} x sigma of (y+ - y-)/(2 a w) in %"
    # ---- 5.3 bias
    if key in {"nominal_bias", "initial_bias_variation"}:
        t_len = float(cond["data_length_s"])
        s_b = diff_sigma(p, t_len)
        scale = a if key == "nominal_bias" and p.output_unit != "dps" else 1.0
        return K_SIGMA * s_b * scale, f"{K_SIGMA} x sigma of a {t_len:g} s mean of the noise"
    if key.startswith("bias_repeatability_"):
        t_len = float(cond["data_length_s"])
        return K_SIGMA * diff_sigma(
            p, t_len
        ), f"{K_SIGMA} x sigma of a difference of {t_len:g} s cycle means"
    if key == "bias_drift_power_on":
        ref = float(cond["reference_time_s"])
        return 6.0 * diff_sigma(p, ref), (
            "6 x sigma of a difference of two reference-time means: the drift is the maximum "
            "over about data_length / reference_time moving-average windows (about 3 sigma of "
            "extreme value) plus the error of the reference"
        )
    if key == "startup_time":
        fs = float(info["sample_rate_hz"])
        sample_sigma = p.arw_dps_per_sqrt_hz * math.sqrt(fs)
        slope = float(cond["reference_output_band_dps"]) / p.startup_time_constant_s
        tol = 2.0 / fs + K_SIGMA * sample_sigma / slope
        return tol, (
            "two sample intervals plus 4 x per-sample noise over the transient's slope at the "
            "band edge"
        )
    if key.startswith("bias_temp_") or key == "bias_hysteresis":
        # The plateau levels as planned (the simulator's info: the meta may state them as
        # temperatures_degc, TMAX/TMIN with m steps per leg, or a temp_step_degc grid); the
        # analysis's default chamber tolerance is min(1 degC, a quarter of their spacing).
        levels = np.asarray(info.get("levels_degc", cond.get("temperatures_degc")), dtype=float)
        spacing = float(np.min(np.diff(np.unique(levels))))
        tol_degc = float(cond.get("temp_tolerance_degc", min(spacing / 4.0, 1.0)))
        edge_s = tol_degc / float(cond["temp_ramp_degc_per_min"]) * 60.0
        window = float(cond["hold_time_s"]) - settle + edge_s
        t_span = float(np.max(np.abs(levels - p.t_base_degc)))
        dbias_dt = abs(p.bias_tempco_dps_per_degc) + 2 * abs(p.bias_tempco2_dps_per_degc2) * t_span
        sys = edge_s / window * (abs(p.bias_hysteresis_dps) + dbias_dt * tol_degc)
        noise = K_SIGMA * diff_sigma(p, float(cond["hold_time_s"]) - settle)
        why = (
            f"{K_SIGMA} x sigma of a difference of plateau means, plus a known systematic of the "
            f"plateau finder: it keeps the first {edge_s:g} s of the departing ramp (within "
            f"{tol_degc:g} degC of the level), where the hysteresis term has flipped, "
            f"{sys:.3g} deg/s"
        )
        if key == "bias_temp_coefficient":
            t = levels
            gain = float(np.sum(np.abs(t - t.mean())) / _sxx(t))
            return (sys + noise) * gain, why + ", propagated to the LS slope"
        return sys + noise, why
    if key == "bias_ratiometric_error":
        v_max = max(cond["voltages_v"]) / p.v_base_v
        s_v = diff_sigma(p, 60.0 - settle) * a * v_max
        return K_SIGMA * math.sqrt(2) * s_v, f"{K_SIGMA} x sigma of b(Vi) - b(VBASE) Vi/VBASE in V"
    if key.startswith("g_sensitivity_"):
        angles = np.arange(-90.0, 90.0 + 1e-9, float(cond["tilt_step_deg"]))
        s_g = diff_sigma(p, 30.0 - settle) / math.sqrt(_sxx(np.sin(np.radians(angles))))
        earth = abs(float(info.get("earth_rate_slope_dps_per_g", 0.0)))
        return K_SIGMA * s_g + earth, (
            f"{K_SIGMA} x sigma of the LS slope over sin(gamma), plus the Earth-rate slope "
            f"OMEGA sin(lat) = {earth:.3g} (deg/s)/g that analyze_tilt does not correct "
            f"(lat {BENCH_LATITUDE_DEG} deg, OMEGA {OMEGA_E_DPS:.4g} deg/s)"
        )
    # ---- 5.4 noise
    if key == "arw":
        if qualifier == "model_fit":
            return max(K_SIGMA * float(u or 0.0), 0.02 * truth), (
                "4 x the fit's uncertainty, at least 2 %"
            )
        q_floor = 3 * p.quantization_noise_deg**2 / 0.01**2 / (p.arw_dps_per_sqrt_hz**2 / 0.01)
        rel = 0.03 + 0.5 * q_floor
        return rel * truth, (
            "3 %: the -1/2 line of 5.4.5.2 is fitted where the flicker floor adds "
            "(0.664 B)^2 tau / N^2 (about 1 % of ADEV at tau = 0.1 s), plus half the "
            f"quantisation share 3Q^2/tau^2 / (N^2/tau) at tau = dt ({q_floor:.2f})"
        )
    if key in {"bias_instability", "bias_instability_allan_minimum"}:
        return max(K_SIGMA * float(u or 0.0), 0.2 * truth), (
            "4 x the result's uncertainty, at least 20 %: the flicker floor of one record "
            "scatters, the Allan variance at tau = record/10 by about 35 % (1 sigma, "
            "measured on 40 records of the bench's flicker generator), its square root by half"
        )
    if key == "quantization_noise":
        return max(
            K_SIGMA * float(u or 0.0), 0.05 * truth
        ), "4 x the fit's uncertainty, at least 5 %"
    if key == "rate_random_walk":
        return 0.6 * truth, (
            "60 %: K rests on the Allan deviation at tau >= 50 s of a 1 h record, a handful of "
            "degrees of freedom per octave"
        )
    if key in {"in_band_noise", "broadband_noise", "noise_density"}:
        rel = 0.03 if p.rate_random_walk_deg_per_h_per_sqrt_h < 10 else 0.12
        return rel * truth, (
            f"{rel:.0%}: the truth integrates the model PSD from 1/record; the realised "
            "low-frequency (flicker, random walk) power of one record scatters about it"
        )
    # ---- 5.5, 5.6
    if key in {"bandwidth_3db", "bandwidth_90deg"}:
        return 0.005 * truth, "0.5 %: interpolation between stepped frequencies 5 % apart"
    if key == "gain_peak":
        return 0.05, "0.05 dB: the peak is read between stepped frequencies 5 % apart"
    if key == "gain_peak_frequency":
        return 0.05 * truth, "5 % (one frequency step): the gain is flat near the peak"
    if key == "resolution":
        return 1e-9, "exact: the tested increments are discrete and far from the 50 % edge"
    raise KeyError(f"no tolerance for result key {key!r}")
