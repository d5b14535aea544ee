"""The virtual test bench: the 11 procedures of IEC 62047-20 clause 5 run on the virtual gyro.

One function per run kind (``simulate_rate_sweep`` ... ``simulate_resolution``), and
:func:`simulate` to pick one by name. Each runs the procedure the way the standard describes
it (steps with settling, warm-up, the temperature profile TBASE-TMAX-TBASE-TMIN-TBASE, power
cycles, tilt angles, a stepped sine), seeded through ``numpy.random.default_rng(seed)`` so
the same seed gives the same bytes, and returns a :class:`SimulatedRun`:

- ``channels``: the canonical run-file columns the kind needs (``runfiles.kinds.KINDS``),
  ``axis`` as its float code (x = 0, y = 1, z = 2);
- ``meta``: the run's ``meta`` JSON (``runfiles.meta.RunMeta`` fields: dut, kind,
  output_unit, scale_factor, conditions, device facts), as a station would send it; the
  ``scale_factor`` is the DUT's true aBASE (the value its own sweep measures);
- ``truth``: for every result key the analysis gives for the kind, the model's value in the
  result unit, from the noise-free model and the standard's definition of the result
  (``{key: {"value": v, "unit": u, "note": ...}}``; ``value`` is ``{qualifier: v}`` for a key
  with one result per held rate).

Record lengths are short so a round trip runs in seconds (a static run is 30 min at 100 Hz).
Pure numpy/scipy; the truth of the noise results uses the IEEE 952 noise model of
:class:`~gyroqual.simulate.model.GyroParams`.
"""

from __future__ import annotations

import inspect
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from scipy import signal

from gyroqual.simulate.model import (
    FLICKER_PLATEAU,
    GyroParams,
    Inputs,
    response_truth,
    simulate_output,
)

#: Earth rate, deg/s (7.292115e-5 rad/s; IEC 62047-20 5.3.3.1).
OMEGA_E_DPS = math.degrees(7.292115e-5)
#: Latitude of the virtual bench, deg (north).
BENCH_LATITUDE_DEG = 48.1
#: Standard deviation of the temperature sensor, degC, and of the reference rate sensor, deg/s.
TEMP_SENSOR_NOISE_DEGC = 0.02
REF_SENSOR_NOISE_DPS = 0.005

KINDS: tuple[str, ...] = (
    "rate_sweep",
    "rate_hold",
    "cross_axis",
    "static",
    "power_cycles",
    "power_on",
    "thermal",
    "supply_steps",
    "tilt",
    "frequency_response",
    "resolution",
)

TruthValue = float | dict[str, float]


@dataclass(frozen=True)
class SimulatedRun:
    """One simulated run: canonical channels, the run's meta JSON and the known truth."""

    kind: str
    channels: dict[str, np.ndarray]
    meta: dict[str, Any]
    truth: dict[str, dict[str, Any]]
    sample_rate_hz: float
    seed: int
    info: dict[str, Any] = field(default_factory=dict)


# --------------------------------------------------------------------------- helpers


def _truth(value: TruthValue, unit: str, note: str) -> dict[str, Any]:
    if isinstance(value, dict):
        return {"value": {k: float(v) for k, v in value.items()}, "unit": unit, "note": note}
    return {"value": float(value), "unit": unit, "note": note}


def _units(p: GyroParams) -> tuple[str, str]:
    """(scale factor unit, output unit) of the result vocabulary for the gyro's output."""
    if p.output_unit == "V":
        return "V/(deg/s)", "V"
    if p.output_unit == "LSB":
        return "LSB/(deg/s)", "LSB"
    return "(deg/s)/(deg/s)", "deg/s"


def _device(p: GyroParams) -> dict[str, Any]:
    """Device facts of the datasheet (RunMeta.device)."""
    return {
        "nominal_scale_factor": p.nominal_scale_factor_out_per_dps,
        "nominal_bias": p.zero_rate_output_out,
        "ratiometric": p.ratiometric,
        "measurement_range_dps": p.measurement_range_dps,
        "frequency_band_hz": p.stated_frequency_band_hz,
    }


def _meta(p: GyroParams, kind: str, conditions: dict[str, Any], dut: str) -> dict[str, Any]:
    return {
        "dut": dut,
        "kind": kind,
        "output_unit": p.output_unit,
        "scale_factor": p.scale_factor_out_per_dps,
        "conditions": {k: v for k, v in conditions.items() if v is not None},
        "device": _device(p),
        "notes": f"simulated by gyroqual.simulate ({kind})",
    }


def _steps(
    levels: Sequence[float] | np.ndarray, step_s: float, fs: float
) -> tuple[np.ndarray, np.ndarray]:
    """(t, value per sample) for consecutive steps of ``step_s`` at ``levels``."""
    n_step = round(step_s * fs)
    values = np.repeat(np.asarray(levels, dtype=float), n_step)
    return np.arange(values.size) / fs, values


def _earth_up(latitude_deg: float) -> float:
    """Earth-rate component along a vertical (up) input axis, deg/s (guide erratum to (24))."""
    return OMEGA_E_DPS * math.sin(math.radians(latitude_deg))


