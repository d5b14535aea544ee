"""Frequency band of IEC 62047-20 clause 5.5 (procedure 5.5.5, items 4.4.23 and 4.4.24).

A sinusoidal rate is applied about the input axis and the gyro output ``Sout`` is compared
with a reference angular-rate detector ``Rref`` recorded in sync (5.5.3). The transfer
function (30) ``G(jw) = Sout / Rref`` is estimated in one of two ways:

- stepped sine (the standard's procedure, 5.5.4: at least four periods per step): the record
  is split into frequency steps from the reference's zero crossings (see
  :func:`find_frequency_steps`), and at each step a least-squares sine
  ``a sin(wt) + b cos(wt) + c`` is fitted to the output and to the reference at the step
  frequency (refined on the reference by the four-parameter fit of IEEE Std 1057);
  G = phasor(out) / phasor(ref). Each step's two halves are compared (a steady-state check)
  and a transient left inside the fit is reported as a warning in the inputs;
- chirp (beyond the standard's stepped procedure; ``conditions.excitation == "chirp"``): the
  H1 estimate ``G = Pxy / Pxx`` from Welch cross and auto spectra, with the coherence
  ``|Pxy|^2 / (Pxx Pyy)``; only bins that are excited and coherent are kept.

The output is converted to deg/s with the device's scale factor (its sign matters for the
phase). The gain is |G| in dB relative to the low-frequency gain (the lowest frequency
measured, 5.5.5 a: calibrated to 0 dB), the phase arg G in degrees, unwrapped over frequency. The
bandwidths are the frequencies where the gain first falls to -3 dB and where the phase lag
first reaches 90 deg (5.5.5 b), each interpolated linearly in log10(f) between the two
measured points around the crossing; both are reported (the frequency band is whichever
comes first). The gain peak is the largest gain and its frequency (5.5.5 c), refined by a
least-squares parabola of 1/|G|^2 over f^2 (exact for a second-order response) on the points
within 0.5 dB of the maximum.

The module is pure (numpy and scipy) and returns frozen dataclasses.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy import signal

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series, Unit
from gyroqual.analysis.scale_factor import as_column, conversion_scale_factor, time_axis

Excitation = Literal["stepped_sine", "chirp"]

#: 5.5.4: a frequency step lasts at least four periods of its frequency.
MIN_PERIODS = 4
#: 5.5.5 b: the two bandwidth criteria.
GAIN_LEVEL_DB = -3.0
PHASE_LEVEL_DEG = -90.0
#: Chirp: keep bins whose squared coherence is at least this and whose reference PSD is
#: within 30 dB of its maximum (the excited band).
COHERENCE_MIN = 0.9
EXCITED_BELOW_MAX = 1e-3
#: Chirp: the low-frequency reference octave starts where the reference PSD is within
#: 10 dB of its maximum.
REFERENCE_BELOW_MAX = 0.1
#: Stepped sine: a cycle belongs to a listed frequency when within 10 % of it; a step's edge
#: cycles more than 1 % off its median period are transitions and are dropped.
ASSIGN_TOLERANCE = 0.10
EDGE_TOLERANCE = 0.01
#: Stepped sine without a frequency list: a new step starts where a period differs from the
#: previous one by more than 1 % (steps closer than 1 % need ``frequencies_hz``).
STEP_JUMP = 0.01
#: Zero crossings of the reference count with a hysteresis of this fraction of its largest
#: amplitude (so a table that cannot reach the full amplitude at high frequencies, 5.5.4,
#: still has its steps found down to a tenth of it).
HYSTERESIS = 0.1
#: Steady-state check of a step: its two halves' G may differ by noise (3 standard
#: uncertainties) and at least by these before a transient is suspected.
SETTLED_DB = 0.01
SETTLED_DEG = 0.1
#: Gain peak: least-squares parabola over the contiguous points within 0.5 dB of the maximum.
PEAK_WINDOW_DB = 0.5
_DB_PER_NEPER = 20.0 / math.log(10.0)


@dataclass(frozen=True)
class FrequencyResponseAnalysis:
    """Results (bandwidth_3db, bandwidth_90deg, gain_peak, gain_peak_frequency) and the Bode."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


@dataclass(frozen=True)
class FrequencyStep:
    """Samples ``start:stop`` of one stepped-sine frequency, whole periods only.

    ``f_hz`` is the mean frequency of its zero-crossing periods, ``periods`` their number,
    ``listed_hz`` the frequency of ``conditions.frequencies_hz`` it was matched to (or None).
    """

    start: int
    stop: int
    f_hz: float
    periods: int
    listed_hz: float | None = None


@dataclass(frozen=True)
class SineFit:
    """Least-squares sine ``a sin(2 pi f t) + b cos(2 pi f t) + c`` (IEEE Std 1057 3-param).

    ``phasor = b - j a`` (so that the signal is ``Re(phasor * exp(j w t)) + c``);
    ``amplitude_u`` and ``phase_u_rad`` are standard uncertainties from the residual scatter.
    """

    f_hz: float
    phasor: complex
    offset: float
    amplitude_u: float
    phase_u_rad: float
    residual_rms: float
    n: int


@dataclass(frozen=True)
class BodePoints:
    """The measured frequency response, sorted by frequency.

    ``gain_db`` is relative to ``reference_gain`` (|G| at the low-frequency reference),
    ``phase_deg`` unwrapped; ``*_u`` are standard uncertainties; ``coherence`` is the
    squared coherence (chirp) or None (stepped sine).
    """

    f_hz: np.ndarray
    gain_db: np.ndarray
    phase_deg: np.ndarray
    gain_u_db: np.ndarray
    phase_u_deg: np.ndarray
    coherence: np.ndarray | None
    reference_gain: float
    reference_phase_deg: float
    reference_band_hz: tuple[float, float]
    inputs: Mapping[str, Any]


# --------------------------------------------------------------------------- sine fits


