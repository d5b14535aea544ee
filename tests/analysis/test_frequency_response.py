"""Frequency band (IEC 62047-20 5.5.5, (30)) of a second-order system with known truth.

The gyro's response is H(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2), simulated as the bilinear
(Tustin) filter prewarped at the natural frequency fn. On the unit circle that filter equals
the analogue H exactly at the warped ratio r(f) = tan(pi f / fs) / tan(pi fn / fs), so the
truth below is in closed form (no numerical search):

- phase arg H = -atan2(2 zeta r, 1 - r^2) is -90 deg exactly at r = 1, i.e. at f = fn;
- |H|^-2 = (1 - u)^2 + 4 zeta^2 u with u = r^2, so the gain is -3 dB relative to the gain
  at the lowest frequency f0 measured (5.5.5 a: low-frequency gain = 0 dB) where
  u = 1 - 2 zeta^2 + sqrt((1 - 2 zeta^2)^2 + k - 1), k = 10^0.3 / |H(r(f0))|^2;
- for zeta < 1/sqrt(2) the gain peak is at r = sqrt(1 - 2 zeta^2), of height
  1 / (2 zeta sqrt(1 - zeta^2)), again relative to |H(r(f0))|.
A frequency back from r: f = (fs / pi) atan(r tan(pi fn / fs)).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy import signal

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.frequency_response import (
    FrequencyResponseAnalysis,
    analyze_frequency_response,
    find_frequency_steps,
    first_crossing,
    fit_sine,
)
from gyroqual.analysis.results import Result

FS_HZ = 1000.0
FN_HZ = 20.0
ZETA = 0.3
AMPLITUDE_DPS = 20.0  # 5.5.4: 1/10 to 1/2 of the range of a 100 deg/s gyro
A_LSB = 2.0  # LSB/(deg/s)
BIAS_LSB = 100.0
LSB = Device(output_unit="LSB", scale_factor=A_LSB, scale_factor_source="meta")
OUT_NOISE_DPS = 0.05
REF_NOISE_DPS = 0.01

# Steps: a low reference, then points close around the gain peak (18.1 Hz), fn (20 Hz) and
# the -3 dB crossing (29.0 Hz), so that the interpolation between neighbours is short.
FREQS_HZ = (0.5, 2.0, 5.0, 10.0, 15.0, 17.0, 17.6, 18.2, 18.8, 19.5, 20.5, 24.0, 28.6, 29.4, 35.0)


def r_of(f_hz: float | np.ndarray, fn_hz: float = FN_HZ) -> np.ndarray:
    return np.tan(np.pi * np.asarray(f_hz) / FS_HZ) / math.tan(math.pi * fn_hz / FS_HZ)


def f_of(r: float, fn_hz: float = FN_HZ) -> float:
    return FS_HZ / math.pi * math.atan(r * math.tan(math.pi * fn_hz / FS_HZ))


def h_analytic(f_hz: np.ndarray, zeta: float = ZETA, fn_hz: float = FN_HZ) -> np.ndarray:
    r = r_of(f_hz, fn_hz)
    return 1.0 / (1.0 - r**2 + 2j * zeta * r)


def truth(f0_hz: float, zeta: float = ZETA, fn_hz: float = FN_HZ) -> dict[str, float]:
    h0 = abs(complex(h_analytic(np.array([f0_hz]), zeta, fn_hz)[0]))
    k = 10**0.3 / h0**2
    c = 1.0 - 2.0 * zeta**2
    u = c + math.sqrt(c**2 + k - 1.0)
    t = {"bandwidth_3db": f_of(math.sqrt(u), fn_hz), "bandwidth_90deg": fn_hz}
    if zeta < 1 / math.sqrt(2):
        t["gain_peak_frequency"] = f_of(math.sqrt(c), fn_hz)
        t["gain_peak"] = -20 * math.log10(2 * zeta * math.sqrt(1 - zeta**2)) - 20 * math.log10(h0)
    return t


def gyro_filter(zeta: float = ZETA, fn_hz: float = FN_HZ) -> tuple[np.ndarray, np.ndarray]:
    wn = 2.0 * FS_HZ * math.tan(math.pi * fn_hz / FS_HZ)
    b, a = signal.bilinear([wn**2], [1.0, 2.0 * zeta * wn, wn**2], fs=FS_HZ)
    return b, a


def stepped_sine(
    freqs: tuple[float, ...],
    zeta: float = ZETA,
    seed: int = 1,
    amplitudes_dps: tuple[float, ...] | None = None,
) -> dict[str, np.ndarray]:
    """Phase-continuous stepped sine, each step max(3 s, 12 periods), gyro output in LSB."""
    lengths = [round(max(3.0, 12 / f) * FS_HZ) for f in freqs]
    f_inst = np.concatenate([np.full(n, f) for n, f in zip(lengths, freqs, strict=True)])
    amp = np.repeat(amplitudes_dps or [AMPLITUDE_DPS] * len(freqs), lengths)
    ref_true = amp * np.sin(2 * np.pi * np.cumsum(f_inst) / FS_HZ)
    b, a = gyro_filter(zeta)
    rng = np.random.default_rng(seed)
    w = signal.lfilter(b, a, ref_true) + OUT_NOISE_DPS * rng.standard_normal(ref_true.size)
    return {
        "t_s": np.arange(ref_true.size) / FS_HZ,
        "out": BIAS_LSB + A_LSB * w,
        "ref_dps": ref_true + REF_NOISE_DPS * rng.standard_normal(ref_true.size),
    }


def results(res: FrequencyResponseAnalysis) -> dict[str, Result]:
    return {r.key: r for r in res.results}


def interp_crossing(f: np.ndarray, y: np.ndarray, level: float) -> float:
    """Hand rule of 5.5.5 b: first point below level, linear in log10 f with the previous."""
    i = int(np.flatnonzero(y < level)[0])
    x = np.interp(level, [y[i], y[i - 1]], np.log10([f[i], f[i - 1]]))
    return float(10**x)


STEP_CONDITIONS = Conditions(frequencies_hz=FREQS_HZ, settle_time_s=0.5)


def test_stepped_sine_bode_points_match_the_analytic_response() -> None:
    res = analyze_frequency_response(
        **stepped_sine(FREQS_HZ), conditions=STEP_CONDITIONS, device=LSB
    )
    bode = res.series["bode"].columns
    assert_allclose(bode["f_hz"], FREQS_HZ, rtol=1e-5)  # refined on ref: noise only
    h = h_analytic(bode["f_hz"])
    gain_true = 20 * np.log10(np.abs(h) / abs(h[0]))
    phase_true = np.degrees(np.unwrap(np.angle(h)))
    # Every point within 5 of its own standard uncertainties (the uncertainties are honest):
    # out noise 0.05 deg/s over >= 3000 samples on a 20 deg/s sine gives u ~ 1e-4 relative.
    assert np.all(np.abs(bode["gain_db"] - gain_true) <= 5 * bode["gain_u_db"] + 1e-12)
    assert np.all(np.abs(bode["phase_deg"] - phase_true) <= 5 * bode["phase_u_deg"])
    assert_allclose(bode["gain_db"][0], 0.0, atol=1e-12)
    json.dumps(res.series["bode"].to_json())


def test_stepped_sine_bandwidths_and_gain_peak_against_closed_form() -> None:
    rec = stepped_sine(FREQS_HZ)
    res = analyze_frequency_response(**rec, conditions=STEP_CONDITIONS, device=LSB)
    r = results(res)
    tr = truth(FREQS_HZ[0])
    f = np.asarray(FREQS_HZ)
    h = h_analytic(f)
    gain_true = 20 * np.log10(np.abs(h) / abs(h[0]))
    phase_true = np.degrees(np.unwrap(np.angle(h)))
    for key, y, level in (
        ("bandwidth_3db", gain_true, -3.0),
        ("bandwidth_90deg", phase_true, -90.0),
    ):
        res_k = r[key]
        assert res_k.status == "ok" and res_k.unit == "Hz" and res_k.item == "4.4.23"
        # The same interpolation applied to the noise-free curve at the same frequencies
        # differs from the exact crossing by the interpolation error (hand rule above):
        f_interp = interp_crossing(f, y, level)
        interp_err = abs(f_interp - tr[key])
        assert interp_err < 0.01  # 28.6..29.4 Hz and 19.5..20.5 Hz: short brackets
        # The analysis must give the interpolated value within 5 of its uncertainty, and so
        # the exact one within that plus the interpolation error.
        u = res_k.uncertainty
        assert u is not None and 0 < u < 0.01
        assert abs(res_k.value - f_interp) <= 5 * u
        assert abs(res_k.value - tr[key]) <= 5 * u + interp_err
    # Gain peak: a least-squares parabola of 1/|G|^2 over f^2 is exact for the analogue
    # second-order response (|H|^-2 = (1 - u)^2 + 4 zeta^2 u, u = (f/fn)^2); the digital
    # filter has it in tan(pi f / fs)^2 instead, which over 17..19.5 Hz at fs = 1 kHz differs
    # from f^2 by a nearly constant factor (1 + (pi f / fs)^2 * 2/3 = 1.002): the vertex moves by
    # well under 0.01 Hz and 0.001 dB. The noise (u about 5e-4 dB per point) moves the vertex of
    # a flat peak by a few hundredths of a Hz: 0.05 Hz.
    pk = r["gain_peak"]
    fpk = r["gain_peak_frequency"]
    assert pk.uncertainty is not None and fpk.uncertainty is not None
    assert_allclose(pk.value, tr["gain_peak"], atol=0.001 + 5 * pk.uncertainty)
    assert_allclose(fpk.value, tr["gain_peak_frequency"], atol=0.01 + 5 * fpk.uncertainty)
    # The propagated uncertainty of the vertex: about 1e-3 Hz from 5 points of u ~ 5e-4 dB.
    assert 1e-4 < fpk.uncertainty < 0.01
    assert (pk.unit, pk.item, fpk.unit) == ("dB", "4.4.24", "Hz")
    # -90 deg at 20 Hz comes before -3 dB at 29 Hz: it is the frequency band (5.5.5 b).
    assert r["bandwidth_3db"].inputs["frequency_band"].startswith("-90 deg")
    assert r["bandwidth_3db"].inputs["scale_factor"] == A_LSB
    for x in res.results:
        json.dumps(dict(x.inputs))


def test_coarse_grid_interpolation_error_is_inside_the_uncertainty() -> None:
    # A coarser grid (10 to 15 % steps) around the crossings: the linear interpolation of the
    # noise-free curve misses the exact -3 dB point by about 0.011 Hz (hand rule below). The
    # result's interpolation part of the uncertainty (linear against quadratic and cubic
    # interpolation through the neighbours) is meant to be conservative: at least that error.
    freqs = (0.5, 2.0, 5.0, 10.0, 15.0, 17.0, 18.2, 19.0, 21.0, 24.0, 27.0, 31.0, 35.0)
    res = analyze_frequency_response(
        **stepped_sine(freqs), conditions=Conditions(frequencies_hz=freqs), device=LSB
    )
    r = results(res)
    tr = truth(freqs[0])
    f = np.asarray(freqs)
    h = h_analytic(f)
    gain_true = 20 * np.log10(np.abs(h) / abs(h[0]))
    phase_true = np.degrees(np.unwrap(np.angle(h)))
    for key, y, level in (
        ("bandwidth_3db", gain_true, -3.0),
        ("bandwidth_90deg", phase_true, -90.0),
    ):
        interp_err = abs(interp_crossing(f, y, level) - tr[key])
        assert r[key].inputs["uncertainty_interpolation_hz"] >= interp_err
        assert r[key].uncertainty is not None
        assert abs(r[key].value - tr[key]) <= 3 * r[key].uncertainty


def test_transient_inside_the_fit_is_flagged() -> None:
    # Without settling, the 27 ms transient after each frequency change is inside the fit:
    # the first half of a step then differs from the second (by about 0.05 dB here, against
    # u of about 7e-4 dB per half), and the results say so. With 0.5 s of settling they agree.
    rec = stepped_sine(FREQS_HZ)
    raw = analyze_frequency_response(
        **rec, conditions=Conditions(frequencies_hz=FREQS_HZ), device=LSB
    )
    assert "transient" in raw.results[0].inputs["warning"]
    assert len(raw.results[0].inputs["method"]["steps_not_settled"]) >= 1
    settled = analyze_frequency_response(**rec, conditions=STEP_CONDITIONS, device=LSB)
    assert "warning" not in settled.results[0].inputs
    assert "steps_not_settled" not in settled.results[0].inputs["method"]


def test_steps_are_found_without_the_frequency_list() -> None:
    rec = stepped_sine(FREQS_HZ)
    with_list = results(analyze_frequency_response(**rec, conditions=STEP_CONDITIONS, device=LSB))
    found = analyze_frequency_response(**rec, conditions=Conditions(settle_time_s=0.5), device=LSB)
    assert_allclose(found.series["bode"].columns["f_hz"], FREQS_HZ, rtol=1e-5)
    for key, r in results(found).items():
        # Same steps; a step may start one period later or earlier (the transition cycle is
        # matched to the list within 10 % but starts a new step by the 1 % rule, so the
        # settling time counts from a different crossing): the same numbers within noise.
        assert_allclose(r.value, with_list[key].value, rtol=1e-4)
    steps, record = find_frequency_steps(rec["t_s"], rec["ref_dps"], settle_time_s=0.5)
    assert len(steps) == len(FREQS_HZ)
    # The 0.5 Hz step lasts 24 s = 12 periods, crossings upward at 0, 2, ... 24 s. The one at
    # t = 0 has no sample below the hysteresis before it, so cycles start at 2 s; 0.5 s of
    # settling from there drops the cycle 2..4 s: 10 periods from 4 to 24 s remain.
    assert steps[0].periods == 10
    assert_allclose(rec["t_s"][steps[0].start], 4.0, atol=1.5 / FS_HZ)
    assert record["cycles_found"] >= sum(max(3.0, 12 / f) * f for f in FREQS_HZ) - len(FREQS_HZ)


def test_negative_scale_factor_restores_the_phase() -> None:
    # A device whose output falls with rate: out = bias - 2 w; a = -2 LSB/(deg/s).
    rec = stepped_sine(FREQS_HZ)
    rec["out"] = 2 * BIAS_LSB - rec["out"]
    neg = Device(output_unit="LSB", scale_factor=-A_LSB)
    r = results(analyze_frequency_response(**rec, conditions=STEP_CONDITIONS, device=neg))
    assert_allclose(r["bandwidth_90deg"].value, FN_HZ, atol=0.01)


def test_table_amplitude_falling_at_high_frequency() -> None:
    # A table that reaches 20 deg/s up to 10 Hz and only 4 deg/s above (5.5.4: torque). The
    # response of a linear gyro does not depend on the amplitude: the same bandwidths. The
    # amplitude check of 5.5.4 (1/10..1/2 of a 100 deg/s range) fails at 4 deg/s.
    amps = tuple(AMPLITUDE_DPS if f <= 10 else 4.0 for f in FREQS_HZ)
    dev = Device(output_unit="LSB", scale_factor=A_LSB, measurement_range_dps=100.0)
    res = analyze_frequency_response(
        **stepped_sine(FREQS_HZ, amplitudes_dps=amps), conditions=STEP_CONDITIONS, device=dev
    )
    r = results(res)
    assert res.series["bode"].columns["f_hz"].size == len(FREQS_HZ)
    tr = truth(FREQS_HZ[0])
    # Noise relative to a 4 deg/s sine is 5 times larger than at 20: u about 5e-3 Hz, and the
    # interpolation error of these brackets is below 0.01 Hz (first test): 0.04 Hz.
    assert_allclose(r["bandwidth_3db"].value, tr["bandwidth_3db"], atol=0.04)
    assert_allclose(r["bandwidth_90deg"].value, FN_HZ, atol=0.04)
    assert_allclose(
        r["bandwidth_3db"].inputs["ref_amplitude_fraction_of_range"], [0.04, 0.2], rtol=1e-3
    )
    assert r["bandwidth_3db"].inputs["amplitude_as_5_5_4"] is False


def test_continuous_time_system_as_lsim_computes_it() -> None:
    # The analogue H(s) itself (no warping), simulated exactly for a piecewise-linear input:
    # the first-order-hold discretisation, which is what scipy.signal.lsim computes (equal to
    # it to 1e-14; lsim itself loops in Python and takes seconds). fs = 2 kHz.
    fs = 2000.0
    wn = 2 * math.pi * FN_HZ
    num, den, _ = signal.cont2discrete(([wn**2], [1.0, 2 * ZETA * wn, wn**2]), 1 / fs, method="foh")
    freqs = (0.5, 5.0, 10.0, 15.0, 17.6, 18.2, 18.8, 19.5, 20.5, 24.0, 28.6, 29.4, 35.0)
    f_inst = np.concatenate([np.full(round(max(3.0, 12 / f) * fs), f) for f in freqs])
    ref = AMPLITUDE_DPS * np.sin(2 * np.pi * np.cumsum(f_inst) / fs)
    out = signal.lfilter(np.ravel(num), den, ref)
    t = np.arange(ref.size) / fs
    res = analyze_frequency_response(
        t_s=t,
        out=out,
        ref_dps=ref,
        conditions=Conditions(frequencies_hz=freqs, settle_time_s=0.5),
        device=Device(),
    )
    r = results(res)
    # (0.5 s of settling: the transient after a frequency step decays as exp(-zeta wn t),
    # time constant 27 ms; without it a 3 s step's fit is off by about 0.2 %.)
    # Analogue closed form: r = f / fn exactly (no tan).
    h0 = 1 / abs(1 - (0.5 / FN_HZ) ** 2 + 2j * ZETA * 0.5 / FN_HZ)
    c = 1 - 2 * ZETA**2
    f3 = FN_HZ * math.sqrt(c + math.sqrt(c**2 + 10**0.3 / h0**2 - 1))
    # The gyro sees the piecewise-linear interpolation of the samples: at f its amplitude is
    # sinc(f / fs)^2 of the sine's (the triangle kernel's transform, zero phase): -0.006 dB
    # at 29 Hz. So the expected Bode is |H(f)| sinc(f/fs)^2, relative to 0.5 Hz, and the
    # hand rule of 5.5.5 b on it gives the expected reading (noise-free record: only the
    # residual of the transients after 0.5 s and of the fit, well under 1e-4 Hz).
    f = np.asarray(freqs)
    h = 1 / (1 - (f / FN_HZ) ** 2 + 2j * ZETA * f / FN_HZ) * np.sinc(f / fs) ** 2
    gain = 20 * np.log10(np.abs(h) / abs(h[0]))
    expected = interp_crossing(f, gain, -3.0)
    assert abs(expected - f3) < 0.01  # sinc and interpolation together move it < 0.01 Hz
    assert_allclose(r["bandwidth_3db"].value, expected, atol=1e-4)
    # The phase is not touched by the triangle kernel: -90 deg at fn (the linear
    # interpolation of the phase between 19.5 and 20.5 Hz, antisymmetric about fn on log f,
    # misses it by 3e-5 Hz).
    assert_allclose(r["bandwidth_90deg"].value, FN_HZ, atol=1e-4)
    assert_allclose(r["gain_peak_frequency"].value, FN_HZ * math.sqrt(c), atol=0.01)


def log_chirp(seconds: float = 60.0, seed: int = 2) -> dict[str, np.ndarray]:
    t = np.arange(round(seconds * FS_HZ)) / FS_HZ
    # Logarithmic chirp 0.5 -> 60 Hz, starting at zero rate (phi = -90: a sine).
    ref = AMPLITUDE_DPS * signal.chirp(t, 0.5, t[-1], 60.0, method="logarithmic", phi=-90)
    b, a = gyro_filter()
    rng = np.random.default_rng(seed)
    w = signal.lfilter(b, a, ref) + OUT_NOISE_DPS * rng.standard_normal(t.size)
    return {"t_s": t, "out": w, "ref_dps": ref}


def test_chirp_h1_with_coherence_against_closed_form() -> None:
    res = analyze_frequency_response(
        **log_chirp(),
        conditions=Conditions(excitation="chirp", frequencies_hz=(0.5, 60.0)),
        device=Device(),
    )
    r = results(res)
    bode = res.series["bode"].columns
    assert np.all(bode["coherence"] >= 0.9)
    assert bode["f_hz"].min() >= 0.5 and bode["f_hz"].max() <= 60.0
    # Reference: the median |G| over the lowest octave; its gain at 0.5..1 Hz is within
    # 0.005 dB of DC (|H(r(1 Hz))|^2 = 1 / ((1 - r^2)^2 + 4 zeta^2 r^2), r = 0.05: +0.0089 dB
    # at 1 Hz). So the truth is taken relative to DC, and the tolerance below covers it.
    tr = truth(1e-6)
    # Tolerance 0.5 % of the frequency: at the -3 dB point the gain falls about 22 dB per
    # decade, so 0.5 % is 0.047 dB of gain error, the class of a Welch H1 estimate with 15
    # segments (per-bin random error sqrt(1 - coh) / sqrt(2 * 15 * coh) at coh 0.9999 is
    # 0.003 relative = 0.02 dB), plus the 0.005 dB of the reference above.
    for key in ("bandwidth_3db", "bandwidth_90deg", "gain_peak_frequency"):
        assert r[key].status == "ok"
        assert_allclose(r[key].value, tr[key], rtol=5e-3)
    assert_allclose(r["gain_peak"].value, tr["gain_peak"], atol=0.05)
    assert r["bandwidth_3db"].inputs["method"]["segments"] == 15
    json.dumps(res.series["bode"].to_json())


def test_chirp_band_found_from_the_excitation() -> None:
    # No band stated: the excited bins (reference PSD within 30 dB of its maximum) bound it.
    # A log chirp 0.5..60 Hz has a PSD falling as 1/f, 21 dB over its band, so all of it is
    # kept, and nothing far above 60 Hz is (the PSD drops by orders of magnitude there).
    res = analyze_frequency_response(
        **log_chirp(), conditions=Conditions(excitation="chirp"), device=Device()
    )
    f = res.series["bode"].columns["f_hz"]
    assert f.min() < 1.0 and 55.0 < f.max() < 70.0
    # The bins just below 0.5 Hz hold window leakage: the reference octave starts where the
    # reference PSD is within 10 dB of its maximum, i.e. at the sweep's start, and the
    # results are those of the stated band (tolerances as in the chirp test above).
    r = results(res)
    assert r["gain_peak"].inputs["reference_band_hz"][0] >= 0.5
    tr = truth(1e-6)
    for key in ("bandwidth_3db", "bandwidth_90deg", "gain_peak_frequency"):
        assert_allclose(r[key].value, tr[key], rtol=5e-3)
    assert_allclose(r["gain_peak"].value, tr["gain_peak"], atol=0.05)


def test_chirp_without_a_coherent_response_is_inconclusive() -> None:
    # The output is noise unrelated to the reference: no bin reaches a coherence of 0.9.
    rec = log_chirp()
    rec["out"] = np.random.default_rng(5).standard_normal(rec["out"].size)
    res = analyze_frequency_response(
        **rec, conditions=Conditions(excitation="chirp"), device=Device()
    )
    assert [x.status for x in res.results] == ["inconclusive"] * 4
    assert "squared coherence >= 0.9" in (res.results[0].reason or "")


def test_sweep_that_stops_short_is_inconclusive() -> None:
    freqs = (0.5, 2.0, 5.0, 10.0, 15.0)  # below the peak (18 Hz), fn (20) and -3 dB (29)
    res = analyze_frequency_response(
        **stepped_sine(freqs), conditions=Conditions(frequencies_hz=freqs), device=LSB
    )
    r = results(res)
    for key in ("bandwidth_3db", "bandwidth_90deg", "gain_peak", "gain_peak_frequency"):
        assert r[key].status == "inconclusive" and r[key].value is None
    assert "not reached" in r["bandwidth_3db"].reason
    assert "ends with phase" in r["bandwidth_90deg"].reason
    assert "still rises" in r["gain_peak"].reason
    assert res.series["bode"].columns["f_hz"].size == len(freqs)


def test_critically_damped_has_no_gain_peak() -> None:
    # zeta = 1: |H|^-2 = (1 + r^2)^2, no peak; -90 deg still at fn; -3 dB closed form above.
    freqs = (0.5, 2.0, 5.0, 8.0, 10.0, 12.0, 13.0, 14.0, 16.0, 19.5, 20.5, 25.0)
    res = analyze_frequency_response(
        **stepped_sine(freqs, zeta=1.0), conditions=Conditions(frequencies_hz=freqs), device=LSB
    )
    r = results(res)
    tr = truth(0.5, zeta=1.0)
    assert_allclose(r["bandwidth_3db"].value, tr["bandwidth_3db"], rtol=2e-3)
    assert_allclose(r["bandwidth_90deg"].value, FN_HZ, rtol=2e-3)
    assert r["gain_peak"].status == "ok"
    assert_allclose(r["gain_peak"].value, 0.0, atol=1e-12)
    assert r["gain_peak"].inputs["local_maximum"] is False
    assert r["gain_peak_frequency"].status == "inconclusive"


def test_one_step_is_not_a_bode() -> None:
    res = analyze_frequency_response(
        **stepped_sine((5.0,)), conditions=Conditions(frequencies_hz=(5.0,)), device=LSB
    )
    assert [x.status for x in res.results] == ["inconclusive"] * 4
    assert "1 frequency step(s)" in (res.results[0].reason or "")
    assert not res.series


def test_first_crossing_by_hand() -> None:
    # y = 0 dB at 10 Hz, -6 dB at 100 Hz: -3 dB halfway in log10 f -> 10^1.5 = 31.62 Hz.
    # d xc / d y0 = (x1 - x0)(level - y1) / (y1 - y0)^2 = 3 / 36; d xc / d y1 = 0.5 / 6:
    # u(y) = 0.6 dB each -> u(xc) = sqrt(2) * 0.05 decade; u(f) = f ln(10) u(xc).
    c = first_crossing(np.array([10.0, 100.0]), np.array([0.0, -6.0]), np.array([0.6, 0.6]), -3.0)
    assert_allclose(c.f_hz, 10**1.5, rtol=1e-12)
    assert_allclose(c.u_hz, 10**1.5 * math.log(10) * math.sqrt(2) * 0.05, rtol=1e-12)
    assert (
        first_crossing(np.array([1.0, 2.0]), np.array([0.0, -1.0]), np.zeros(2), -3.0).f_hz is None
    )


def test_fit_sine_by_hand() -> None:
    # y = 3 sin(wt) + 4 cos(wt) + 1: phasor b - j a = 4 - 3j, amplitude 5, exact fit.
    t = np.arange(200) / 100.0 - 1.0
    w = 2 * np.pi * 2.0
    fit = fit_sine(t, 3 * np.sin(w * t) + 4 * np.cos(w * t) + 1, 2.0)
    assert_allclose([fit.phasor.real, fit.phasor.imag, fit.offset], [4.0, -3.0, 1.0], atol=1e-12)
    assert_allclose(abs(fit.phasor), 5.0, rtol=1e-12)


def test_bad_input_names_the_parameter() -> None:
    rec = stepped_sine((5.0, 10.0))
    with pytest.raises(ValueError, match="scale_factor is required"):
        analyze_frequency_response(
            **rec, conditions=STEP_CONDITIONS, device=Device(output_unit="V")
        )
    with pytest.raises(ValueError, match="out has"):
        analyze_frequency_response(
            t_s=rec["t_s"],
            out=rec["out"][:-1],
            ref_dps=rec["ref_dps"],
            conditions=STEP_CONDITIONS,
            device=LSB,
        )
    bad = dict(rec)
    bad["ref_dps"] = rec["ref_dps"].copy()
    bad["ref_dps"][7] = np.inf
    with pytest.raises(ValueError, match="ref_dps must be finite; sample 7"):
        analyze_frequency_response(**bad, conditions=STEP_CONDITIONS, device=LSB)
    jitter = dict(rec)
    jitter["t_s"] = rec["t_s"].copy()
    jitter["t_s"][100:] += 0.0005  # one interval of 1.5 ms among 1 ms ones
    with pytest.raises(ValueError, match=r"uniformly sampled for a chirp.*sample 100 "):
        analyze_frequency_response(**jitter, conditions=Conditions(excitation="chirp"), device=LSB)


def test_a_planned_step_too_short_where_the_crossing_lies_is_inconclusive() -> None:
    """5.5.4 asks for at least 4 periods per step. The 28.6 Hz step below lasts 2 periods, so
    it is dropped; the -3 dB crossing (29.0 Hz, ``truth``) then lies between the 24 and 35 Hz
    steps with that planned frequency unmeasured: inconclusive, naming it, never an
    interpolation across the gap. The gain peak (18.1 Hz) has its neighbours: still ok."""
    freqs = (0.5, 2.0, 5.0, 10.0, 15.0, 17.6, 18.2, 18.8, 20.5, 24.0, 28.6, 35.0)
    lengths = [round((2.0 / f if f == 28.6 else max(3.0, 12 / f)) * FS_HZ) for f in freqs]
    f_inst = np.concatenate([np.full(n, f) for n, f in zip(lengths, freqs, strict=True)])
    ref_true = AMPLITUDE_DPS * np.sin(2 * np.pi * np.cumsum(f_inst) / FS_HZ)
    b, a = gyro_filter()
    rng = np.random.default_rng(5)
    w = signal.lfilter(b, a, ref_true) + OUT_NOISE_DPS * rng.standard_normal(ref_true.size)
    res = analyze_frequency_response(
        t_s=np.arange(ref_true.size) / FS_HZ,
        out=BIAS_LSB + A_LSB * w,
        ref_dps=ref_true + REF_NOISE_DPS * rng.standard_normal(ref_true.size),
        conditions=Conditions(frequencies_hz=freqs, settle_time_s=0.5),
        device=LSB,
    )
    r = results(res)
    assert truth(0.5)["bandwidth_3db"] == pytest.approx(29.0, abs=0.05)
    bw = r["bandwidth_3db"]
    assert bw.status == "inconclusive" and bw.value is None
    assert "28.6 Hz have fewer than 4 whole periods (5.5.4)" in (bw.reason or "")
    assert "between the steps at 24 and 35 Hz" in (bw.reason or "")
    assert r["gain_peak"].status == "ok" and r["bandwidth_90deg"].status == "ok"