def _out(
    p: GyroParams, inputs: Inputs, fs: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """(noisy output, noise-free output) for the same inputs."""
    clean = simulate_output(p, inputs, sample_rate_hz=fs, rng=rng, noise=False)
    noisy = simulate_output(p, inputs, sample_rate_hz=fs, rng=rng, noise=True)
    return noisy, clean


def _steady_means(
    y: np.ndarray, values: np.ndarray, step_s: float, settle_s: float, fs: float
) -> np.ndarray:
    """Mean of ``y`` over the steady part (after ``settle_s``) of each step of ``_steps``."""
    n_step = round(step_s * fs)
    n_settle = round(settle_s * fs)
    k = values.size // n_step
    return y[: k * n_step].reshape(k, n_step)[:, n_settle:].mean(axis=1)


def _temp_column(n: int, temp_degc: float | np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return np.asarray(temp_degc, dtype=float) + TEMP_SENSOR_NOISE_DEGC * rng.standard_normal(n)


# --------------------------------------------------------------------------- 5.1 scale factor


def simulate_rate_sweep(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    rates_dps: Sequence[float] | None = None,
    step_s: float = 10.0,
    settle_s: float = 2.0,
    supply_v: float | None = None,
    temp_degc: float | None = None,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Rate sweep (IEC 62047-20 5.1.4.1): x1..x(2n+1) from CCW max to CW max, n = 5.

    ``temp_degc`` is the chamber (and DUT) temperature, TBASE by default; sweeps at
    T1..T(m+1) and at V1..V(p+1) feed the multi-run results of 5.1.3.3 to 5.1.3.5.

    Each step lasts ``step_s``; the first ``settle_s`` is the table settling (stated in the
    conditions). The supply sits at ``supply_v`` (default VBASE + 0.4 %, a supply set a
    little high), recorded in ``vdd`` (5.1.4.1 c). Truth: the step means of the noise-free
    output, normalised by VBASE / Vsupply for a ratiometric part (18)(19), then (1)(2), (3),
    (8)(9), (13..16) restated, (17), exactly as the guide restates them.
    """
    p = params
    fs = sample_rate_hz
    if rates_dps is None:
        r = p.measurement_range_dps
        rates_dps = [-r, -0.7 * r, -0.4 * r, -0.2 * r, -0.05 * r, 0.0]
        rates_dps += [-x for x in reversed(rates_dps[:-1])]
    rates = np.asarray(rates_dps, dtype=float)
    t, x = _steps(rates, step_s, fs)
    n = t.size
    v_supply = p.v_base_v * 1.004 if supply_v is None else float(supply_v)
    temp = p.t_base_degc if temp_degc is None else float(temp_degc)
    inputs = Inputs(t_s=t, rate_dps=x, temp_degc=temp, vdd_v=v_supply)
    y, clean = _out(p, inputs, fs, rng)
    conditions = {
        "t_base_degc": p.t_base_degc,
        "v_base_v": p.v_base_v,
        "ambient_temp_degc": temp,
        "rates_dps": [float(v) for v in rates],
        "settle_time_s": settle_s,
    }
    channels = {
        "t": t,
        "out": y,
        "rate": x,
        "temp": _temp_column(n, temp, rng),
        "vdd": np.full(n, v_supply),
    }
    if p.ratiometric:
        clean = clean * (p.v_base_v / v_supply)
    ym = _steady_means(clean, x, step_s, settle_s, fs)
    truth = sweep_truth(p, rates, ym)
    return SimulatedRun(
        "rate_sweep", channels, _meta(p, "rate_sweep", conditions, dut), truth, fs, 0
    )


def sweep_truth(p: GyroParams, x: np.ndarray, y: np.ndarray) -> dict[str, dict[str, Any]]:
    """Truth of a sweep from noise-free step means (5.1.3.1, 5.1.3.2, 5.1.3.6, 5.1.3.8)."""
    sf_unit, out_unit = _units(p)
    a, b = np.polyfit(x, y, 1)
    fs_out = float(y[np.argmax(x)] - y[np.argmin(x)])
    lin = (y - (a * x + b)) / abs(fs_out) * 100.0
    cw = np.polyfit(x[x > 0], y[x > 0], 1)[0]
    ccw = np.polyfit(x[x < 0], y[x < 0], 1)[0]
    a_typ = p.nominal_scale_factor_out_per_dps
    note = "noise-free step means, then the formula of docs/standard-notes.md section 2"
    return {
        "scale_factor": _truth(a, sf_unit, note + " (1)(2)"),
        "offset": _truth(b, out_unit, note + " (1)(2)"),
        "full_scale": _truth(fs_out, out_unit, note + " (9)"),
        "linearity_error_max": _truth(float(np.max(np.abs(lin))), "%", note + " (8)(9)"),
        "scale_factor_cw": _truth(cw, sf_unit, note + " (13..16)"),
        "scale_factor_ccw": _truth(ccw, sf_unit, note + " (13..16)"),
        "symmetry_error": _truth((cw - ccw) / a_typ * 100.0, "%", note + " (17)"),
        "initial_scale_factor_variation": _truth((a - a_typ) / a_typ * 100.0, "%", note + " (3)"),
    }


def _one_sided_psd(p: GyroParams, f: np.ndarray, dt_s: float | None = None) -> np.ndarray:
    """One-sided rate PSD of the noise model, (deg/s)^2/Hz (IEEE 952 C).

    White ``2 N^2``, flicker ``B^2 / (pi f)``, random walk ``K^2 / (2 pi^2 f^2)`` and, when
    ``dt_s`` is given, the angle quantisation of :func:`~gyroqual.simulate.model.
    angle_quantization_noise` as sampled, ``(2 Q^2 / dt) 4 sin^2(pi f dt)``.
    """
    n = p.arw_dps_per_sqrt_hz
    b = p.bias_instability_dps
    k = p.rate_random_walk_dps_per_sqrt_s
    psd = 2.0 * n**2 + b**2 / (math.pi * f) + k**2 / (2.0 * math.pi**2 * f**2)
    if dt_s is not None and p.quantization_noise_deg > 0:
        q = p.quantization_noise_deg
        psd = psd + 2.0 * q**2 / dt_s * 4.0 * np.sin(math.pi * f * dt_s) ** 2
    return psd


def expected_rms_of_interval_means(p: GyroParams, r_s: float, s: int, fs: float) -> float:
    """sqrt(E[(1/s) sum_j (y_j - mean)^2]) of s consecutive means over intervals r, deg/s.

    With the structure function D(m) = E[(y_j - y_(j+m))^2] of the interval means,
    E[(1/s) sum (y_j - ybar)^2] = (1/s^2) sum_(m=1)^(s-1) (s - m) D(m), and
    D(m) = int S(f) sinc^2(f r) 4 sin^2(pi f m r) df over the one-sided PSD S of the noise
    model (white, flicker, random walk; integrated numerically up to fs/2). Quantisation
    noise adds 2 * 3 Q^2 / r^2 to every D(m) (its interval means differ only by end points).
    """
    f = np.logspace(-7, math.log10(fs / 2.0), 200_000)
    s_f = _one_sided_psd(p, f) * np.sinc(f * r_s) ** 2
    total = 0.0
    for m in range(1, s):
        integrand = s_f * 4.0 * np.sin(math.pi * f * m * r_s) ** 2
        d_m = float(np.trapezoid(integrand, f)) + 2.0 * p.quantization_noise_deg**2 / r_s**2
        total += (s - m) * d_m
    return math.sqrt(total / s**2)


def simulate_rate_hold(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    rates_dps: Sequence[float] = (-200.0, -50.0, 50.0, 200.0),
    interval_s: float = 1.0,
    samples: int = 30,
    settle_s: float = 2.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Rate hold (IEC 62047-20 5.1.4.2): q+1 rates held, s samples at interval r each.

    Truth of ``scale_factor_stability`` (10)(11): the expected rms of the s interval means
    about their mean (:func:`expected_rms_of_interval_means`) over FullScale = 2 x range x a
    (the device facts), in %. A single record's value scatters about it by about
    1/sqrt(2(s-1)) relative (chi distribution of an rms of s samples).
    """
    p = params
    fs = sample_rate_hz
    hold_s = settle_s + interval_s * samples
    t, x = _steps(rates_dps, hold_s, fs)
    n = t.size
    inputs = Inputs(t_s=t, rate_dps=x, temp_degc=p.t_base_degc, vdd_v=p.v_base_v)
    y, _ = _out(p, inputs, fs, rng)
    conditions = {
        "t_base_degc": p.t_base_degc,
        "v_base_v": p.v_base_v,
        "rates_dps": [float(v) for v in rates_dps],
        "stability_sample_interval_s": interval_s,
        "stability_samples": samples,
        "settle_time_s": settle_s,
    }
    channels = {"t": t, "out": y, "rate": x, "temp": _temp_column(n, p.t_base_degc, rng)}
    rms = expected_rms_of_interval_means(p, interval_s, samples, fs)
    # the noise enters after the scale factor path (output gain a), so the rms in output
    # units is a * rms and FullScale is 2 * range * a: a cancels.
    values = {f"x={xi:g} deg/s": rms / (2.0 * p.measurement_range_dps) * 100.0 for xi in rates_dps}
    truth = {
        "scale_factor_stability": _truth(
            values,
            "%",
            "expected rms of the s interval means of the noise model / (2 range a) (10)(11); "
            f"one record scatters by about {100 / math.sqrt(2 * (samples - 1)):.0f} % relative",
        )
    }
    return SimulatedRun("rate_hold", channels, _meta(p, "rate_hold", conditions, dut), truth, fs, 0)


# --------------------------------------------------------------------------- 5.2 cross axis


def simulate_cross_axis(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    rate_dps: float = 100.0,
    rates_dps: Sequence[float] | None = None,
    remount_bias_step_dps: float = 0.0,
    step_s: float = 10.0,
    settle_s: float = 1.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Cross axis sensitivity (IEC 62047-20 5.2.5): rest, then the rates about x; the same about y.

    The rates about each axis are ``rates_dps`` (default ``+rate_dps, -rate_dps``). Between
    the x and y measurements the DUT is switched off, remounted and switched on (5.2.5), and
    its zero-rate output steps by ``remount_bias_step_dps`` (a bias repeatability step,
    5.3.3.4) for the whole y mounting.

    Truth: Kx, Ky of the model in %, and max(|Kx|, |Ky|) (``cross_axis_max``).
    """
    p = params
    fs = sample_rate_hz
    applied = [rate_dps, -rate_dps] if rates_dps is None else [float(w) for w in rates_dps]
    seq = [(0.0, 0.0)] + [(0.0, w) for w in applied] + [(1.0, 0.0)] + [(1.0, w) for w in applied]
    t, axis = _steps([a for a, _ in seq], step_s, fs)
    _, rate = _steps([w for _, w in seq], step_s, fs)
    rx = np.where(axis == 0.0, rate, 0.0)
    ry = np.where(axis == 1.0, rate, 0.0)
    inputs = Inputs(
        t_s=t,
        rate_x_dps=rx,
        rate_y_dps=ry,
        temp_degc=p.t_base_degc,
        cycle_bias_dps=np.where(axis == 1.0, remount_bias_step_dps, 0.0),
    )
    y, _ = _out(p, inputs, fs, rng)
    conditions = {
        "t_base_degc": p.t_base_degc,
        "input_rate_dps": rate_dps,
        "settle_time_s": settle_s,
    }
    channels = {"t": t, "out": y, "rate": rate, "axis": axis}
    kx, ky = 100.0 * p.cross_axis_kx, 100.0 * p.cross_axis_ky
    note = "model cross-axis coupling"
    truth = {
        "cross_axis_kx": _truth(kx, "%", note),
        "cross_axis_ky": _truth(ky, "%", note),
        "cross_axis_max": _truth(max(abs(kx), abs(ky)), "%", note + ", max(|Kx|, |Ky|)"),
    }
    info = {"rates_dps": applied, "remount_bias_step_dps": remount_bias_step_dps}
    return SimulatedRun(
        "cross_axis", channels, _meta(p, "cross_axis", conditions, dut), truth, fs, 0, info
    )


# --------------------------------------------------------------------------- 5.3 bias, 5.4 noise


def noise_truth(
    p: GyroParams, record_s: float, fs: float, band_hz: float | None
) -> dict[str, dict[str, Any]]:
    """Truth of the noise results of a static record (5.4.5, IEEE 952).

    ARW N, bias instability per 5.4.5.3 (minimum of the model's Allan deviation over the
    taus a record of ``record_s`` resolves, up to record/10, divided by 0.664) and the raw
    minimum, rate random walk K, quantisation Q; noise density sqrt(2) N (the one-sided
    density of white rate noise, guide 5.4.5.1); in-band and broadband rms from the one-sided
    PSD of the model integrated from 1/record to the band edge (in-band: the stated band or
    fs/2; broadband: fs/2).
    """
    tau_min, adev_min = p.allan_minimum(record_s / 10.0)
    f_lo = 1.0 / record_s
    f_nyq = fs / 2.0
    band = min(band_hz, f_nyq) if band_hz is not None else f_nyq

    def rms(f_hi: float) -> float:
        f = np.logspace(math.log10(f_lo), math.log10(f_hi), 20_000)
        return math.sqrt(float(np.trapezoid(_one_sided_psd(p, f, 1.0 / fs), f)))

    bi_reading = adev_min / FLICKER_PLATEAU * 3600.0
    return {
        "arw": _truth(
            {"": p.arw_deg_per_sqrt_h, "model_fit": p.arw_deg_per_sqrt_h},
            "deg/sqrt(h)",
            "model N (IEEE 952 white rate noise), for the -1/2 line reading and the model fit",
        ),
        "bias_instability": _truth(
            {"": bi_reading, "model_fit": p.bias_instability_deg_per_h},
            "deg/h",
            f"5.4.5.3 reading: minimum of the model Allan deviation (tau {tau_min:.3g} s, up to "
            f"record/10) / 0.664 = {bi_reading:.4g} deg/h; model fit: the model's B",
        ),
        "bias_instability_allan_minimum": _truth(
            {"raw_minimum": adev_min * 3600.0},
            "deg/h",
            "raw minimum of the model Allan deviation (up to record/10)",
        ),
        "rate_random_walk": _truth(
            {"": p.rate_random_walk_deg_per_h_per_sqrt_h},
            "deg/h/sqrt(h)",
            "model K (IEEE 952), for the model fit; the one-point tangent reading at tau = 3 s "
            "is biased on short records and has no truth here",
        ),
        "quantization_noise": _truth(p.quantization_noise_deg, "deg", "model Q (IEEE 952)"),
        "noise_density": _truth(
            rms(band) / math.sqrt(band),
            "(deg/s)/sqrt(Hz)",
            "in-band rms / sqrt(band) (guide 5.4.5.1); for white noise alone this is sqrt(2) N "
            f"= {math.sqrt(2.0) * p.arw_dps_per_sqrt_hz:.4g}",
        ),
        "in_band_noise": _truth(
            rms(band), "deg/s", f"rms of the model PSD from 1/record to {band:g} Hz"
        ),
        "broadband_noise": _truth(
            rms(f_nyq), "deg/s", f"rms of the model PSD from 1/record to {f_nyq:g} Hz"
        ),
    }


def _bias_conditions(p: GyroParams) -> dict[str, Any]:
    return {
        "t_base_degc": p.t_base_degc,
        "v_base_v": p.v_base_v,
        "ambient_temp_degc": p.t_base_degc,
        "input_rate_dps": 0.0,
        "latitude_deg": BENCH_LATITUDE_DEG,
        "input_axis": "up",
    }


def simulate_static(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    warmup_s: float = 600.0,
    data_length_s: float = 1200.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Static run (IEC 62047-20 5.3.4.1, 5.4.5): power on at t = 0, warm-up, data length.

    Fixed table at :data:`BENCH_LATITUDE_DEG`, input axis up, so the output holds the
    Earth-rate component OMEGA sin(lat). Truth: ``nominal_bias`` (24) in the output unit
    (mean noise-free output over the data window minus the Earth rate times a),
    ``initial_bias_variation`` (25) in deg/s, and the noise results of :func:`noise_truth`
    over the data window.
    """
    p = params
    fs = sample_rate_hz
    n = round((warmup_s + data_length_s) * fs)
    t = np.arange(n) / fs
    earth = _earth_up(BENCH_LATITUDE_DEG)
    inputs = Inputs(t_s=t, temp_degc=p.t_base_degc, t_on_s=t, earth_rate_dps=earth)
    y, clean = _out(p, inputs, fs, rng)
    conditions = {
        **_bias_conditions(p),
        "warmup_time_s": warmup_s,
        "data_length_s": data_length_s,
        "humidity_pct": 40.0,
        "air_pressure_kpa": 101.3,
        "nominal_supply_v": p.v_base_v,
    }
    channels = {"t": t, "out": y, "temp": _temp_column(n, p.t_base_degc, rng)}
    lo = round(warmup_s * fs)
    a = p.scale_factor_out_per_dps
    nb = float(clean[lo:].mean()) - earth * a
    _, out_unit = _units(p)
    truth = {
        "nominal_bias": _truth(
            nb,
            out_unit,
            "mean noise-free output over the data window minus OMEGA sin(lat) a (24, erratum)",
        ),
        "initial_bias_variation": _truth(
            (nb - p.zero_rate_output_out) / a,
            "deg/s",
            "(nominal bias - datasheet nominal bias) / a (25)",
        ),
        **noise_truth(p, data_length_s, fs, p.stated_frequency_band_hz),
    }
    meta = _meta(p, "static", conditions, dut)
    return SimulatedRun("static", channels, meta, truth, fs, 0, {"earth_rate_dps": earth})


def simulate_power_cycles(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    repeats: int = 5,
    on_s: float = 120.0,
    off_s: float = 10.0,
    warmup_s: float = 60.0,
    data_length_s: float = 60.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Power cycles (IEC 62047-20 5.3.4.2): the DUT switched off and on ``repeats`` times.

    Each cycle draws its switch-on bias b_k (normal, ``switch_on_bias_scatter_dps``) and
    restarts the start-up transient and the warm-up drift; logger and table stay on. Truth of
    ``bias_repeatability_min`` / ``_max`` (5.3.3.4): min and max of the noise-free cycle
    biases minus their mean (the drift is the same in every cycle and cancels).
    """
    p = params
    fs = sample_rate_hz
    n_cycle = round((off_s + on_s) * fs)
    n_off = round(off_s * fs)
    n = repeats * n_cycle
    t = np.arange(n) / fs
    k = np.arange(n) // n_cycle
    in_cycle = t - k * (off_s + on_s)
    powered = (in_cycle >= off_s - 0.5 / fs).astype(float)
    t_on = np.clip(in_cycle - off_s, 0.0, None)
    b_k = rng.normal(0.0, p.switch_on_bias_scatter_dps, repeats)
    earth = _earth_up(BENCH_LATITUDE_DEG)
    inputs = Inputs(
        t_s=t,
        temp_degc=p.t_base_degc,
        t_on_s=t_on,
        cycle_bias_dps=b_k[k],
        powered=powered,
        earth_rate_dps=earth,
    )
    y, clean = _out(p, inputs, fs, rng)
    conditions = {
        **_bias_conditions(p),
        "warmup_time_s": warmup_s,
        "data_length_s": data_length_s,
        "repeats": repeats,
    }
    channels = {"t": t, "out": y, "power": powered, "temp": _temp_column(n, p.t_base_degc, rng)}
    a = p.scale_factor_out_per_dps
    biases = []
    for i in range(repeats):
        lo = i * n_cycle + n_off + round(warmup_s * fs)
        hi = lo + round(data_length_s * fs)
        biases.append(float(clean[lo:hi].mean()) / a)
    dev = np.array(biases) - np.mean(biases)
    note = "noise-free cycle biases minus their mean (5.3.3.4)"
    truth = {
        "bias_repeatability_min": _truth(float(dev.min()), "deg/s", note),
        "bias_repeatability_max": _truth(float(dev.max()), "deg/s", note),
    }
    meta = _meta(p, "power_cycles", conditions, dut)
    return SimulatedRun(
        "power_cycles", channels, meta, truth, fs, 0, {"cycle_bias_dps": b_k.tolist()}
    )


def power_on_truth(
    y_dps: np.ndarray, fs: float, reference_time_s: float, band_dps: float
) -> tuple[float, float]:
    """(drift (27), start-up time 5.3.3.9) of a noise-free output in deg/s from power on.

    Start-up time: first sample after the last one outside ``band_dps`` around the mean of
    the last ``reference_time_s``. Drift: the reference is the mean over ``reference_time_s``
    from the start-up time; the drift is the largest |moving average over reference_time_s
    - reference| over the rest of the record.
    """
    n_ref = round(reference_time_s * fs)
    final = float(y_dps[-n_ref:].mean())
    outside = np.flatnonzero(np.abs(y_dps - final) > band_dps)
    i0 = int(outside[-1]) + 1 if outside.size else 0
    seg = y_dps[i0:]
    ref = float(seg[:n_ref].mean())
    c = np.concatenate(([0.0], np.cumsum(seg - ref)))
    ma = (c[n_ref:] - c[:-n_ref]) / n_ref
    return float(np.max(np.abs(ma))), i0 / fs


def simulate_power_on(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    off_s: float = 1.0,
    data_length_s: float = 300.0,
    reference_time_s: float = 10.0,
    band_dps: float = 0.5,
    sample_rate_hz: float = 200.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Power on (IEC 62047-20 5.3.4.3): logger running, DUT switched on after ``off_s``.

    Truth from the noise-free output in deg/s (:func:`power_on_truth`): the start-up
    transient (``startup_transient_dps``, ``startup_time_constant_s``) gives the start-up
    time, the warm-up drift (``power_on_drift_dps``, ``power_on_drift_time_constant_s``) the
    drift after power on.
    """
    p = params
    fs = sample_rate_hz
    n = round((off_s + data_length_s) * fs)
    t = np.arange(n) / fs
    n_off = round(off_s * fs)
    powered = (np.arange(n) >= n_off).astype(float)
    t_on = np.clip(t - t[n_off], 0.0, None)
    earth = _earth_up(BENCH_LATITUDE_DEG)
    inputs = Inputs(
        t_s=t, temp_degc=p.t_base_degc, t_on_s=t_on, powered=powered, earth_rate_dps=earth
    )
    y, clean = _out(p, inputs, fs, rng)
    conditions = {
        **_bias_conditions(p),
        "data_length_s": data_length_s,
        "reference_time_s": reference_time_s,
        "reference_output_band_dps": band_dps,
    }
    channels = {"t": t, "out": y, "power": powered, "temp": _temp_column(n, p.t_base_degc, rng)}
    drift, t_start = power_on_truth(
        clean[n_off:] / p.scale_factor_out_per_dps, fs, reference_time_s, band_dps
    )
    truth = {
        "bias_drift_power_on": _truth(
            drift, "deg/s", "(27) on the noise-free output, reference from the start-up time"
        ),
        "startup_time": _truth(
            t_start,
            "s",
            f"noise-free output within +/-{band_dps} deg/s of its final value (5.3.3.9)",
        ),
    }
    return SimulatedRun("power_on", channels, _meta(p, "power_on", conditions, dut), truth, fs, 0)


def thermal_profile(
    t_base: float, t_max: float, t_min: float, step: float, *, cold_step: float | None = None
) -> list[float]:
    """Plateau temperatures of TBASE -> TMAX -> TBASE -> TMIN -> TBASE (5.3.4.4 e).

    The hot leg steps by ``step``, the cold leg by ``cold_step`` (default ``step``): 5.3.4.4 e
    makes one change 1/m of *that leg's* temperature change, so the two usually differ.
    """
    cold = step if cold_step is None else cold_step
    up = list(np.arange(t_base, t_max + step / 2, step))
    down = list(np.arange(t_max - step, t_base - step / 2, -step))
    down += list(np.arange(t_base - cold, t_min - cold / 2, -cold))
    back = list(np.arange(t_min + cold, t_base + cold / 2, cold))
    return [round(float(v), 9) for v in up + down + back]


ThermalPlan = Literal["temperatures", "extremes", "grid"]


def simulate_thermal(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    t_max_degc: float = 85.0,
    t_min_degc: float = -35.0,
    step_degc: float = 20.0,
    steps_per_leg: int | None = None,
    levels_degc: Sequence[float] | None = None,
    plateau_offsets_degc: Sequence[float] | None = None,
    plan: ThermalPlan = "temperatures",
    hold_s: float = 120.0,
    settle_s: float = 30.0,
    ramp_degc_per_min: float = 5.0,
    sample_rate_hz: float = 10.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Temperature loop (IEC 62047-20 5.3.4.4): TBASE-TMAX-TBASE-TMIN-TBASE in steps.

    The chamber ramps at ``ramp_degc_per_min`` between plateaus held ``hold_s``; the DUT
    follows the chamber. The thermal hysteresis term is +h/2 after a rise and -h/2 after a
    fall (the part starts as after a rise).

    The profile: ``step_degc`` on both legs, or with ``steps_per_leg`` = m each leg in m
    steps of its own size ((TMAX - TBASE)/m hot, (TBASE - TMIN)/m cold: unequal legs), or
    ``levels_degc`` in any order. ``plateau_offsets_degc`` (one per plateau) holds plateau i
    at its level plus the offset while the plan still states the level (a chamber off its
    set point); ``info["off_label_plateaus"]`` lists those off by more than 1 degC (the
    default chamber tolerance). ``plan`` says how the meta states the levels:
    ``temperatures`` (``temperatures_degc`` in time order), ``extremes`` (``t_max_degc``,
    ``t_min_degc``, ``temp_steps_per_leg``; needs ``steps_per_leg``) or ``grid``
    (``temp_step_degc`` only).

    Truth (5.3.3.6, 5.3.3.7) from the noise-free plateau biases at the temperatures really
    held: sensitivity min/max against the first plateau when it is at TBASE (else the mean
    of the TBASE plateaus), least-squares coefficient over all plateaus, hysteresis = h
    (given only when a level is visited both ascending and descending).
    """
    p = params
    fs = sample_rate_hz
    cold_step = None
    if levels_degc is not None:
        levels = [float(v) for v in levels_degc]
    elif steps_per_leg is not None:
        step_degc = (t_max_degc - p.t_base_degc) / steps_per_leg
        cold_step = (p.t_base_degc - t_min_degc) / steps_per_leg
        levels = thermal_profile(
            p.t_base_degc, t_max_degc, t_min_degc, step_degc, cold_step=cold_step
        )
    else:
        levels = thermal_profile(p.t_base_degc, t_max_degc, t_min_degc, step_degc)
    offsets = [0.0] * len(levels) if plateau_offsets_degc is None else list(plateau_offsets_degc)
    if len(offsets) != len(levels):
        raise ValueError(
            f"plateau_offsets_degc needs one offset per plateau ({len(levels)}), got {len(offsets)}"
        )
    held = [lv + off for lv, off in zip(levels, offsets, strict=True)]
    temps: list[np.ndarray] = []
    dirs: list[np.ndarray] = []
    plateau_slices: list[tuple[int, int]] = []
    pos = 0
    direction = 1.0
    n_hold = round(hold_s * fs)
    for i, lv in enumerate(held):
        if i > 0:
            prev = held[i - 1]
            n_ramp = max(1, round(abs(lv - prev) / ramp_degc_per_min * 60.0 * fs))
            direction = 1.0 if levels[i] > levels[i - 1] else -1.0
            temps.append(prev + (lv - prev) * (np.arange(1, n_ramp + 1) / n_ramp))
            dirs.append(np.full(n_ramp, direction))
            pos += n_ramp
        temps.append(np.full(n_hold, lv))
        dirs.append(np.full(n_hold, direction))
        plateau_slices.append((pos + round(settle_s * fs), pos + n_hold))
        pos += n_hold
    temp = np.concatenate(temps)
    dirn = np.concatenate(dirs)
    n = temp.size
    t = np.arange(n) / fs
    earth = _earth_up(BENCH_LATITUDE_DEG)
    inputs = Inputs(t_s=t, temp_degc=temp, direction=dirn, earth_rate_dps=earth)
    y, clean = _out(p, inputs, fs, rng)
    stated: dict[str, Any]
    if plan == "temperatures":
        stated = {"temperatures_degc": levels}
        if levels_degc is None and steps_per_leg is None:
            stated["temp_step_degc"] = step_degc  # one step on both legs: state it too
    elif plan == "extremes":
        if steps_per_leg is None:
            raise ValueError("plan 'extremes' needs steps_per_leg (m of 5.3.4.4 e)")
        stated = {
            "t_max_degc": t_max_degc,
            "t_min_degc": t_min_degc,
            "temp_steps_per_leg": steps_per_leg,
        }
    elif plan == "grid":
        stated = {"temp_step_degc": step_degc}
    else:
        raise ValueError(f"plan must be temperatures, extremes or grid, got {plan!r}")
    conditions = {
        **_bias_conditions(p),
        **stated,
        "hold_time_s": hold_s,
        "temp_ramp_degc_per_min": ramp_degc_per_min,
        "settle_time_s": settle_s,
    }
    channels = {"t": t, "out": y, "temp": _temp_column(n, temp, rng)}
    a = p.scale_factor_out_per_dps
    bias = np.array([clean[lo:hi].mean() / a for lo, hi in plateau_slices])
    base = [i for i, lv in enumerate(levels) if lv == p.t_base_degc]
    ref_i = [0] if base and base[0] == 0 else base
    ref = float(np.mean(bias[ref_i])) if ref_i else math.nan
    others = np.array([b - ref for i, b in enumerate(bias) if i not in ref_i])
    coef = np.polyfit(np.array(held), bias, 1)[0]
    note = "noise-free plateau biases"
    ref_note = (
        " minus the first TBASE plateau (5.3.3.6)"
        if ref_i == [0]
        else " minus the mean TBASE plateau (5.3.3.6)"
    )
    truth = {
        "bias_temp_sensitivity_min": _truth(float(others.min()), "deg/s", note + ref_note),
        "bias_temp_sensitivity_max": _truth(float(others.max()), "deg/s", note + ref_note),
        "bias_temp_coefficient": _truth(
            float(coef), "(deg/s)/degC", note + ", least-squares slope over T (5.3.3.6)"
        ),
    }
    legs = [0] + [int(np.sign(b - a_)) for a_, b in itertools.pairwise(levels)]
    visited_both = {lv for lv, g in zip(levels, legs, strict=True) if g == 1} & {
        lv for lv, g in zip(levels, legs, strict=True) if g == -1
    }
    if visited_both:
        truth["bias_hysteresis"] = _truth(
            p.bias_hysteresis_dps, "deg/s", "model hysteresis h (5.3.3.7)"
        )
    off = [
        {"plateau": i, "level_degc": lv, "held_degc": h_}
        for i, (lv, h_) in enumerate(zip(levels, held, strict=True))
        if abs(h_ - lv) > 1.0
    ]
    info = {"levels_degc": levels, "held_degc": held, "off_label_plateaus": off}
    if cold_step is not None:
        info["steps_degc"] = {"hot": step_degc, "cold": cold_step}
    return SimulatedRun(
        "thermal", channels, _meta(p, "thermal", conditions, dut), truth, fs, 0, info
    )


def simulate_supply_steps(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    voltages_v: Sequence[float] | None = None,
    step_s: float = 60.0,
    settle_s: float = 5.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Supply steps (IEC 62047-20 5.3.4.4 f): the supply stepped about VBASE at zero rate.

    Truth of ``bias_ratiometric_error`` (5.3.3.3 (26), numerator in V as the bias family
    reports it): the largest |b(Vi) - b(VBASE) Vi / VBASE| over the noise-free step biases.
    """
    p = params
    fs = sample_rate_hz
    vb = p.v_base_v
    if voltages_v is None:
        voltages_v = [vb, 0.9 * vb, 0.95 * vb, 1.05 * vb, 1.1 * vb]
    volts = [float(v) for v in voltages_v]
    t, vdd = _steps(volts, step_s, fs)
    n = t.size
    earth = _earth_up(BENCH_LATITUDE_DEG)
    inputs = Inputs(t_s=t, temp_degc=p.t_base_degc, vdd_v=vdd, earth_rate_dps=earth)
    y, clean = _out(p, inputs, fs, rng)
    conditions = {**_bias_conditions(p), "voltages_v": volts, "settle_time_s": settle_s}
    channels = {"t": t, "out": y, "vdd": vdd, "temp": _temp_column(n, p.t_base_degc, rng)}
    b = _steady_means(clean, vdd, step_s, settle_s, fs)
    v = np.array(volts)
    base = float(b[np.isclose(v, vb)].mean())
    err = b - base * v / vb
    err[np.isclose(v, vb)] = 0.0
    _, out_unit = _units(p)
    truth = {
        "bias_ratiometric_error": _truth(
            float(np.max(np.abs(err))), out_unit, "noise-free step biases, (26) numerator"
        )
    }
    return SimulatedRun(
        "supply_steps", channels, _meta(p, "supply_steps", conditions, dut), truth, fs, 0
    )


def simulate_tilt(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    orientation: Literal["parallel", "orthogonal"] = "parallel",
    step_deg: float = 30.0,
    step_s: float = 30.0,
    settle_s: float = 5.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Tilt (IEC 62047-20 5.3.4.5): table angles -90..90 deg in ``step_deg``, Alin = g0 sin(gamma).

    ``parallel`` (5.3.4.5.2): the input axis points east at gamma = 0 and the table tilts it
    toward the vertical, so the acceleration along it is sin(gamma) g and the Earth-rate
    component along it is OMEGA sin(lat) sin(gamma) (a known, uncorrected error of the
    method: the slope gains OMEGA sin(lat) (deg/s)/g). ``orthogonal`` (5.3.4.5.3): the table
    tilts about the (horizontal, east) input axis, the acceleration across it is sin(gamma)
    g, and the Earth-rate component stays 0. Truth: the model's g sensitivity.
    """
    p = params
    fs = sample_rate_hz
    angles = np.arange(-90.0, 90.0 + step_deg / 2, step_deg)
    t, tilt = _steps(angles, step_s, fs)
    n = t.size
    s = np.sin(np.radians(tilt))
    lat = math.radians(BENCH_LATITUDE_DEG)
    if orientation == "parallel":
        inputs = Inputs(
            t_s=t,
            temp_degc=p.t_base_degc,
            accel_parallel_g=s,
            earth_rate_dps=OMEGA_E_DPS * math.sin(lat) * s,
        )
        value, key = p.g_sensitivity_parallel_dps_per_g, "g_sensitivity_parallel"
    else:
        inputs = Inputs(t_s=t, temp_degc=p.t_base_degc, accel_orthogonal_g=s)
        value, key = p.g_sensitivity_orthogonal_dps_per_g, "g_sensitivity_orthogonal"
    y, _ = _out(p, inputs, fs, rng)
    conditions = {
        **_bias_conditions(p),
        "input_axis": "horizontal",
        "azimuth_deg": 90.0,
        "tilt_step_deg": step_deg,
        "gravity_orientation": orientation,
        "settle_time_s": settle_s,
    }
    channels = {"t": t, "out": y, "tilt": tilt, "temp": _temp_column(n, p.t_base_degc, rng)}
    truth = {key: _truth(value, "(deg/s)/g", f"model {orientation} g sensitivity")}
    info = {
        "earth_rate_slope_dps_per_g": OMEGA_E_DPS * math.sin(lat)
        if orientation == "parallel"
        else 0.0
    }
    return SimulatedRun("tilt", channels, _meta(p, "tilt", conditions, dut), truth, fs, 0, info)


# --------------------------------------------------------------------------- 5.5, 5.6


def default_frequencies(fn_hz: float) -> list[float]:
    """Stepped-sine frequencies: a log grid to 0.5 fn, then 5 % steps to 2 fn (5.5.5)."""
    low = list(np.geomspace(1.0, 0.5 * fn_hz, 8))
    high = list(np.geomspace(0.55 * fn_hz, 2.0 * fn_hz, 27))
    return [round(float(f), 3) for f in low + high]


def simulate_frequency_response(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    frequencies_hz: Sequence[float] | None = None,
    amplitude_dps: float | None = None,
    periods: int = 8,
    min_step_s: float = 1.0,
    settle_s: float = 0.2,
    excitation: Literal["stepped_sine", "chirp"] = "stepped_sine",
    chirp_s: float = 60.0,
    sample_rate_hz: float = 2000.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Stepped sine (IEC 62047-20 5.5.5): a sine rate at each frequency, reference in sync.

    Each step holds at least ``periods`` periods and ``min_step_s`` (whole periods), after
    ``settle_s`` of the same sine for the response to settle; amplitude 1/10 of the range.
    ``ref`` is the reference rate sensor (applied rate plus white noise of
    :data:`REF_SENSOR_NOISE_DPS`), ``rate`` the commanded rate. With ``excitation="chirp"``
    the rate is one logarithmic chirp over ``chirp_s`` from the lowest to the highest
    frequency (conditions state the band as ``frequencies_hz = (f_lo, f_hi)``). Truth: the -3 dB and -90 deg
    frequencies and the gain peak of the implemented second-order response
    (:func:`~gyroqual.simulate.model.response_truth`).
    """
    p = params
    fs = sample_rate_hz
    freqs = (
        list(frequencies_hz)
        if frequencies_hz is not None
        else default_frequencies(p.natural_frequency_hz)
    )
    amp = amplitude_dps if amplitude_dps is not None else 0.1 * p.measurement_range_dps
    if excitation == "chirp":
        f_lo, f_hi = min(freqs), max(freqs)
        tt = np.arange(round(chirp_s * fs)) / fs
        rate = amp * signal.chirp(tt, f0=f_lo, t1=chirp_s, f1=f_hi, method="logarithmic", phi=-90)
        freqs = [f_lo, f_hi]
    else:
        parts: list[np.ndarray] = []
        for f in freqs:
            dur = settle_s + max(periods / f, math.ceil(min_step_s * f) / f)
            k = round(dur * fs)
            tt = np.arange(k) / fs
            parts.append(amp * np.sin(2.0 * math.pi * f * tt))
        rate = np.concatenate(parts)
    n = rate.size
    t = np.arange(n) / fs
    inputs = Inputs(t_s=t, rate_dps=rate, temp_degc=p.t_base_degc)
    no_dead = replace(p, resolution_dps=0.0)  # the dead band of 5.6 is not part of 5.5
    y, _ = _out(no_dead, inputs, fs, rng)
    ref = rate + REF_SENSOR_NOISE_DPS * rng.standard_normal(n)
    conditions = {
        "t_base_degc": p.t_base_degc,
        "v_base_v": p.v_base_v,
        "excitation": excitation,
        "frequencies_hz": [float(f) for f in freqs],
        "settle_time_s": settle_s if excitation == "stepped_sine" else None,
        "input_rate_dps": amp,
    }
    channels = {"t": t, "out": y, "ref": ref, "rate": rate}
    rt = response_truth(p, fs)
    note = "implemented digital second-order response"
    truth = {
        "bandwidth_3db": _truth(rt.bandwidth_3db_hz, "Hz", note),
        "bandwidth_90deg": _truth(rt.bandwidth_90deg_hz, "Hz", note),
        "gain_peak": _truth(rt.gain_peak_db, "dB", note),
        "gain_peak_frequency": _truth(rt.gain_peak_frequency_hz, "Hz", note),
    }
    meta = _meta(p, "frequency_response", conditions, dut)
    return SimulatedRun("frequency_response", channels, meta, truth, fs, 0)


def resolution_truth(
    resolution_dps: float, base_dps: float, increments: Sequence[float]
) -> float | None:
    """Smallest tested increment above which every one moves the noise-free output > 50 %.

    The model quantises the applied rate to ``resolution_dps``; the output change of the
    step base -> base + d is that of the quantised rates (5.6).
    """

    def q(x: float) -> float:
        return resolution_dps * round(x / resolution_dps) if resolution_dps > 0 else x

    sizes = sorted(increments)
    ok = [abs(q(base_dps + d) - q(base_dps)) / d > 0.5 for d in sizes]
    res = None
    for d, good in zip(reversed(sizes), reversed(ok), strict=True):
        if not good:
            break
        res = d
    return res


def simulate_resolution(
    params: GyroParams,
    rng: np.random.Generator,
    *,
    base_dps: float = 1.0,
    increments_dps: Sequence[float] | None = None,
    step_s: float = 10.0,
    settle_s: float = 1.0,
    filter_s: float = 1.0,
    sample_rate_hz: float = 100.0,
    dut: str = "SIM-0001",
) -> SimulatedRun:
    """Resolution (IEC 62047-20 5.6.4): base, base + d, base, ... for increasing d.

    The base rate sits at the centre of a quantisation cell of the model, so an increment d
    moves the output by resolution * round(d / resolution). Truth: :func:`resolution_truth`.
    """
    p = params
    fs = sample_rate_hz
    r = p.resolution_dps
    if increments_dps is None:
        increments_dps = [0.1 * r, 0.2 * r, 0.4 * r, 0.6 * r, r, 2 * r]
    incs = [float(d) for d in increments_dps]
    levels = [base_dps]
    for d in incs:
        levels += [base_dps + d, base_dps]
    t, x = _steps(levels, step_s, fs)
    n = t.size
    inputs = Inputs(t_s=t, rate_dps=x, temp_degc=p.t_base_degc)
    y, _ = _out(p, inputs, fs, rng)
    conditions = {
        "t_base_degc": p.t_base_degc,
        "v_base_v": p.v_base_v,
        "rates_dps": levels,
        "settle_time_s": settle_s,
        "resolution_filter_s": filter_s,
    }
    channels = {"t": t, "out": y, "rate": x, "temp": _temp_column(n, p.t_base_degc, rng)}
    res = resolution_truth(r, base_dps, incs)
    truth = {}
    if res is not None:
        truth["resolution"] = _truth(
            res, "deg/s", f"quantised applied rate (step {r} deg/s), 50 % rule (5.6)"
        )
    return SimulatedRun(
        "resolution", channels, _meta(p, "resolution", conditions, dut), truth, fs, 0
    )


# --------------------------------------------------------------------------- dispatcher

_DRIVERS: dict[str, Callable[..., SimulatedRun]] = {
    "rate_sweep": simulate_rate_sweep,
    "rate_hold": simulate_rate_hold,
    "cross_axis": simulate_cross_axis,
    "static": simulate_static,
    "power_cycles": simulate_power_cycles,
    "power_on": simulate_power_on,
    "thermal": simulate_thermal,
    "supply_steps": simulate_supply_steps,
    "tilt": simulate_tilt,
    "frequency_response": simulate_frequency_response,
    "resolution": simulate_resolution,
}


def simulate(
    kind: str, *, seed: int, params: GyroParams | None = None, **options: Any
) -> SimulatedRun:
    """Run the procedure of ``kind`` on the virtual gyro, seeded.

    Parameters
    ----------
    kind : a run kind (``runfiles.kinds.RunKind`` value).
    seed : seed of ``numpy.random.default_rng``; the same seed gives the same run.
    params : the gyro (defaults: an industrial, category-2 analogue MEMS gyro).
    options : keyword options of the kind's driver (step lengths, rates, ...).

    Raises
    ------
    ValueError naming an unknown ``kind`` or option.
    """
    if kind not in _DRIVERS:
        raise ValueError(f"unknown run kind {kind!r}; known: {', '.join(KINDS)}")
    driver = _DRIVERS[kind]
    known = set(inspect.signature(driver).parameters) - {"params", "rng"}
    unknown = sorted(set(options) - known)
    if unknown:
        raise ValueError(f"unknown option(s) {unknown} for {kind}; known: {sorted(known)}")
    run = driver(params or GyroParams(), np.random.default_rng(seed), **options)
    return SimulatedRun(
        run.kind, run.channels, run.meta, run.truth, run.sample_rate_hz, seed, run.info
    )