def fit_sine(t_s: np.ndarray, y: np.ndarray, f_hz: float) -> SineFit:
    """Three-parameter least-squares sine fit at a known frequency (IEEE Std 1057, 5.5.5).

    ``t_s`` should be centred on the window (it sets the phase origin; the ratio of two fits
    on the same ``t_s`` does not depend on it). Raises ValueError for fewer than 4 samples.
    """
    if y.size < 4:
        raise ValueError(f"a sine fit needs at least 4 samples, got {y.size}")
    w = 2.0 * math.pi * f_hz
    x = np.column_stack([np.sin(w * t_s), np.cos(w * t_s), np.ones_like(t_s)])
    coef, _, _, _ = np.linalg.lstsq(x, y, rcond=None)
    a, b, c = (float(v) for v in coef)
    resid = y - x @ coef
    dof = y.size - 3
    s2 = float(resid @ resid) / dof if dof > 0 else float("nan")
    cov = s2 * np.linalg.inv(x.T @ x)[:2, :2]
    amp = math.hypot(a, b)
    if amp > 0:
        # |P| = sqrt(a^2 + b^2), arg P = atan2(-a, b): gradients in (a, b).
        g_amp = np.array([a, b]) / amp
        g_ph = np.array([-b, a]) / amp**2
        amp_u = float(np.sqrt(g_amp @ cov @ g_amp))
        ph_u = float(np.sqrt(g_ph @ cov @ g_ph))
    else:
        amp_u = ph_u = float("nan")
    return SineFit(
        f_hz=float(f_hz),
        phasor=complex(b, -a),
        offset=c,
        amplitude_u=amp_u,
        phase_u_rad=ph_u,
        residual_rms=float(np.sqrt(np.mean(resid**2))),
        n=int(y.size),
    )


def refine_frequency(t_s: np.ndarray, y: np.ndarray, f0_hz: float, iterations: int = 10) -> float:
    """Frequency of a sine by the four-parameter least-squares fit (IEEE Std 1057 4.1.3.3).

    Gauss-Newton from ``f0_hz``: each pass fits ``a sin + b cos + c`` and a frequency
    correction ``dw`` from the linearised term ``t (a cos(wt) - b sin(wt))``. Returns
    ``f0_hz`` unchanged if the iteration wanders more than 5 % away (a bad start).
    """
    w = 2.0 * math.pi * f0_hz
    ones = np.ones_like(t_s)
    for _ in range(iterations):
        s, c = np.sin(w * t_s), np.cos(w * t_s)
        coef, _, _, _ = np.linalg.lstsq(np.column_stack([s, c, ones]), y, rcond=None)
        a, b = float(coef[0]), float(coef[1])
        d = np.column_stack([s, c, ones, t_s * (a * c - b * s)])
        sol, _, _, _ = np.linalg.lstsq(d, y, rcond=None)
        dw = float(sol[3])
        w += dw
        if abs(dw) <= 1e-12 * abs(w):
            break
    f = w / (2.0 * math.pi)
    if not np.isfinite(f) or abs(f / f0_hz - 1.0) > 0.05:
        return float(f0_hz)
    return float(f)


# --------------------------------------------------------------------------- stepped sine


def _upward_zero_crossings(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Times and sample indices ``m`` (x[m] <= 0 < x[m+1]) of upward zero crossings of ``x``.

    A Schmitt trigger at +/- 1/10 of the record's amplitude (half the span from its 1st to
    its 99th percentile) keeps noise near zero from
    counting: a crossing counts only between a sample below -h and the next above +h, and
    it is the last sign change between them, interpolated linearly in time.
    """
    amp = 0.5 * float(np.percentile(x, 99) - np.percentile(x, 1))
    if not amp > 0:
        return np.empty(0), np.empty(0, dtype=int)
    h = HYSTERESIS * amp
    armed = np.flatnonzero(np.abs(x) > h)
    if armed.size < 2:
        return np.empty(0), np.empty(0, dtype=int)
    pos = x[armed] > 0
    rising = ~pos[:-1] & pos[1:]
    first_above = armed[1:][rising]
    zc = np.flatnonzero((x[:-1] <= 0) & (x[1:] > 0))
    m = zc[np.searchsorted(zc, first_above, side="left") - 1]
    tc = t[m] + (t[m + 1] - t[m]) * (-x[m]) / (x[m + 1] - x[m])
    return tc, m


def find_frequency_steps(
    t_s: np.ndarray,
    ref_dps: np.ndarray,
    *,
    frequencies_hz: Sequence[float] | None = None,
    settle_time_s: float = 0.0,
) -> tuple[tuple[FrequencyStep, ...], dict[str, Any]]:
    """Split a stepped-sine record into its frequency steps (5.5.4, 5.5.5).

    The reference rate's upward zero crossings (mean removed, with hysteresis) cut it into
    cycles; each cycle's frequency is 1 / its period. With ``frequencies_hz`` each cycle is
    matched to the nearest listed frequency (in log f) when within 10 % of it, else to
    none; without, consecutive cycles whose periods differ by at most 1 % form one step.
    A run of cycles of one frequency is a step: its edge cycles more than 1 % off the step's
    median period (transitions) and the cycles that start within ``settle_time_s`` are
    dropped, and a step keeps whole periods only. Steps with fewer than 4 periods left
    (5.5.4) are dropped; with ``frequencies_hz`` the longest step of each listed frequency
    is kept. Returns the steps in time order and a record for ``inputs``.
    """
    x = ref_dps - np.median(ref_dps)
    tc, m = _upward_zero_crossings(t_s, x)
    record: dict[str, Any] = {
        "segmentation": (
            "upward zero crossings of ref (hysteresis +/- 1/10 of its amplitude); "
            "cycles matched to "
            + (
                "conditions.frequencies_hz within 10 %"
                if frequencies_hz
                else "runs of consecutive periods within 1 %"
            )
            + "; edge cycles > 1 % off the step's median period and the settling time dropped"
        ),
        "cycles_found": max(int(tc.size) - 1, 0),
    }
    if tc.size < 2:
        return (), record
    period = np.diff(tc)
    f_cyc = 1.0 / period
    if frequencies_hz:
        listed = np.asarray(frequencies_hz, dtype=float)
        dist = np.abs(np.log(f_cyc)[:, None] - np.log(listed)[None, :])
        nearest = np.argmin(dist, axis=1)
        label = np.where(
            dist[np.arange(f_cyc.size), nearest] <= math.log1p(ASSIGN_TOLERANCE), nearest, -1
        )
    else:
        jump = np.abs(period[1:] / period[:-1] - 1.0) > STEP_JUMP
        label = np.concatenate(([0], np.cumsum(jump)))
    # Runs of equal label.
    cuts = np.flatnonzero(np.diff(label) != 0) + 1
    bounds = np.concatenate(([0], cuts, [label.size]))
    steps: list[FrequencyStep] = []
    rejected: list[dict[str, Any]] = []
    for i0, i1 in itertools.pairwise(bounds):
        lab = int(label[i0])
        if lab < 0:
            continue
        med = float(np.median(period[i0:i1]))
        lo, hi = int(i0), int(i1)
        while lo < hi and abs(period[lo] / med - 1.0) > EDGE_TOLERANCE:
            lo += 1
        while hi > lo and abs(period[hi - 1] / med - 1.0) > EDGE_TOLERANCE:
            hi -= 1
        if settle_time_s > 0 and lo < hi:
            lo = max(lo, int(np.searchsorted(tc, tc[int(i0)] + settle_time_s, side="left")))
        n_per = hi - lo
        f_step = float(n_per / (tc[hi] - tc[lo])) if n_per > 0 else 1.0 / med
        listed_hz = float(frequencies_hz[lab]) if frequencies_hz else None
        if n_per < MIN_PERIODS:
            if int(i1 - i0) >= 2:  # a lone transition cycle is not worth a line
                rejected.append(
                    {
                        "f_hz": f_step,
                        "periods": int(max(n_per, 0)),
                        "reason": "fewer than 4 periods (5.5.4)",
                    }
                )
            continue
        steps.append(FrequencyStep(int(m[lo]) + 1, int(m[hi]) + 1, f_step, n_per, listed_hz))
    if frequencies_hz:
        best: dict[float, FrequencyStep] = {}
        for s in steps:
            key = float(s.listed_hz) if s.listed_hz is not None else s.f_hz
            if key not in best or s.periods > best[key].periods:
                best[key] = s
        dropped = len(steps) - len(best)
        steps = sorted(best.values(), key=lambda s: s.start)
        record["frequencies_missing_hz"] = [
            float(f) for f in frequencies_hz if float(f) not in best
        ]
        if dropped:
            record["repeated_steps_dropped"] = dropped
    if rejected:
        record["steps_rejected"] = rejected
    return tuple(steps), record


def _short_steps_text(record: Mapping[str, Any]) -> str:
    """ "; too short (5.5.4: at least 4 whole periods): 1 Hz (0 periods), ..." or ""."""
    parts = [
        f"{r['f_hz']:.3g} Hz ({r['periods']} whole periods)"
        for r in record.get("steps_rejected", ())
    ]
    seen = [float(r["f_hz"]) for r in record.get("steps_rejected", ())]
    parts += [
        f"{f:g} Hz (planned, not found)"
        for f in record.get("frequencies_missing_hz", ())
        if not any(abs(float(f) - g) <= 0.01 * float(f) for g in seen)
    ]
    if not parts:
        return ""
    return f"; steps with fewer than {MIN_PERIODS} whole periods (5.5.4): " + ", ".join(parts)


def _missing_between(bode_inputs: Mapping[str, Any], f_lo: float, f_hi: float) -> list[float]:
    """Planned frequencies (``frequencies_hz``) strictly between f_lo and f_hi that have no
    step of at least 4 whole periods (5.5.4): the curve was not measured there."""
    missing = bode_inputs.get("frequencies_missing_hz") or ()
    return [float(f) for f in missing if f_lo < float(f) < f_hi]


def stepped_sine_bode(
    t_s: np.ndarray,
    out_dps: np.ndarray,
    ref_dps: np.ndarray,
    *,
    frequencies_hz: Sequence[float] | None = None,
    settle_time_s: float = 0.0,
) -> BodePoints | str:
    """G(jw) (30) per frequency step by least-squares sine fits (5.5.5); a reason if none.

    At each step of :func:`find_frequency_steps` the frequency is refined on the reference
    (four-parameter fit), then a sine at that frequency is fitted to the output and the
    reference over the same whole periods; G = phasor(out) / phasor(ref).
    """
    steps, record = find_frequency_steps(
        t_s, ref_dps, frequencies_hz=frequencies_hz, settle_time_s=settle_time_s
    )
    if len(steps) < 2:
        short = _short_steps_text(record)
        return (
            f"{len(steps)} frequency step(s) of at least {MIN_PERIODS} periods found in ref "
            f"({record['cycles_found']} cycles); a Bode needs at least 2" + short
        )
    f = np.empty(len(steps))
    g = np.empty(len(steps), dtype=complex)
    g_rel_u = np.empty(len(steps))
    ph_u = np.empty(len(steps))
    ref_amp = np.empty(len(steps))
    drifts: list[tuple[FrequencyStep, float, float, bool]] = []
    for k, s in enumerate(steps):
        tt = t_s[s.start : s.stop]
        tt = tt - 0.5 * (tt[0] + tt[-1])
        f_k = refine_frequency(tt, ref_dps[s.start : s.stop], s.f_hz)
        fr = fit_sine(tt, ref_dps[s.start : s.stop], f_k)
        fo = fit_sine(tt, out_dps[s.start : s.stop], f_k)
        f[k] = f_k
        g[k] = fo.phasor / fr.phasor
        ref_amp[k] = abs(fr.phasor)
        # A dead output (zero amplitude) has no relative uncertainty: inf, and gain -inf dB.
        g_rel_u[k] = (
            math.hypot(fo.amplitude_u / abs(fo.phasor), fr.amplitude_u / abs(fr.phasor))
            if abs(fo.phasor) > 0
            else math.inf
        )
        ph_u[k] = math.hypot(fo.phase_u_rad, fr.phase_u_rad)
        drift = _halves_difference(t_s, out_dps, ref_dps, s, f_k)
        if drift is not None:
            drifts.append((s, *drift))
    order = np.argsort(f)
    steps_sorted = [steps[i] for i in order]
    f, g, g_rel_u, ph_u, ref_amp = f[order], g[order], g_rel_u[order], ph_u[order], ref_amp[order]
    record["steps"] = [
        {
            "f_hz": float(f[k]),
            "listed_hz": s.listed_hz,
            "periods": s.periods,
            "t_start_s": float(t_s[s.start]),
            "t_stop_s": float(t_s[s.stop - 1]),
            "ref_amplitude_dps": float(ref_amp[k]),
        }
        for k, s in enumerate(steps_sorted)
    ]
    record["fit"] = "least-squares a sin + b cos + c at the step frequency (IEEE Std 1057)"
    unsettled = [
        {"f_hz": d[0].f_hz, "half_difference_db": d[1], "half_difference_deg": d[2]}
        for d in drifts
        if d[3]
    ]
    record["steady_state_check"] = (
        "G of the first and second half of each step agree within 3 standard uncertainties "
        f"(at least {SETTLED_DB:g} dB, {SETTLED_DEG:g} deg)"
    )
    if unsettled:
        record["steps_not_settled"] = unsettled
        record["warning"] = (
            f"{len(unsettled)} step(s) change between their halves: a transient after the "
            "frequency change is inside the fit; state or lengthen conditions.settle_time_s"
        )
    g0 = abs(g[0])
    gain_u = _DB_PER_NEPER * np.sqrt(g_rel_u**2 + g_rel_u[0] ** 2)
    gain_u[0] = 0.0
    return _bode(
        f,
        g,
        gain_u,
        np.degrees(ph_u),
        None,
        reference_gain=g0,
        reference_phase=float(np.angle(g[0])),
        reference_band=(float(f[0]), float(f[0])),
        inputs=record,
    )


def _halves_difference(
    t_s: np.ndarray, out_dps: np.ndarray, ref_dps: np.ndarray, step: FrequencyStep, f_hz: float
) -> tuple[float, float, bool] | None:
    """Steady-state check of one step: G of its first and second half (whole periods).

    Returns (gain difference dB, phase difference deg, significant) or None when the step
    is too short to split (fewer than 4 periods per half).
    """
    n_half = step.periods // 2
    if n_half < MIN_PERIODS:
        return None
    mid = step.start + round((step.stop - step.start) * n_half / step.periods)
    gs: list[complex] = []
    us: list[tuple[float, float]] = []
    for a, b in ((step.start, mid), (mid, step.stop)):
        tt = t_s[a:b] - 0.5 * (t_s[a] + t_s[b - 1])
        fo = fit_sine(tt, out_dps[a:b], f_hz)
        fr = fit_sine(tt, ref_dps[a:b], f_hz)
        if abs(fo.phasor) == 0 or abs(fr.phasor) == 0:
            return None
        gs.append(fo.phasor / fr.phasor)
        us.append(
            (
                math.hypot(fo.amplitude_u / abs(fo.phasor), fr.amplitude_u / abs(fr.phasor)),
                math.hypot(fo.phase_u_rad, fr.phase_u_rad),
            )
        )
    d_db = 20.0 * math.log10(abs(gs[1]) / abs(gs[0]))
    d_deg = math.degrees(float(np.angle(gs[1] / gs[0])))
    u_db = _DB_PER_NEPER * math.hypot(us[0][0], us[1][0])
    u_deg = math.degrees(math.hypot(us[0][1], us[1][1]))
    significant = abs(d_db) > max(3.0 * u_db, SETTLED_DB) or abs(d_deg) > max(
        3.0 * u_deg, SETTLED_DEG
    )
    return d_db, d_deg, bool(significant)


# --------------------------------------------------------------------------- chirp


def chirp_bode(
    t_s: np.ndarray,
    out_dps: np.ndarray,
    ref_dps: np.ndarray,
    *,
    band_hz: tuple[float, float] | None = None,
    nperseg: int | None = None,
) -> BodePoints | str:
    """G(jw) (30) from a chirp by H1 = Pxy / Pxx with coherence (beyond 5.5.5's steps).

    Welch estimates (sine window, 50 % overlap, ``nperseg`` default n // 8, so about 15
    segments) of the reference auto spectrum Pxx, the output auto spectrum Pyy and the cross
    spectrum Pxy. The sine window is chosen because its square sums to a constant at 50 %
    overlap: along a sweep, the output lags the reference by the gyro's group delay, and with
    a Hann window that lag ripples the estimate by about (delay / 2) d/dt ln(sum w^2), some
    0.1 dB near a resonance; with the sine window the ripple cancels. Bins are kept when
    excited (Pxx within 30 dB of its maximum), inside ``band_hz`` when given, and coherent
    (|Pxy|^2 / (Pxx Pyy) >= 0.9). Standard
    uncertainties: the random error of H1 from the coherence (Bendat and Piersol),
    relative u(|G|) = u(arg G) [rad] = sqrt(1 - g^2) / (|g| sqrt(2 n_d)), n_d = number of
    segments, combined with a systematic part, the difference to the same estimate with
    half the segment length, and with the reference octave's own uncertainty. The low-frequency reference gain is the median |G| over an octave of kept bins
    from the lowest one whose reference PSD is within 10 dB of its maximum (so that poorly
    excited bins at the edge of the sweep do not shift the whole curve). The chirp should dwell long enough at its
    lowest frequencies (a logarithmic chirp does; a fast linear one spends less than a period
    there, and the coherence does not show it). Raises ValueError if the sampling is not
    uniform (within 1 % of the median interval).
    """
    dt = np.diff(t_s)
    dt_med = float(np.median(dt))
    if np.max(np.abs(dt - dt_med)) > 0.01 * dt_med:
        bad = int(np.argmax(np.abs(dt - dt_med))) + 1
        raise ValueError(
            f"t_s must be uniformly sampled for a chirp (Welch spectra); sample {bad} is "
            f"{dt[bad - 1]:g} s after the previous one, the median interval is {dt_med:g} s"
        )
    fs = 1.0 / dt_med
    n = t_s.size
    seg = nperseg if nperseg is not None else max(16, n // 8)
    if seg > n:
        raise ValueError(f"nperseg ({seg}) exceeds the record length ({n} samples)")
    freq, pxx, h, coh = _h1(ref_dps, out_dps, fs, seg)
    n_d = 1 + (n - seg) // (seg - seg // 2)
    keep = (freq > 0) & (pxx >= EXCITED_BELOW_MAX * float(np.max(pxx))) & np.isfinite(coh)
    if band_hz is not None:
        keep &= (freq >= band_hz[0]) & (freq <= band_hz[1])
    excited = int(np.count_nonzero(keep))
    keep &= coh >= COHERENCE_MIN
    record: dict[str, Any] = {
        "method": "H1 = Pxy / Pxx (Welch, sine window, 50 % overlap)",
        "nperseg": int(seg),
        "segments": int(n_d),
        "resolution_hz": float(fs / seg),
        "sample_rate_hz": fs,
        "coherence_min": COHERENCE_MIN,
        "excited_bins": excited,
        "coherent_bins": int(np.count_nonzero(keep)),
        "excited": "reference PSD within 30 dB of its maximum",
    }
    if band_hz is not None:
        record["band_hz"] = [float(band_hz[0]), float(band_hz[1])]
    if np.count_nonzero(keep) < 2:
        return (
            f"{int(np.count_nonzero(keep))} of {excited} excited bins have a squared coherence "
            f">= {COHERENCE_MIN}; a Bode needs at least 2"
        )
    f, g, c = freq[keep], h[keep], coh[keep]
    rel_u = np.sqrt(1.0 - np.minimum(c, 1.0)) / (np.sqrt(c) * math.sqrt(2.0 * n_d))
    # Systematic part: H1 along a sweep depends on the segmenting (window leakage, the sweep
    # within a segment). The same estimate with half the segment length, interpolated onto
    # these bins, differs from this one by about that much: taken as a standard uncertainty.
    sys_db = np.zeros(f.size)
    sys_deg = np.zeros(f.size)
    if seg // 2 >= 16:
        freq2, _, h2, _ = _h1(ref_dps, out_dps, fs, seg // 2)
        ok2 = np.isfinite(h2)
        h2i = np.interp(f, freq2[ok2], h2[ok2].real) + 1j * np.interp(f, freq2[ok2], h2[ok2].imag)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = g / h2i
        sys_db = np.abs(20.0 * np.log10(np.abs(ratio)))
        sys_deg = np.abs(np.degrees(np.angle(ratio)))
        sys_db[~np.isfinite(sys_db)] = np.inf
        sys_deg[~np.isfinite(sys_deg)] = np.inf
        record["systematic"] = (
            "difference to the H1 estimate with nperseg // 2, interpolated onto these bins"
        )
    # The reference octave starts at the lowest kept bin that is well excited (reference PSD
    # within 10 dB of its maximum): the bins just below a sweep's start hold window leakage
    # and the start transient, coherent but not the steady response.
    strong = np.flatnonzero(pxx[keep] >= REFERENCE_BELOW_MAX * float(np.max(pxx)))
    f_a = float(f[strong[0]]) if strong.size else float(f[0])
    ref_sel = (f >= f_a) & (f <= 2.0 * f_a)
    g0 = float(np.median(np.abs(g[ref_sel])))
    ph0 = float(np.angle(np.mean(g[ref_sel])))
    gain_u = np.hypot(_DB_PER_NEPER * rel_u, sys_db)
    phase_u = np.hypot(np.degrees(rel_u), sys_deg)
    # The reference octave's own uncertainty: its random part averages over its bins, its
    # systematic part does not.
    n_ref = int(np.count_nonzero(ref_sel))
    u_ref = math.hypot(
        float(np.median(_DB_PER_NEPER * rel_u[ref_sel])) / math.sqrt(n_ref),
        float(np.median(sys_db[ref_sel])),
    )
    record["reference_u_db"] = u_ref
    return _bode(
        f,
        g,
        np.hypot(gain_u, u_ref),
        phase_u,
        c,
        reference_gain=g0,
        reference_phase=ph0,
        reference_band=(float(f[ref_sel][0]), float(f[ref_sel][-1])),
        inputs=record,
    )


def _h1(
    x: np.ndarray, y: np.ndarray, fs: float, seg: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Welch (sine window, 50 % overlap) frequencies, Pxx, H1 = Pxy / Pxx and coherence."""
    kw: dict[str, Any] = {"fs": fs, "nperseg": seg, "window": "cosine", "detrend": "constant"}
    freq, pxx = signal.welch(x, **kw)
    _, pyy = signal.welch(y, **kw)
    _, pxy = signal.csd(x, y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = pxy / pxx
        coh = np.abs(pxy) ** 2 / (pxx * pyy)
    return freq, pxx, h, coh


def _bode(
    f: np.ndarray,
    g: np.ndarray,
    gain_u_db: np.ndarray,
    phase_u_deg: np.ndarray,
    coherence: np.ndarray | None,
    *,
    reference_gain: float,
    reference_phase: float,
    reference_band: tuple[float, float],
    inputs: Mapping[str, Any],
) -> BodePoints:
    gain_db = 20.0 * np.log10(np.abs(g) / reference_gain)
    # Unwrap from the first point taken in (-180, 180]; the rest follows it continuously.
    phase = np.degrees(np.unwrap(np.angle(g)))
    phase += 360.0 * round((float(np.degrees(reference_phase)) - phase[0]) / 360.0)
    return BodePoints(
        f_hz=f,
        gain_db=gain_db,
        phase_deg=phase,
        gain_u_db=gain_u_db,
        phase_u_deg=phase_u_deg,
        coherence=coherence,
        reference_gain=float(reference_gain),
        reference_phase_deg=float(np.degrees(reference_phase)),
        reference_band_hz=reference_band,
        inputs=inputs,
    )


# --------------------------------------------------------------------------- read-outs


@dataclass(frozen=True)
class Crossing:
    """Where a curve first falls below ``level``: the frequency, its standard uncertainty
    and the bracketing points; ``f_hz`` is None (with ``reason``) when it does not.

    ``u_hz`` combines ``u_noise_hz`` (the points' noise through the interpolation) and
    ``u_interpolation_hz`` (the linear interpolation against quadratic and cubic ones through
    the neighbouring points, a conservative estimate of the interpolation error).
    """

    f_hz: float | None
    u_hz: float | None
    bracket: tuple[int, int] | None
    reason: str | None = None
    u_noise_hz: float | None = None
    u_interpolation_hz: float | None = None


def _polynomial_crossing(
    x: np.ndarray, y: np.ndarray, level: float, lo: float, hi: float
) -> float | None:
    """log10 f where the interpolating polynomial through the (log10 f, y) points meets
    ``level`` in [lo, hi]; None if it does not there exactly once."""
    coef = np.polyfit(x, y - level, x.size - 1)
    roots = np.roots(coef)
    inside = [float(r.real) for r in roots if abs(r.imag) < 1e-9 and lo <= r.real <= hi]
    return inside[0] if len(inside) == 1 else None


def first_crossing(f_hz: np.ndarray, y: np.ndarray, u: np.ndarray, level: float) -> Crossing:
    """First frequency where ``y`` falls below ``level``, linear in log10(f) (5.5.5 b).

    The uncertainty propagates the standard uncertainties ``u`` of the two bracketing
    points through the interpolation and adds, in quadrature, the largest difference between
    the linear interpolation and the quadratic (with the previous or the next point) or cubic
    (with both) ones, a conservative estimate of the interpolation error; with no
    neighbouring point, that part is not assessed.
    """
    below = np.flatnonzero(y < level)
    if below.size == 0:
        return Crossing(None, None, None, "not reached")
    i = int(below[0])
    if i == 0:
        return Crossing(None, None, None, "already below at the lowest frequency")
    x0, x1 = math.log10(f_hz[i - 1]), math.log10(f_hz[i])
    y0, y1 = float(y[i - 1]), float(y[i])
    frac = (level - y0) / (y1 - y0)
    xc = x0 + frac * (x1 - x0)
    # d xc / d y0 = (x1 - x0) (level - y1) / (y1 - y0)^2 ; d xc / d y1 = -(x1 - x0) frac / (y1 - y0)
    d0 = (x1 - x0) * (level - y1) / (y1 - y0) ** 2
    d1 = -(x1 - x0) * frac / (y1 - y0)
    ux = math.hypot(d0 * float(u[i - 1]), d1 * float(u[i]))
    fc = 10.0**xc
    u_noise = fc * math.log(10.0) * ux
    u_interp: float | None = None
    diffs = []
    for idx in ((i - 2, i - 1, i), (i - 1, i, i + 1), (i - 2, i - 1, i, i + 1)):
        if idx[0] < 0 or idx[-1] >= f_hz.size or not np.all(np.isfinite(y[list(idx)])):
            continue
        sel = list(idx)
        xq = _polynomial_crossing(np.log10(f_hz[sel]), y[sel], level, x0, x1)
        if xq is not None:
            diffs.append(abs(10.0**xq - fc))
    if diffs:
        u_interp = max(diffs)
    parts = [v for v in (u_noise, u_interp) if v is not None and np.isfinite(v)]
    u_total = math.sqrt(sum(v * v for v in parts)) if parts else None
    return Crossing(
        fc,
        u_total,
        (i - 1, i),
        u_noise_hz=u_noise if np.isfinite(u_noise) else None,
        u_interpolation_hz=u_interp,
    )


def peak_window(y: np.ndarray, i_pk: int, window: float = PEAK_WINDOW_DB) -> slice:
    """Contiguous points around the maximum ``i_pk`` within ``window`` of it (at least the
    maximum and its two neighbours)."""
    lo, hi = i_pk - 1, i_pk + 2
    while lo > 0 and y[lo - 1] >= y[i_pk] - window:
        lo -= 1
    while hi < y.size and y[hi] >= y[i_pk] - window:
        hi += 1
    return slice(max(lo, 0), min(hi, y.size))


@dataclass(frozen=True)
class Peak:
    """The gain peak read from a parabola: frequency and gain with standard uncertainties
    (the points' noise through the fit; None when the fit fell back to the largest point)."""

    f_hz: float
    gain_db: float
    u_f_hz: float | None
    u_gain_db: float | None
    fitted: bool


def parabola_peak(f_hz: np.ndarray, gain_db: np.ndarray, gain_u_db: np.ndarray, i_pk: int) -> Peak:
    """Peak from a least-squares parabola of 1/|G|^2 over f^2 (5.5.5 c).

    For a second-order response 1/|G|^2 = (1 - u)^2 + 4 zeta^2 u with u = (f / fn)^2 is
    exactly such a parabola, so the vertex is the true peak; any smooth peak is a parabola
    near its vertex. The points' standard uncertainties ``gain_u_db`` propagate through the
    (unweighted) fit to the vertex. Falls back to the point ``i_pk`` if the fit has no
    minimum inside the points' frequency range.
    """
    fallback = Peak(float(f_hz[i_pk]), float(gain_db[i_pk]), None, _finite(gain_u_db[i_pk]), False)
    u = f_hz**2
    p = 10.0 ** (-gain_db / 10.0)
    x = np.column_stack([u**2, u, np.ones_like(u)])
    coef, _, _, _ = np.linalg.lstsq(x, p, rcond=None)
    a, b, c = (float(v) for v in coef)
    if not a > 0:
        return fallback
    uv = -b / (2.0 * a)
    pv = c - b * b / (4.0 * a)
    if not (u[0] <= uv <= u[-1] and pv > 0):
        return fallback
    # Coefficient covariance of the unweighted fit with independent point errors
    # sigma_p = p ln(10)/10 u_dB: C = A diag(sigma_p^2) A^T, A = (X^T X)^-1 X^T.
    sig_p = p * math.log(10.0) / 10.0 * gain_u_db
    u_f: float | None = None
    u_g: float | None = None
    if np.all(np.isfinite(sig_p)):
        amat = np.linalg.pinv(x)
        cov = (amat * sig_p**2) @ amat.T
        g_uv = np.array([b / (2.0 * a * a), -1.0 / (2.0 * a), 0.0])
        g_pv = np.array([b * b / (4.0 * a * a), -b / (2.0 * a), 1.0])
        f_v = math.sqrt(uv)
        u_f = float(np.sqrt(max(g_uv @ cov @ g_uv, 0.0))) / (2.0 * f_v)
        u_g = 10.0 / math.log(10.0) * float(np.sqrt(max(g_pv @ cov @ g_pv, 0.0))) / pv
    return Peak(math.sqrt(uv), -10.0 * math.log10(pv), u_f, u_g, True)


def bode_results(bode: BodePoints, common: Mapping[str, Any]) -> tuple[Result, ...]:
    """bandwidth_3db, bandwidth_90deg (4.4.23) and gain_peak, gain_peak_frequency (4.4.24)."""
    f, gdb, ph = bode.f_hz, bode.gain_db, bode.phase_deg
    span = f"{f[0]:g} to {f[-1]:g} Hz"
    base: dict[str, Any] = {
        **common,
        "f_range_hz": [float(f[0]), float(f[-1])],
        "points": int(f.size),
        "reference_band_hz": list(bode.reference_band_hz),
        "low_frequency_gain": bode.reference_gain,
        "low_frequency_phase_deg": bode.reference_phase_deg,
        "gain_reference": "gain in dB relative to the low-frequency gain (5.5.5 a)",
        "interpolation": "linear in log10(f) between the two points around the crossing",
        "uncertainty_kind": "standard uncertainty: noise of the bracketing points through "
        "the interpolation, and linear against quadratic/cubic interpolation (bandwidths); the "
        "points' noise through the parabola (gain peak and its frequency)",
    }
    c3 = first_crossing(f, gdb, bode.gain_u_db, GAIN_LEVEL_DB)
    c90 = first_crossing(f, ph, bode.phase_u_deg, PHASE_LEVEL_DEG)
    firsts = [(c.f_hz, name) for c, name in ((c3, "-3 dB"), (c90, "-90 deg")) if c.f_hz is not None]
    if firsts:
        base["frequency_band"] = f"{min(firsts)[1]} reached first (5.5.5 b)"
    out: list[Result] = []
    for key, c, y, what in (
        ("bandwidth_3db", c3, gdb, "gain"),
        ("bandwidth_90deg", c90, ph, "phase"),
    ):
        level = GAIN_LEVEL_DB if key == "bandwidth_3db" else PHASE_LEVEL_DEG
        unit = "dB" if key == "bandwidth_3db" else "deg"
        inputs = {**base, "level": f"{level:g} {unit}"}
        if c.f_hz is None:
            if c.reason == "not reached":
                reason = (
                    f"the sweep ({span}) ends with {what} {y[-1]:.2f} {unit}: {level:g} {unit} "
                    "not reached (5.5.4: measure up to about twice the gain peak frequency)"
                )
            else:
                reason = f"{what} is already {y[0]:.2f} {unit} at the lowest frequency {f[0]:g} Hz"
            out.append(_inconclusive(key, "4.4.23", "Hz", inputs, reason))
            continue
        assert c.bracket is not None
        i0, i1 = c.bracket
        gap = _missing_between(bode.inputs, float(f[i0]), float(f[i1]))
        if gap:
            reason = (
                f"the {level:g} {unit} crossing lies between the steps at {f[i0]:g} and "
                f"{f[i1]:g} Hz, where the planned step(s) at "
                + ", ".join(f"{g:g}" for g in gap)
                + f" Hz have fewer than {MIN_PERIODS} whole periods (5.5.4): not measured there"
            )
            out.append(_inconclusive(key, "4.4.23", "Hz", inputs, reason))
            continue
        inputs["uncertainty_noise_hz"] = c.u_noise_hz
        inputs["uncertainty_interpolation_hz"] = c.u_interpolation_hz
        inputs["bracket"] = [{"f_hz": float(f[i]), what: float(y[i])} for i in (i0, i1)]
        out.append(Result(key, "4.4.23", "5.5", c.f_hz, "Hz", uncertainty=c.u_hz, inputs=inputs))
    # Gain peak (5.5.5 c).
    i_pk = int(np.argmax(gdb))
    inputs = {
        **base,
        "peak": "largest gain; least-squares parabola of 1/|G|^2 over f^2 (exact for a "
        f"second-order response) on the contiguous points within {PEAK_WINDOW_DB:g} dB of it "
        "(at least it and its two neighbours)",
    }
    if i_pk == f.size - 1:
        reason = (
            f"the gain still rises at the end of the sweep ({span}, {gdb[-1]:.2f} dB): "
            "the peak may lie beyond it"
        )
        out.append(_inconclusive("gain_peak", "4.4.24", "dB", inputs, reason))
        out.append(_inconclusive("gain_peak_frequency", "4.4.24", "Hz", inputs, reason))
        return tuple(out)
    if i_pk == 0:
        inputs["local_maximum"] = False
        out.append(
            Result(
                "gain_peak", "4.4.24", "5.5", float(gdb[0]), "dB", uncertainty=0.0, inputs=inputs
            )
        )
        out.append(
            _inconclusive(
                "gain_peak_frequency",
                "4.4.24",
                "Hz",
                inputs,
                f"no local maximum of gain: it is largest at the lowest frequency {f[0]:g} Hz",
            )
        )
        return tuple(out)
    gap = _missing_between(bode.inputs, float(f[i_pk - 1]), float(f[i_pk + 1]))
    if gap:
        reason = (
            f"the gain peak lies between the steps at {f[i_pk - 1]:g} and {f[i_pk + 1]:g} Hz, "
            "where the planned step(s) at "
            + ", ".join(f"{g:g}" for g in gap)
            + f" Hz have fewer than {MIN_PERIODS} whole periods (5.5.4): not measured there"
        )
        out.append(_inconclusive("gain_peak", "4.4.24", "dB", inputs, reason))
        out.append(_inconclusive("gain_peak_frequency", "4.4.24", "Hz", inputs, reason))
        return tuple(out)
    win = peak_window(gdb, i_pk)
    pk = parabola_peak(f[win], gdb[win], bode.gain_u_db[win], i_pk - int(win.start))
    inputs["peak_points"] = int(win.stop - win.start)
    inputs["peak_fitted"] = pk.fitted
    yv = pk.gain_db
    # The fit averages the points' independent noise, but not the parts they share (the
    # low-frequency reference, a chirp's systematic error): the peak gain is not known better
    # than the peak point itself. The same serves the significance against 0 dB.
    u_pk = float(bode.gain_u_db[i_pk])
    candidates = [v for v in (pk.u_gain_db, _finite(u_pk)) if v is not None]
    u_gain = max(candidates) if candidates else None
    inputs["local_maximum"] = True
    inputs["peak_point"] = {"f_hz": float(f[i_pk]), "gain_db": float(gdb[i_pk])}
    significant = not (np.isfinite(u_pk) and yv - 0.0 <= 2.0 * u_pk)
    out.append(Result("gain_peak", "4.4.24", "5.5", yv, "dB", uncertainty=u_gain, inputs=inputs))
    if significant:
        out.append(
            Result(
                "gain_peak_frequency",
                "4.4.24",
                "5.5",
                pk.f_hz,
                "Hz",
                uncertainty=pk.u_f_hz,
                inputs=inputs,
            )
        )
    else:
        out.append(
            _inconclusive(
                "gain_peak_frequency",
                "4.4.24",
                "Hz",
                inputs,
                f"the largest gain ({yv:.3f} dB) is within 2 standard uncertainties "
                f"({u_pk:.3f} dB) of the low-frequency gain: no significant gain peak",
            )
        )
    return tuple(out)


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) else None


def _inconclusive(
    key: str, item: str, unit: Unit, inputs: Mapping[str, Any], reason: str
) -> Result:
    return Result(key, item, "5.5", None, unit, inputs=inputs, status="inconclusive", reason=reason)


_KEYS: tuple[tuple[str, str, Unit], ...] = (
    ("bandwidth_3db", "4.4.23", "Hz"),
    ("bandwidth_90deg", "4.4.23", "Hz"),
    ("gain_peak", "4.4.24", "dB"),
    ("gain_peak_frequency", "4.4.24", "Hz"),
)


def analyze_frequency_response(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    ref_dps: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> FrequencyResponseAnalysis:
    """Frequency band and gain peak (IEC 62047-20 5.5.5, (30); items 4.4.23, 4.4.24).

    Parameters
    ----------
    t_s : sample times in s, strictly increasing (else ``conditions.sample_rate_hz``).
    out : gyro output in ``device.output_unit``; converted to deg/s with the device's scale
        factor (required for V or LSB output, never guessed; its sign sets the phase).
    ref_dps : rate of the reference angular-rate detector in deg/s, same samples.
    conditions : ``excitation`` ("stepped_sine", the default, or "chirp");
        ``frequencies_hz`` the step frequencies (stepped sine; optional, steps are found
        from the reference otherwise) or the band whose min and max bound a chirp;
        ``settle_time_s`` dropped at the start of each frequency step (none by default:
        then the gyro's transient after a frequency change, time constant 1/(zeta wn) for
        a second-order response, is inside the fit; state it).
    device : output unit and scale factor.

    Returns
    -------
    FrequencyResponseAnalysis with ``bandwidth_3db`` and ``bandwidth_90deg`` (4.4.23, Hz),
    ``gain_peak`` (4.4.24, dB) and ``gain_peak_frequency`` (4.4.24, Hz), each inconclusive
    with a reason when the sweep does not reach the crossing (or the peak), and the series
    ``bode`` (f_hz, gain_db, phase_deg, their uncertainties; coherence for a chirp).

    Raises
    ------
    ValueError naming a bad column (length, non-finite, time not increasing), a missing
    scale factor, or non-uniform sampling for a chirp.
    """
    ref = as_column("ref_dps", ref_dps)
    y = as_column("out", out, ref.size)
    t = time_axis(ref.size, t_s, conditions)
    if t is None:
        raise ValueError("t_s is required (or conditions.sample_rate_hz) for a frequency response")
    a, a_src = conversion_scale_factor(device, None, None)
    y_dps = y / a
    excitation: Excitation = conditions.excitation or "stepped_sine"
    common: dict[str, Any] = {
        "excitation": excitation,
        "scale_factor": a,
        "scale_factor_source": a_src,
        "settle_time_s": float(conditions.settle_time_s or 0.0),
    }
    bode: BodePoints | str
    if excitation == "chirp":
        band = None
        if conditions.frequencies_hz:
            band = (min(conditions.frequencies_hz), max(conditions.frequencies_hz))
        bode = chirp_bode(t, y_dps, ref, band_hz=band)
    else:
        bode = stepped_sine_bode(
            t,
            y_dps,
            ref,
            frequencies_hz=conditions.frequencies_hz,
            settle_time_s=conditions.settle_time_s or 0.0,
        )
    if isinstance(bode, str):
        return FrequencyResponseAnalysis(
            tuple(_inconclusive(k, item, unit, common, bode) for k, item, unit in _KEYS)
        )
    common["method"] = dict(bode.inputs)
    if "warning" in bode.inputs:
        common["warning"] = bode.inputs["warning"]
    steps = bode.inputs.get("steps")
    if steps and device.measurement_range_dps is not None:
        frac = [s["ref_amplitude_dps"] / device.measurement_range_dps for s in steps]
        common["ref_amplitude_fraction_of_range"] = [min(frac), max(frac)]
        common["amplitude_as_5_5_4"] = bool(min(frac) >= 0.1 - 1e-9 and max(frac) <= 0.5 + 1e-9)
    columns: dict[str, np.ndarray] = {
        "f_hz": bode.f_hz,
        "gain_db": bode.gain_db,
        "phase_deg": bode.phase_deg,
        "gain_u_db": bode.gain_u_db,
        "phase_u_deg": bode.phase_u_deg,
    }
    units = {
        "f_hz": "Hz",
        "gain_db": "dB",
        "phase_deg": "deg",
        "gain_u_db": "dB",
        "phase_u_deg": "deg",
    }
    if bode.coherence is not None:
        columns["coherence"] = bode.coherence
        units["coherence"] = "1"
    series = Series(
        name="bode",
        columns=columns,
        units=units,
        meta={
            "excitation": excitation,
            "gain_reference": "low-frequency gain = 0 dB",
            "low_frequency_gain": bode.reference_gain,
        },
    )
    return FrequencyResponseAnalysis(bode_results(bode, common), {"bode": series})
