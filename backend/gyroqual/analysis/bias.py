"""Bias family of IEC 62047-20 clause 5.3 (procedures 5.3.4.1 to 5.3.4.5).

One entry point per run kind, each returning a :class:`BiasAnalysis` (results and plot
series):

- :func:`analyze_static_bias` (5.3.4.1): ``nominal_bias`` (4.4.10, 5.3.3.1 (24)) and
  ``initial_bias_variation`` (4.4.11, 5.3.3.2 (25)).
- :func:`analyze_power_cycles` (5.3.4.2): ``bias_repeatability_min`` / ``_max`` (4.4.14,
  5.3.3.4).
- :func:`analyze_power_on` (5.3.4.3): ``bias_drift_power_on`` (4.4.17, 5.3.3.5 (27)) and
  ``startup_time`` (4.4.22, 5.3.3.9).
- :func:`analyze_thermal` (5.3.4.4): ``bias_temp_sensitivity_min`` / ``_max`` and
  ``bias_temp_coefficient`` (4.4.12, 5.3.3.6), ``bias_hysteresis`` (4.4.15, 5.3.3.7).
- :func:`analyze_supply_steps` (5.3.4.4 f): ``bias_ratiometric_error`` (4.4.13, 5.3.3.3 (26)).
- :func:`analyze_tilt` (5.3.4.5): ``g_sensitivity_parallel`` or ``g_sensitivity_orthogonal``
  (4.4.16, 5.3.3.8, (28)); :func:`combine_g_sensitivity` gives ``g_sensitivity`` from both.

Conventions shared by every function here:

- The output is converted to deg/s with the scale factor of
  :func:`~gyroqual.analysis.scale_factor.conversion_scale_factor` (``device.scale_factor``,
  output unit per deg/s; unity for a deg/s output without one) wherever a result is in
  deg/s; for V or LSB output without it a ``ValueError`` names ``scale_factor`` (it is
  never guessed). The scale factor and its source are in ``inputs``. The one exception is ``nominal_bias``, whose
  Table 4 unit is V or LSB: it is reported in the output unit (its deg/s value in
  ``inputs``), and a scale factor is needed only to subtract the Earth rate.
- A field of :class:`Conditions` that a run kind cannot do without raises ``ValueError``
  naming it; a field that only one result needs makes that result inconclusive, with the
  field named in the reason.
- Time windows are measured from the power-on instant: the first sample of the record
  (``static``, ``thermal``, ``supply_steps``, ``tilt``) or the first ``power == 1`` sample of
  each cycle (``power_cycles``, ``power_on``).
- A mean over a window of length T carries the standard uncertainty ``sigma_A(T)``, the
  Allan deviation at the averaging time: for white noise it is ``std/sqrt(n)``, for flicker
  the plateau and for rate random walk ``K sqrt(T/3)``, the spread of a T-mean about the
  noise-free value (IEEE 952 C). ``sigma_A(T)`` itself has no degrees of freedom in one
  window, so it comes from a non-negative fit ``a/tau + b + c tau`` to the window's octave
  overlapping Allan variances (tau up to T/4), evaluated at T. Below 32 samples the white
  ``std / sqrt(n)`` is used. The method is named in ``inputs["uncertainty_method"]``.
- A difference of two windows far apart in time (thermal plateaus an hour apart) also
  carries the bias wander between them. Model (documented in ``inputs["wander_model"]``):
  ``u_w^2 = 3 c D + b log2(D / T)`` for centre-to-centre gap ``D``, with ``b``, ``c`` pooled
  over the plateaus of the run (rate random walk grows as ``K^2 D``, flicker as the log of
  the gap); it is added in quadrature to the two windows' uncertainties.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from gyroqual.analysis._earth_rate import OMEGA_E_DPS, EarthRate, earth_rate_component
from gyroqual.analysis._fit import fit_line
from gyroqual.analysis._segments import Plateau, find_plateaus
from gyroqual.analysis._window_mean import (
    ALLAN_METHOD,
    MIN_SAMPLES_ALLAN,
    _fit_curve,
    _mean_u,
    _mean_u_fit,
    _octave_avar,
)
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series, Unit
from gyroqual.analysis.scale_factor import conversion_scale_factor

#: Plot series are decimated to at most this many points.
MAX_SERIES_POINTS = 2000


@dataclass(frozen=True)
class BiasAnalysis:
    """What one run-kind entry point of the bias family returns: results and plot series."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)

    def result(self, key: str) -> Result:
        """The result with ``key``; KeyError if absent."""
        for r in self.results:
            if r.key == key:
                return r
        raise KeyError(key)


# --------------------------------------------------------------------------------------
# input checks and shared helpers
# --------------------------------------------------------------------------------------


def _record(t_s: np.ndarray, out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t_s, dtype=float)
    y = np.asarray(out, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t_s must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if y.shape != t.shape:
        raise ValueError(f"out must have the shape of t_s {t.shape}, got {y.shape}")
    for name, arr in (("t_s", t), ("out", y)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise ValueError(f"{name} must be finite; row {int(bad[0])} is {arr[bad[0]]}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        raise ValueError(
            f"t_s must be strictly increasing; row {int(np.flatnonzero(steps <= 0)[0]) + 1}"
        )
    return t, y


def _channel(name: str, values: np.ndarray, n: int) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have the length of t_s ({n}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name} must be finite; row {int(bad[0])} is {arr[bad[0]]}")
    return arr


def _power(power: np.ndarray, n: int) -> np.ndarray:
    p = _channel("power", power, n)
    bad = np.flatnonzero((p != 0) & (p != 1))
    if bad.size:
        raise ValueError(f"power must be 0 or 1; row {int(bad[0])} is {p[bad[0]]}")
    return p.astype(bool)


def _required(conditions: Conditions, name: str, kind: str) -> float:
    value = getattr(conditions, name)
    if value is None:
        raise ValueError(f"conditions.{name} is required for a {kind} run")
    return float(value)


def _conversion(device: Device, *, required: bool) -> tuple[float | None, dict[str, Any]]:
    """Divisor from output units to deg/s (None: stay in output units) and its inputs.

    The scale factor is the one :func:`scale_factor.conversion_scale_factor` gives (the
    device's, or unity for a deg/s output without one); it is never guessed.
    """
    try:
        a, source = conversion_scale_factor(device, None, None)
    except ValueError:
        if required:
            raise
        return None, {"output_unit": device.output_unit, "conversion": "none: no scale_factor"}
    unit = "deg/s" if device.output_unit == "dps" else device.output_unit
    return a, {
        "output_unit": device.output_unit,
        "conversion": f"out / scale_factor ({unit}/(deg/s))",
        "scale_factor": a,
        "scale_factor_source": source,
    }


def _earth(conditions: Conditions) -> EarthRate | None:
    if conditions.latitude_deg is None or conditions.input_axis is None:
        return None
    return earth_rate_component(
        latitude_deg=conditions.latitude_deg,
        input_axis=conditions.input_axis,
        azimuth_deg=conditions.azimuth_deg,
    )


def _dt(t: np.ndarray) -> float:
    return float(np.median(np.diff(t)))


def _window(
    t: np.ndarray, t0: float, skip_s: float, length_s: float | None, stop: int
) -> tuple[int, int, float]:
    """Samples ``[lo, hi)`` from ``t0 + skip_s`` for ``length_s`` (or up to ``stop``).

    Returns the bounds and the time the window covers (last - first + one sample interval).
    """
    lo = int(np.searchsorted(t, t0 + skip_s - 1e-9 * max(1.0, abs(t0)), side="left"))
    hi = stop
    if length_s is not None:
        hi = min(stop, int(np.searchsorted(t, t0 + skip_s + length_s, side="left")))
    if hi - lo < 1:
        return lo, lo, 0.0
    covered = float(t[hi - 1] - t[lo]) + _dt(t)
    return lo, hi, covered


def _short(covered: float, length_s: float | None, dt: float) -> bool:
    return length_s is not None and covered + 0.5 * dt < length_s


def _decimate(n: int) -> np.ndarray:
    step = max(1, math.ceil(n / MAX_SERIES_POINTS))
    return np.arange(0, n, step)


def _inconclusive(
    key: str,
    item: str,
    clause: str,
    unit: Unit,
    reason: str,
    inputs: Mapping[str, Any],
    value: float | None = None,
) -> Result:
    return Result(
        key=key,
        item=item,
        clause=clause,
        value=value,
        unit=unit,
        inputs=dict(inputs),
        status="inconclusive",
        reason=reason,
    )


def _level_plateaus(
    channel: np.ndarray,
    *,
    levels: np.ndarray,
    tolerance: float,
    t: np.ndarray,
    settle_time_s: float,
    min_duration_s: float,
    max_duration_s: float | None = None,
) -> list[tuple[Plateau, int]]:
    """Plateaus where ``channel`` stays within ``tolerance`` of one of the sorted ``levels``.

    Each sample is labelled with the index of its nearest level when within ``tolerance``,
    otherwise with a half-integer (between two levels: a ramp). :func:`find_plateaus` then
    splits the label sequence; plateaus on a half-integer label, or lasting less than
    ``min_duration_s``, are dropped, and neighbours on the same level are merged (a ramp that
    touched the band edge). Each plateau is then trimmed to its core (:func:`_trim_to_core`)
    and, when ``max_duration_s`` is given (the stated hold time), cut to that long from its
    first core sample, so that the start of the next ramp stays out. Returns
    ``(plateau, level index)`` in time order.
    """
    idx = np.clip(np.searchsorted(levels, channel), 1, levels.size - 1) if levels.size > 1 else None
    if idx is None:
        nearest = np.zeros(channel.size, dtype=int)
    else:
        left = levels[idx - 1]
        right = levels[idx]
        nearest = np.where(np.abs(channel - left) <= np.abs(channel - right), idx - 1, idx)
    near = np.abs(channel - levels[nearest]) <= tolerance
    between = np.searchsorted(levels, channel) - 0.5
    label = np.where(near, nearest.astype(float), between)
    raw = find_plateaus(label, tolerance=0.25, min_samples=1)
    kept: list[tuple[int, int, int]] = []
    for p in raw:
        if p.level != round(p.level):
            continue
        if float(t[p.stop - 1] - t[p.start]) + _dt(t) < min_duration_s:
            continue
        k = round(p.level)
        if kept and kept[-1][2] == k:
            kept[-1] = (kept[-1][0], p.stop, k)
        else:
            kept.append((p.start, p.stop, k))
    plateaus: list[tuple[Plateau, int]] = []
    for start, stop, k in kept:
        start, stop = _trim_to_core(channel, start, stop, tolerance)
        if max_duration_s is not None:
            stop = min(stop, int(np.searchsorted(t, t[start] + max_duration_s, side="left")))
        settled = int(np.searchsorted(t, t[start] + settle_time_s, side="left"))
        if stop - settled >= 1:
            plateaus.append((Plateau(start, stop, settled, float(levels[k])), k))
    return plateaus


def _trim_to_core(channel: np.ndarray, start: int, stop: int, tolerance: float) -> tuple[int, int]:
    """Trim a plateau to the samples where the channel really holds still.

    A slow ramp (a chamber at a few degC/min) spends a while inside ``tolerance`` of a level
    while arriving and leaving; those samples would enter the steady part at its end (the
    settling time only trims the start) with the bias of the next leg. The core band is
    ``max(tolerance / 4, 4 * 1.4826 * MAD)`` of the channel around its median over the
    plateau (MAD: the median absolute deviation, 1.4826 MAD = the standard deviation of
    Gaussian noise), at most ``tolerance``; the plateau runs from its first to its last
    sample inside the band.
    """
    seg = channel[start:stop]
    med = float(np.median(seg))
    mad = float(np.median(np.abs(seg - med)))
    band = min(tolerance, max(tolerance / 4.0, 4.0 * 1.4826 * mad))
    inside = np.flatnonzero(np.abs(seg - med) <= band)
    if inside.size == 0:
        return start, stop
    return start + int(inside[0]), start + int(inside[-1]) + 1


def _step_plateaus(
    channel: np.ndarray, *, tolerance: float, t: np.ndarray, settle_time_s: float
) -> list[tuple[Plateau, int]]:
    """Plateaus of a channel that steps instantly (no stated levels): neighbour differences.

    Plateaus of one sample, or shorter than a tenth of the longest one, are dropped
    (transitions; a channel that never holds still has no plateau); neighbours
    on the same level (within ``tolerance``) are merged. The level index is the rank of the
    plateau's level among the distinct levels found.
    """
    raw = find_plateaus(channel, tolerance=tolerance, min_samples=1)
    durations = np.array([t[p.stop - 1] - t[p.start] for p in raw])
    longest = float(durations.max()) if durations.size else 0.0
    kept: list[tuple[int, int, float]] = []
    for p, d in zip(raw, durations, strict=True):
        if d < 0.1 * longest or p.stop - p.start < 2:
            continue
        if kept and abs(kept[-1][2] - p.level) <= tolerance:
            kept[-1] = (kept[-1][0], p.stop, kept[-1][2])
        else:
            kept.append((p.start, p.stop, p.level))
    distinct: list[float] = []
    for _, _, level in sorted(kept, key=lambda k: k[2]):
        if not distinct or level - distinct[-1] > tolerance:
            distinct.append(level)
    out: list[tuple[Plateau, int]] = []
    for start, stop, level in kept:
        settled = int(np.searchsorted(t, t[start] + settle_time_s, side="left"))
        if stop - settled >= 1:
            k = int(np.argmin([abs(level - d) for d in distinct]))
            out.append((Plateau(start, stop, settled, float(np.median(channel[start:stop]))), k))
    return out


@dataclass(frozen=True)
class _PlateauBias:
    index: int  # level index
    level: float  # nominal (or found) level of the control channel
    measured: float  # mean of the control channel over the steady part
    bias: float  # mean output over the steady part (deg/s or output unit)
    u: float | None
    t_start_s: float
    n: int
    fit: tuple[float, float, float] | None = None  # (a, b, c) of _noise_fit, per sample
    t_steady_s: float = 0.0  # start of the steady part


def _plateau_biases(
    plateaus: list[tuple[Plateau, int]], channel: np.ndarray, y: np.ndarray, t: np.ndarray
) -> list[_PlateauBias]:
    rows = []
    for p, k in plateaus:
        mean, u, _, fit = _mean_u_fit(y[p.steady])
        rows.append(
            _PlateauBias(
                index=k,
                level=p.level,
                measured=float(np.mean(channel[p.steady])),
                bias=mean,
                u=u,
                t_start_s=float(t[p.start]),
                n=p.n_steady,
                fit=fit,
                t_steady_s=float(t[p.settled_start]),
            )
        )
    return rows


def _settle(conditions: Conditions) -> tuple[float, dict[str, Any]]:
    if conditions.settle_time_s is None:
        return 0.0, {"settle_time_s": 0.0, "settle_note": "settle_time_s not stated: none dropped"}
    return float(conditions.settle_time_s), {"settle_time_s": float(conditions.settle_time_s)}


WANDER_MODEL = (
    "bias wander between two plateau means T long with centres D apart: "
    "u_w^2 = K^2 D + b log2(D/T) (rate random walk K^2 = 3c/dt; flicker b = Allan plateau^2 "
    "growing with the log of the gap), b and c from one fit to the plateaus' pooled octave "
    "Allan variances; added in quadrature to the plateaus' u"
)


def _pool_plateaus(
    rows: list[_PlateauBias], plateaus: list[tuple[Plateau, int]], y: np.ndarray
) -> list[_PlateauBias]:
    """Rows whose uncertainties come from one fit to the plateaus' pooled Allan curves.

    The octave Allan variances of every plateau (up to the shortest one's octaves) are
    averaged, their EDFs summed, and fitted once (:func:`_fit_curve`); each plateau's
    ``u^2 = a/n + b + c n`` and its ``fit`` then use that pooled (a, b, c), which a single
    short plateau resolves poorly (flicker and rate random walk trade off).
    """
    curves = [_octave_avar(y[p.steady]) for p, _ in plateaus]
    if not curves:
        return rows
    k = min(c[0].size for c in curves)
    if k < 3:
        return rows
    ms = curves[0][0][:k]
    av = np.mean([c[1][:k] for c in curves], axis=0)
    edf = np.sum([c[2][:k] for c in curves], axis=0)
    fit = _fit_curve(ms, av, edf, min(r.n for r in rows))
    if fit is None:
        return rows
    a, b, c = fit
    out = []
    for r in rows:
        var = a / r.n + b + c * r.n
        out.append(replace(r, u=math.sqrt(var) if var > 0 else r.u, fit=fit))
    return out


def _wander_pair(b: float, c: float, ri: _PlateauBias, rj: _PlateauBias, dt: float) -> float:
    """:data:`WANDER_MODEL` variance of the difference of two plateau means (0 for one)."""
    d = abs((ri.t_steady_s + 0.5 * ri.n * dt) - (rj.t_steady_s + 0.5 * rj.n * dt))
    length = 0.5 * (ri.n + rj.n) * dt
    if d <= 0 or length <= 0:
        return 0.0
    return 3.0 * c / dt * d + b * max(math.log2(d / length), 0.0)


def _wander_fit(rows: list[_PlateauBias]) -> tuple[float, float] | None:
    fits = [r.fit for r in rows if r.fit is not None]
    if not fits:
        return None
    return float(np.mean([f[1] for f in fits])), float(np.mean([f[2] for f in fits]))


def _wander_var(rows: list[_PlateauBias], groups: tuple[list[int], list[int]], dt: float) -> float:
    """Mean wander variance (:data:`WANDER_MODEL`) between plateaus of two groups."""
    fit = _wander_fit(rows)
    if fit is None:
        return 0.0
    out = [_wander_pair(*fit, rows[i], rows[j], dt) for i in groups[0] for j in groups[1]]
    return float(np.mean(out)) if out else 0.0


def _wander_var_of_contrast(rows: list[_PlateauBias], weights: np.ndarray, dt: float) -> float:
    """Wander variance of ``sum_i w_i bias_i`` for weights summing to 0 (a slope, a
    difference): ``-1/2 sum_ij w_i w_j s_ij`` with ``s_ij`` the pairwise variance of
    :data:`WANDER_MODEL` (the variogram identity of an intrinsically stationary wander)."""
    fit = _wander_fit(rows)
    if fit is None:
        return 0.0
    total = 0.0
    for i, ri in enumerate(rows):
        for j in range(i + 1, len(rows)):
            total -= weights[i] * weights[j] * _wander_pair(*fit, ri, rows[j], dt)
    return max(total, 0.0)


def _quad(*us: float | None) -> float | None:
    if any(u is None for u in us):
        return None
    return float(math.sqrt(sum(float(u) ** 2 for u in us if u is not None)))


# --------------------------------------------------------------------------------------
# 5.3.4.1 static: nominal bias (24) and initial bias variation (25)
# --------------------------------------------------------------------------------------


def analyze_static_bias(
    *, t_s: np.ndarray, out: np.ndarray, conditions: Conditions, device: Device
) -> BiasAnalysis:
    """Nominal bias and initial bias variation of a static record (IEC 62047-20 5.3.4.1).

    ``nominal_bias`` (4.4.10, 5.3.3.1 (24)) is the mean output over ``data_length_s`` after
    ``warmup_time_s`` (counted from the first sample, taken as the power-on instant) minus
    the Earth-rate component along the input axis (physical formula, guide erratum to (24),
    see :mod:`gyroqual.analysis._earth_rate`). It is reported in the **output unit** (V, LSB,
    or deg/s for a deg/s output), the Table 4 unit of 4.4.10, so that it compares with the
    datasheet's typical value; the Earth rate is subtracted in output units (``E * a`` with
    ``a = device.scale_factor``). The same bias in deg/s, (24) as printed, is in
    ``inputs["nominal_bias_dps"]`` when a scale factor is known. For a V or LSB output
    without a scale factor the Earth rate cannot be expressed in output units and is not
    subtracted (at most 4.178e-3 deg/s); ``inputs`` say so.

    Without ``latitude_deg`` and ``input_axis`` nothing is subtracted (status stays ok: for
    category 1 and 2 parts the Earth rate is far below the bias spread) and the possible
    Earth-rate component is added to the uncertainty as a rectangular distribution of
    half-width OMEGA (u = OMEGA / sqrt(3), times ``a`` in output units); ``inputs`` say so.
    Without ``warmup_time_s`` nothing is dropped; without ``data_length_s`` the whole record
    after warm-up is averaged; a record shorter than warm-up plus data length gives an
    inconclusive result (with the value over what there is).

    ``initial_bias_variation`` (4.4.11, 5.3.3.2 (25)) is ``Out - Out,typ`` in deg/s, with
    ``Out`` the nominal bias above in deg/s and ``Out,typ = device.nominal_bias`` (output
    units) divided by the scale factor; inconclusive without ``nominal_bias`` or, for V/LSB
    output, without ``scale_factor`` (never guessed).

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit`` at zero (or Earth) input rate.
    conditions : ``warmup_time_s``, ``data_length_s``, ``latitude_deg``, ``input_axis``,
        ``azimuth_deg`` (horizontal axis) are read.
    device : ``output_unit``, ``scale_factor``, ``nominal_bias``.

    Returns
    -------
    BiasAnalysis with ``nominal_bias`` and ``initial_bias_variation``; no series.

    Raises
    ------
    ValueError naming ``t_s``, ``out`` or ``azimuth_deg`` (horizontal axis without it).
    """
    t, y = _record(t_s, out)
    divisor, conv = _conversion(device, required=False)
    earth = _earth(conditions)
    dt = _dt(t)
    warmup = float(conditions.warmup_time_s or 0.0)
    length = conditions.data_length_s
    lo, hi, covered = _window(t, float(t[0]), warmup, length, t.size)
    inputs: dict[str, Any] = {
        **conv,
        "warmup_time_s": warmup,
        "data_length_s": length,
        "window_s": [float(t[lo] - t[0]) if hi > lo else None, covered],
        "n_samples": hi - lo,
        "formula": "(24) Nbias = Out,ave - Earthrotation",
        "warmup_from": "first sample (taken as the power-on instant)",
    }
    if conditions.warmup_time_s is None:
        inputs["warmup_note"] = "warmup_time_s not stated: nothing dropped"
    if length is None:
        inputs["data_length_note"] = "data_length_s not stated: whole record after warm-up"
    unit: Unit = "deg/s" if device.output_unit == "dps" else device.output_unit
    if hi - lo < 2:
        reason = (
            f"fewer than 2 samples after the warm-up time ({warmup} s from the first sample; "
            f"the record lasts {float(t[-1] - t[0]) + dt:.6g} s)"
        )
        inputs["earth_rate_formula"] = "none: no data"
        nb = _inconclusive("nominal_bias", "4.4.10", "5.3.3.1", unit, reason, inputs)
        ibv = _inconclusive("initial_bias_variation", "4.4.11", "5.3.3.2", "deg/s", reason, inputs)
        return BiasAnalysis(results=(nb, ibv))
    mean, u, method = _mean_u(y[lo:hi], lead=lo)
    inputs["uncertainty_method"] = method
    inputs["out_ave"] = mean
    # Earth rate in output units (divisor = a, output unit per deg/s; 1 for deg/s output).
    if divisor is None:
        value = mean
        inputs["earth_rate_subtracted"] = False
        inputs["earth_rate_formula"] = "none: not subtracted"
        inputs["earth_rate_note"] = (
            f"output in {device.output_unit} without scale_factor: the Earth rate (at most "
            "4.178e-3 deg/s) cannot be expressed in output units and is not subtracted"
        )
    elif earth is None:
        value = mean
        u = _quad(u, abs(divisor) * OMEGA_E_DPS / math.sqrt(3.0))
        inputs["earth_rate_subtracted"] = False
        inputs["earth_rate_formula"] = "none: latitude_deg / input_axis not stated"
        inputs["earth_rate_note"] = (
            "latitude_deg / input_axis not stated: Earth rate not subtracted; its possible "
            "component (|OMEGA| <= 4.178e-3 deg/s) is in the uncertainty as a rectangular "
            "distribution, u = OMEGA/sqrt(3)"
        )
    else:
        value = mean - earth.value_dps * divisor
        inputs["earth_rate_subtracted"] = True
        inputs["earth_rate_output_unit"] = earth.value_dps * divisor
        inputs.update(earth.as_inputs())
    value_dps = None if divisor is None else value / divisor
    u_dps = None if (divisor is None or u is None) else u / abs(divisor)
    inputs["nominal_bias_dps"] = value_dps
    short = _short(covered, length, dt)
    short_reason = (
        f"record covers {covered:.6g} s after warm-up, data_length_s is {length} s"
        if short
        else None
    )
    if short_reason is not None:
        nb = _inconclusive("nominal_bias", "4.4.10", "5.3.3.1", unit, short_reason, inputs, value)
    else:
        nb = Result("nominal_bias", "4.4.10", "5.3.3.1", value, unit, u, inputs)
    results = [nb]
    # (25) initial bias variation, deg/s
    v_inputs = {**inputs, "formula": "(25) Out - Out,typ"}
    key, item, clause = "initial_bias_variation", "4.4.11", "5.3.3.2"
    if device.nominal_bias is None:
        reason = "device.nominal_bias (Out,typ, 4.4.10) is not given"
        results.append(_inconclusive(key, item, clause, "deg/s", reason, v_inputs))
    elif divisor is None or value_dps is None:
        reason = f"scale_factor is needed to express the {device.output_unit} bias in deg/s"
        results.append(_inconclusive(key, item, clause, "deg/s", reason, v_inputs))
    else:
        typ = float(device.nominal_bias) / divisor
        v_inputs["out_typ_dps"] = typ
        v_inputs["nominal_bias_output_unit"] = float(device.nominal_bias)
        diff = value_dps - typ
        if short_reason is not None:
            results.append(_inconclusive(key, item, clause, "deg/s", short_reason, v_inputs, diff))
        else:
            results.append(Result(key, item, clause, diff, "deg/s", u_dps, v_inputs))
    return BiasAnalysis(results=tuple(results))


# --------------------------------------------------------------------------------------
# 5.3.4.2 power cycles: bias repeatability (5.3.3.4)
# --------------------------------------------------------------------------------------


COMMON_MODE_METHOD = (
    "Allan fit on each cycle's window minus the sample-wise mean of all windows, times "
    "sqrt(k/(k-1)): the warm-up drift common to every cycle cancels in the deviations and "
    "is kept out of the noise estimate"
)


def _common_mode_free(
    windows: list[np.ndarray], us: list[float | None], methods: set[str]
) -> tuple[list[float | None], bool]:
    """Per-cycle uncertainties from the windows with their common (drift) profile removed.

    Only when there are >= 2 windows of equal length; otherwise ``us`` unchanged.
    """
    k = len(windows)
    if k < 2 or len({w.size for w in windows}) != 1 or windows[0].size < MIN_SAMPLES_ALLAN:
        return us, False
    stack = np.vstack(windows)
    resid = (stack - stack.mean(axis=0)) * math.sqrt(k / (k - 1))
    out: list[float | None] = []
    for r, u in zip(resid, us, strict=True):
        _, u_r, method = _mean_u(r)
        out.append(u_r if method == ALLAN_METHOD else u)
    methods.add(COMMON_MODE_METHOD)
    return out, True


def _on_periods(on: np.ndarray) -> list[tuple[int, int]]:
    edges = np.diff(np.concatenate(([0], on.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def analyze_power_cycles(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    power: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """Bias repeatability over power cycles (IEC 62047-20 5.3.4.2, 5.3.3.4).

    A cycle is a run of ``power == 1`` samples; its start is the power-on instant. Each
    cycle's bias is the mean output (deg/s) over ``data_length_s`` after ``warmup_time_s``
    (or the rest of the cycle when ``data_length_s`` is not stated); samples with power off
    are never used. ``bias_repeatability_min`` and ``_max`` (4.4.14) are the smallest and
    largest deviation of the per-cycle biases from their mean (deg/s; the min is <= 0).
    The Earth rate is common to all cycles and cancels in the deviations, so it is not
    subtracted. The uncertainty of a deviation ``d_i = b_i - mean(b)`` is
    ``sqrt(u_i^2 (1 - 2/k) + sum_j u_j^2 / k^2)`` from the per-cycle Allan-based (module docstring)
    uncertainties.

    Inconclusive when fewer than 2 cycles have data after warm-up, when fewer cycles than
    ``conditions.repeats`` were found, or when a cycle is shorter than warm-up plus data
    length (the cycles found are listed in ``inputs`` and in the ``power_cycles`` series).

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit``.
    power : DUT power, 0 (off) or 1 (on), per sample.
    conditions : ``warmup_time_s``, ``data_length_s``, ``repeats`` are read.
    device : ``output_unit`` and ``scale_factor`` (required for V or LSB output).

    Returns
    -------
    BiasAnalysis with ``bias_repeatability_min``, ``bias_repeatability_max`` and the series
    ``power_cycles`` (cycle, t_on_s, bias_dps, deviation_dps, u_dps).

    Raises
    ------
    ValueError naming ``t_s``, ``out``, ``power`` (not 0/1, or never 1) or ``scale_factor``.
    """
    t, y = _record(t_s, out)
    on = _power(power, t.size)
    divisor, conv = _conversion(device, required=True)
    assert divisor is not None
    periods = _on_periods(on)
    if not periods:
        raise ValueError("power: no sample has power == 1, no cycle to analyse")
    dt = _dt(t)
    warmup = float(conditions.warmup_time_s or 0.0)
    length = conditions.data_length_s
    cycles: list[dict[str, Any]] = []
    biases: list[float] = []
    us: list[float | None] = []
    t_on: list[float] = []
    problems: list[str] = []
    methods: set[str] = set()
    windows: list[np.ndarray] = []
    for i, (a, b) in enumerate(periods, start=1):
        lo, hi, covered = _window(t, float(t[a]), warmup, length, b)
        if hi - lo < 2:
            problems.append(f"cycle {i} (on at {t[a]:.6g} s) has no data after warm-up")
            continue
        mean, u, method = _mean_u(y[lo:hi] / divisor)
        methods.add(method)
        if _short(covered, length, dt):
            problems.append(
                f"cycle {i} (on at {t[a]:.6g} s) covers {covered:.6g} s after warm-up, "
                f"data_length_s is {length} s"
            )
        cycles.append(
            {"cycle": i, "t_on_s": float(t[a]), "n_samples": hi - lo, "covered_s": covered}
        )
        biases.append(mean)
        us.append(u)
        t_on.append(float(t[a]))
        windows.append(y[lo:hi] / divisor)
    k = len(biases)
    us, common = _common_mode_free(windows, us, methods)
    inputs: dict[str, Any] = {
        **conv,
        "warmup_time_s": warmup,
        "data_length_s": length,
        "cycles_found": len(periods),
        "first_cycle_on_from": (
            "first sample (power already on when the record starts)" if on[0] else "power edge"
        ),
        "cycles_used": k,
        "cycles": cycles,
        "uncertainty_method": "; ".join(sorted(methods)) or None,
        "uncertainty_common_mode_removed": common,
        "earth_rate_formula": "none: common to all cycles, cancels in the deviations",
        "earth_rate_note": "common to all cycles, cancels in the deviations: not subtracted",
        "formula": "5.3.3.4: min and max of b_i - mean(b) over the cycles",
    }
    if conditions.repeats is not None:
        inputs["repeats"] = conditions.repeats
        if len(periods) < conditions.repeats:
            problems.append(f"{len(periods)} cycles found, repeats is {conditions.repeats}")
    if k < 2:
        problems.append(f"{k} cycle(s) with data after warm-up; repeatability needs 2")
    series: dict[str, Series] = {}
    if k == 0:
        reason = "; ".join(problems)
        return BiasAnalysis(
            results=(
                _inconclusive(
                    "bias_repeatability_min", "4.4.14", "5.3.3.4", "deg/s", reason, inputs
                ),
                _inconclusive(
                    "bias_repeatability_max", "4.4.14", "5.3.3.4", "deg/s", reason, inputs
                ),
            )
        )
    bias_arr = np.array(biases)
    dev = bias_arr - bias_arr.mean()
    u_arr = np.array([np.nan if u is None else u for u in us])
    u_dev = np.sqrt(u_arr**2 * (1 - 2 / k) + np.sum(u_arr**2) / k**2) if k >= 2 else u_arr
    series["power_cycles"] = Series(
        name="power_cycles",
        columns={
            "cycle": np.array([c["cycle"] for c in cycles], dtype=float),
            "t_on_s": np.array(t_on),
            "bias_dps": bias_arr,
            "deviation_dps": dev,
            "u_dps": u_dev,
        },
        units={
            "cycle": "-",
            "t_on_s": "s",
            "bias_dps": "deg/s",
            "deviation_dps": "deg/s",
            "u_dps": "deg/s",
        },
    )
    inputs["bias_mean_dps"] = float(bias_arr.mean())
    results = []
    for key, j in (
        ("bias_repeatability_min", int(np.argmin(dev))),
        ("bias_repeatability_max", int(np.argmax(dev))),
    ):
        r_inputs = {**inputs, "cycle": cycles[j]["cycle"]}
        value = float(dev[j])
        u = float(u_dev[j]) if np.isfinite(u_dev[j]) else None
        if problems:
            results.append(
                _inconclusive(
                    key,
                    "4.4.14",
                    "5.3.3.4",
                    "deg/s",
                    "; ".join(problems),
                    r_inputs,
                    value if k >= 2 else None,
                )
            )
        else:
            results.append(Result(key, "4.4.14", "5.3.3.4", value, "deg/s", u, r_inputs))
    return BiasAnalysis(results=tuple(results), series=series)


# --------------------------------------------------------------------------------------
# 5.3.4.3 power on: drift after power on (27) and start-up time (5.3.3.9)
# --------------------------------------------------------------------------------------


def _moving_mean(y: np.ndarray, w: int) -> np.ndarray:
    """Means of every window of ``w`` consecutive samples ('valid' mode)."""
    c = np.concatenate(([0.0], np.cumsum(y - y[0])))
    return (c[w:] - c[:-w]) / w + y[0]


def analyze_power_on(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    conditions: Conditions,
    device: Device,
    power: np.ndarray | None = None,
) -> BiasAnalysis:
    """Bias drift after power on and start-up time (IEC 62047-20 5.3.4.3).

    Power on is the first ``power == 1`` sample (``power`` given) or the first sample. The
    data window runs from power on for ``data_length_s`` (or to power off / the record end
    when not stated).

    ``startup_time`` (4.4.22, 5.3.3.9, s): the time from power on until the output reaches,
    and stays within, ``reference_output_band_dps`` around the **final settled bias** (the
    mean over the last ``reference_time_s`` of the data window); the samples are not
    filtered, so the band must exceed the noise (the noise rms is in ``inputs``). The value
    is the time of the first sample after the last one outside the band, minus the power-on
    time; uncertainty ``dt / sqrt(12)`` (one sample interval, rectangular). Inconclusive
    without ``reference_output_band_dps``, or when the output is still outside the band
    within the last ``reference_time_s`` (it never settled).

    ``bias_drift_power_on`` (4.4.17, 5.3.3.5 (27), guide reading): the reference is the mean
    output (deg/s) over ``reference_time_s`` right after the output has started; the drift
    is the largest ``|ybar(t) - reference|`` over the rest of the data window, where ``ybar``
    is the **moving average over a window of reference_time_s** (every run of as many
    consecutive samples as the reference window holds, fully inside the data window).
    Without a filter the largest sample deviation would measure the noise peak, not the
    drift; averaging over the same time as the reference compares like with like.
    "Right after the output has started": when the start-up time is found, the reference
    window begins there, because before it the output is the start-up transient of 5.3.3.9,
    not a bias (a transient of tens of deg/s over tens of ms would otherwise dominate both
    the reference and the maximum); without it the window begins at power on, as printed.
    Both choices are in ``inputs``. Uncertainty: ``sqrt(2)`` times the Allan-based
    uncertainty of the reference mean.

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit``.
    conditions : ``reference_time_s`` (required), ``data_length_s``,
        ``reference_output_band_dps``.
    device : ``output_unit`` and ``scale_factor`` (required for V or LSB output).
    power : optional DUT power 0/1 per sample.

    Returns
    -------
    BiasAnalysis with ``bias_drift_power_on``, ``startup_time`` and the series ``power_on``
    (t_s since power on at the centre of each window, bias_dps = the moving average,
    decimated to at most 2000 points).

    Raises
    ------
    ValueError naming ``t_s``, ``out``, ``power``, ``scale_factor`` or
    ``conditions.reference_time_s`` (missing, or longer than the data window).
    """
    t, y = _record(t_s, out)
    divisor, conv = _conversion(device, required=True)
    assert divisor is not None
    ref_time = _required(conditions, "reference_time_s", "power_on")
    a, b = 0, t.size
    if power is not None:
        on = _power(power, t.size)
        periods = _on_periods(on)
        if not periods:
            raise ValueError("power: no sample has power == 1, the power-on instant is unknown")
        a, b = periods[0]
    t_on = float(t[a])
    dt = _dt(t)
    length = conditions.data_length_s
    lo, hi, covered = _window(t, t_on, 0.0, length, b)
    seg = y[lo:hi] / divisor
    ts = t[lo:hi] - t_on
    n_ref = int(np.searchsorted(ts, ref_time - 1e-9 * max(1.0, ref_time), side="left"))
    n_ref = max(n_ref, 1)
    if n_ref >= seg.size:
        raise ValueError(
            f"conditions.reference_time_s ({ref_time} s) must be shorter than the data window "
            f"({covered:.6g} s after power on)"
        )
    inputs: dict[str, Any] = {
        **conv,
        "power_on_s": t_on,
        "power_on_from": "first power == 1 sample" if power is not None else "first sample",
        "reference_time_s": ref_time,
        "data_length_s": length,
        "covered_s": covered,
        "n_reference": n_ref,
        "earth_rate_formula": "none: constant, cancels in a difference",
    }
    problems = []
    if _short(covered, length, dt):
        problems.append(f"record covers {covered:.6g} s after power on, data_length_s is {length}")
    results: list[Result] = []
    # 5.3.3.9 start-up time
    band = conditions.reference_output_band_dps
    final = float(np.mean(seg[-n_ref:]))
    s_inputs: dict[str, Any] = {
        **inputs,
        "formula": "5.3.3.9: power on to the output reaching, and staying within, the band",
        "band_dps": band,
        "final_bias_dps": final,
        "final_window": "last reference_time_s of the data window",
        "filter": "none (raw samples)",
        "noise_rms_dps": float(np.std(seg[-n_ref:])),
        "sample_interval_s": dt,
    }
    started: int | None = None  # index in seg of the first sample after start-up
    if band is None:
        results.append(
            _inconclusive(
                "startup_time",
                "4.4.22",
                "5.3.3.9",
                "s",
                "conditions.reference_output_band_dps is not stated",
                s_inputs,
            )
        )
    else:
        outside = np.flatnonzero(np.abs(seg - final) > band)
        value: float | None
        reason: str | None = None
        if outside.size == 0:
            started, value = 0, 0.0
        else:
            last = int(outside[-1])
            if last >= seg.size - n_ref:
                value = None
                reason = (
                    f"the output leaves the band +/-{band} deg/s around the final bias "
                    f"{final:.6g} deg/s within the last reference_time_s (at {ts[last]:.6g} s "
                    f"after power on): it never settled; noise rms "
                    f"{s_inputs['noise_rms_dps']:.3g} deg/s"
                )
            else:
                started, value = last + 1, float(ts[last + 1])
        if reason is None and problems:
            reason = "; ".join(problems)
        if reason is None:
            results.append(
                Result(
                    "startup_time", "4.4.22", "5.3.3.9", value, "s", dt / math.sqrt(12.0), s_inputs
                )
            )
        else:
            results.append(
                _inconclusive("startup_time", "4.4.22", "5.3.3.9", "s", reason, s_inputs, value)
            )
    # (27) drift after power on
    if started is not None and seg.size - started > n_ref:
        r0 = started
        ref_start = f"at the start-up time ({float(ts[started]):.6g} s after power on)"
    else:
        r0 = 0
        ref_start = "at power on (start-up time not found)"
    ref, u_ref, method = _mean_u(seg[r0 : r0 + n_ref])
    ma = _moving_mean(seg[r0:], n_ref)
    dev = np.abs(ma - ref)
    j = int(np.argmax(dev))
    t_centre = ts[r0 : r0 + ma.size] + 0.5 * (n_ref - 1) * dt
    d_inputs = {
        **inputs,
        "formula": "(27) max |ybar(t) - reference| over the data length",
        "reference_dps": ref,
        "reference_start": ref_start,
        "reference_start_s": float(ts[r0]),
        "filter": f"moving average over reference_time_s ({n_ref} samples)",
        "filter_window_s": n_ref * dt,
        "t_max_s": float(t_centre[j]),
        "uncertainty_method": f"sqrt(2) x u(reference), {method}",
    }
    drift_u = None if u_ref is None else math.sqrt(2.0) * u_ref
    if problems:
        drift = _inconclusive(
            "bias_drift_power_on",
            "4.4.17",
            "5.3.3.5",
            "deg/s",
            "; ".join(problems),
            d_inputs,
            float(dev[j]),
        )
    else:
        drift = Result(
            "bias_drift_power_on", "4.4.17", "5.3.3.5", float(dev[j]), "deg/s", drift_u, d_inputs
        )
    results.insert(0, drift)
    keep = _decimate(ma.size)
    series = {
        "power_on": Series(
            name="power_on",
            columns={"t_s": t_centre[keep], "bias_dps": ma[keep]},
            units={"t_s": "s", "bias_dps": "deg/s"},
            meta={
                "reference_dps": ref,
                "reference_start_s": float(ts[r0]),
                "filter": d_inputs["filter"],
                "t_axis": "time since power on at the centre of each averaging window",
            },
        )
    }
    return BiasAnalysis(results=tuple(results), series=series)


# --------------------------------------------------------------------------------------
# 5.3.4.4 thermal loop: temperature sensitivity, coefficient (5.3.3.6), hysteresis (5.3.3.7)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _ThermalPlan:
    """The plateau temperatures a thermal run was planned to hold (5.3.4.4 e).

    ``ordered``: ``levels`` is the profile in time order (each plateau one entry), matched to
    the plateaus found in order; otherwise ``levels`` is a set and each plateau takes the
    nearest one. ``complete``: every level of the set must be visited (a grid from
    ``temp_step_degc`` alone is not: it only says where plateaus may be).
    """

    levels: tuple[float, ...]
    ordered: bool
    complete: bool
    source: str


def thermal_loop_levels(
    t_base_degc: float, t_max_degc: float, t_min_degc: float, steps_per_leg: int
) -> list[float]:
    """Plateau temperatures of TBASE -> TMAX -> TBASE -> TMIN -> TBASE in time order.

    IEC 62047-20 5.3.4.4 e: each change is 1/m of that leg's temperature change, so the hot
    leg steps by ``(TMAX - TBASE) / m`` and the cold leg by ``(TBASE - TMIN) / m``.
    """
    m = int(steps_per_leg)
    if m < 1:
        raise ValueError(f"temp_steps_per_leg must be >= 1, got {steps_per_leg}")
    hot = [t_base_degc + (t_max_degc - t_base_degc) * k / m for k in range(m + 1)]
    cold = [t_base_degc - (t_base_degc - t_min_degc) * k / m for k in range(m + 1)]
    return hot + hot[-2::-1] + cold[1:] + cold[-2::-1]


def _thermal_plan(conditions: Conditions, t_base: float, temp: np.ndarray) -> _ThermalPlan | None:
    """The planned levels from the conditions, or None when the conditions state none."""
    stated = conditions.temperatures_degc
    if stated:
        # Rounded to 1e-6 degC: a profile computed in floating point (25.000000000000004)
        # states one level, not two 4e-15 apart.
        levels = tuple(round(float(v), 6) for v in stated)
        ordered = len(set(levels)) < len(levels)
        how = "profile in time order" if ordered else "each level once: the set of levels"
        return _ThermalPlan(levels, ordered, True, f"conditions.temperatures_degc ({how})")
    t_max, t_min = conditions.t_max_degc, conditions.t_min_degc
    if t_max is not None and t_min is not None:
        m = conditions.temp_steps_per_leg
        how = "conditions.temp_steps_per_leg"
        if m is None:
            step = conditions.temp_step_degc
            if step is None:
                raise ValueError(
                    "conditions.temp_steps_per_leg (or temp_step_degc) is required with "
                    "t_max_degc and t_min_degc for a thermal run"
                )
            legs = max(t_max - t_base, t_base - t_min)
            m = max(1, math.ceil(legs / step - 1e-9))
            how = f"m = {m} from conditions.temp_step_degc over the longer leg"
        levels = tuple(round(v, 6) for v in thermal_loop_levels(t_base, t_max, t_min, m))
        src = f"TBASE -> TMAX -> TBASE -> TMIN -> TBASE, m steps per leg ({how})"
        return _ThermalPlan(levels, True, True, src)
    if conditions.temp_step_degc is not None:
        step = float(conditions.temp_step_degc)
        k_lo = math.floor((float(temp.min()) - t_base) / step) - 1
        k_hi = math.ceil((float(temp.max()) - t_base) / step) + 1
        grid = tuple(float(t_base + k * step) for k in range(k_lo, k_hi + 1))
        return _ThermalPlan(grid, False, False, "grid t_base_degc + k * temp_step_degc")
    return None


def _thermal_tolerance(plan: _ThermalPlan | None, stated: float | None) -> float:
    """Chamber tolerance: the stated one, else min(1 degC, a quarter of the level spacing)."""
    spacing = None
    if plan is not None:
        distinct = np.unique(plan.levels)
        if distinct.size > 1:
            spacing = float(np.min(np.diff(distinct)))
    if stated is None:
        return 1.0 if spacing is None else min(1.0, spacing / 4.0)
    tol = float(stated)
    if not tol > 0 or (spacing is not None and not tol < spacing / 2.0):
        bound = "" if spacing is None else f" and below half the level spacing {spacing:g} degC"
        raise ValueError(f"temp_tolerance_degc must be > 0{bound}, got {tol}")
    return tol


def _held_temperature(steady: np.ndarray, tol: float) -> float:
    """Measured temperature of a plateau: the mean of its steady samples within ``tol`` of
    their median (a sensor glitch inside the plateau does not move it)."""
    med = float(np.median(steady))
    near = steady[np.abs(steady - med) <= tol]
    return float(np.mean(near)) if near.size else med


#: A gap of at most this many samples between two settled segments at one level is a glitch
#: of the temperature sensor, not a visit elsewhere: the segments are one plateau.
MAX_GLITCH_SAMPLES = 2


def _settled_segments(
    channel: np.ndarray,
    *,
    t: np.ndarray,
    band: float,
    tolerance: float,
    min_duration_s: float | None,
) -> list[tuple[int, int]]:
    """``[start, stop)`` of the segments where the recorded temperature holds still.

    A segment grows while each new sample stays within ``band`` of the segment's running
    mean. Segments of fewer than 3 samples (a ramp of an instant step, a spike) are dropped;
    neighbours whose medians agree within ``band`` are merged only when every sample between
    them stays within ``tolerance`` of that level (the chamber never left it: two TBASE
    plateaus either side of a leg are never one) or there are at most
    :data:`MAX_GLITCH_SAMPLES` of them (a sensor glitch, too short for a leg). Each is trimmed to its core
    (:func:`_trim_to_core`); a segment whose fitted linear trend moves more than ``band``
    over its length is a slow ramp, not a plateau; segments shorter than ``min_duration_s``
    (default a tenth of the longest) are dropped.
    """
    runs: list[tuple[int, int]] = []
    start, total, count = 0, float(channel[0]), 1
    for i in range(1, channel.size):
        v = float(channel[i])
        if abs(v - total / count) <= band:
            total += v
            count += 1
        else:
            runs.append((start, i))
            start, total, count = i, v, 1
    runs.append((start, channel.size))
    merged: list[tuple[int, int]] = []
    for lo, hi in (r for r in runs if r[1] - r[0] >= 3):
        if merged:
            plo, phi = merged[-1]
            before, after = float(np.median(channel[plo:phi])), float(np.median(channel[lo:hi]))
            gap = channel[phi:lo] - 0.5 * (before + after)
            if abs(before - after) <= band and (
                gap.size <= MAX_GLITCH_SAMPLES or float(np.max(np.abs(gap))) <= tolerance
            ):
                merged[-1] = (plo, hi)
                continue
        merged.append((lo, hi))
    still: list[tuple[int, int]] = []
    for lo, hi in merged:
        lo, hi = _trim_to_core(channel, lo, hi, tolerance)
        if hi - lo < 3:
            continue
        seg_t = t[lo:hi]
        slope = float(np.polyfit(seg_t - seg_t[0], channel[lo:hi], 1)[0])
        if abs(slope) * float(seg_t[-1] - seg_t[0]) > band:
            continue
        still.append((lo, hi))
    if not still:
        return []
    durations = [float(t[hi - 1] - t[lo]) + _dt(t) for lo, hi in still]
    floor = 0.1 * max(durations) if min_duration_s is None else min_duration_s
    return [s for s, d in zip(still, durations, strict=True) if d >= floor]


def _align(measured: list[float], levels: tuple[float, ...], tol: float) -> list[int | None]:
    """For each plateau (time order) the index of its planned level in ``levels`` (time order).

    Order-preserving alignment (dynamic programming): matching plateau i to level j costs
    ``|T_i - L_j| / tol``, leaving a plateau or a level unmatched costs 2; so a plateau a
    little off its level is still matched to it (and then found off its label), while one
    far from every level is left unmatched. ``None``: the plateau is not in the plan.
    """
    n, m = len(measured), len(levels)
    cost = np.zeros((n + 1, m + 1))
    cost[:, 0] = 2.0 * np.arange(n + 1)
    cost[0, :] = 2.0 * np.arange(m + 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i, j] = min(
                cost[i - 1, j - 1] + abs(measured[i - 1] - levels[j - 1]) / tol,
                cost[i - 1, j] + 2.0,
                cost[i, j - 1] + 2.0,
            )
    out: list[int | None] = [None] * n
    i, j = n, m
    while i > 0 and j > 0:
        if math.isclose(
            cost[i, j], cost[i - 1, j - 1] + abs(measured[i - 1] - levels[j - 1]) / tol
        ):
            out[i - 1] = j - 1
            i, j = i - 1, j - 1
        elif math.isclose(cost[i, j], cost[i - 1, j] + 2.0):
            i -= 1
        else:
            j -= 1
    return out


@dataclass(frozen=True)
class _Labelled:
    """Plateaus found, with their planned level and what is wrong with the plan."""

    plateaus: list[tuple[Plateau, int]]  # used plateaus with their level index
    found_index: list[int]  # position of each used plateau among those found
    labels: np.ndarray  # sorted distinct level labels (degC); index into it above
    problems: list[str]  # reasons that make every result inconclusive
    info: dict[str, Any]


def _cluster_levels(measured: list[float], *, t_base: float, tol: float) -> list[float]:
    """Levels of plateaus with no planned levels: their measured temperatures, grouped.

    Sorted, a temperature more than ``tol`` above the previous one starts a new group; each
    group's level is its mean (rounded to 0.01 degC), or ``t_base`` for the group with a
    member within ``tol`` of it. Two visits of one level (44.94 and 45.06 degC) are so one
    level, and pair for the hysteresis of 5.3.3.7.
    """
    if not measured:
        return []
    order = np.argsort(measured)
    groups: list[list[int]] = [[int(order[0])]]
    for i in order[1:]:
        if measured[int(i)] - measured[groups[-1][-1]] > tol:
            groups.append([])
        groups[-1].append(int(i))
    out = [0.0] * len(measured)
    for g in groups:
        vals = [measured[i] for i in g]
        level = (
            t_base if min(abs(v - t_base) for v in vals) <= tol else round(float(np.mean(vals)), 2)
        )
        for i in g:
            out[i] = level
    return out


def _span(t: np.ndarray, p: Plateau) -> str:
    return f"t = {float(t[p.start]):g}..{float(t[p.stop - 1]):g} s"


def _label_plateaus(
    found: list[Plateau],
    measured: list[float],
    *,
    plan: _ThermalPlan | None,
    t_base: float,
    tol: float,
    t: np.ndarray,
) -> _Labelled:
    """Label each plateau by its measured temperature and match it to the plan (5.3.4.4 e).

    A plateau further than ``tol`` from the level it is matched to is not used as that level
    (a problem naming its time span and temperature); a planned level with no plateau is a
    problem; a plateau outside the plan is not used (listed in ``info``).
    """
    problems: list[str] = []
    label: list[float | None] = []
    if plan is None:
        label = list(_cluster_levels(measured, t_base=t_base, tol=tol))
        source = "measured plateau temperatures (the conditions state no levels)"
    elif plan.ordered:
        match = _align(measured, plan.levels, tol)
        label = [None if j is None else plan.levels[j] for j in match]
        matched = {j for j in match if j is not None}
        absent = [j for j in range(len(plan.levels)) if j not in matched]
        if absent:
            problems.append(
                f"{len(plan.levels) - len(absent)} of {len(plan.levels)} planned plateaus "
                "found; none for "
                + ", ".join(
                    f"{plan.levels[j]:g} degC (plateau {j + 1} of the plan)" for j in absent
                )
            )
        source = plan.source
    else:
        levels = np.asarray(plan.levels)
        label = [float(levels[int(np.argmin(np.abs(levels - m)))]) for m in measured]
        if plan.complete:
            absent_v = [v for v in sorted(set(plan.levels)) if v not in set(label)]
            if absent_v:
                problems.append(
                    "no plateau at the planned temperature(s) "
                    + ", ".join(f"{v:g}" for v in absent_v)
                    + " degC"
                )
        source = plan.source
    off: list[dict[str, Any]] = []
    unplanned: list[dict[str, Any]] = []
    used: list[tuple[Plateau, float]] = []
    found_index: list[int] = []
    for i, (p, m, lv) in enumerate(zip(found, measured, label, strict=True)):
        where = {"t_start_s": float(t[p.start]), "t_stop_s": float(t[p.stop - 1]), "temp_degc": m}
        if lv is None:
            unplanned.append(where)
        elif abs(m - lv) > tol:
            off.append({**where, "level_degc": lv})
            problems.append(
                f"plateau {_span(t, p)} measured {m:.2f} degC is off its planned level "
                f"{lv:g} degC by more than temp_tolerance_degc = {tol:g} degC: not used as it"
            )
        else:
            used.append((p, lv))
            found_index.append(i)
    labels = np.unique([lv for _, lv in used]) if used else np.empty(0)
    plats = [(replace(p, level=lv), int(np.searchsorted(labels, lv))) for p, lv in used]
    info: dict[str, Any] = {
        "levels_source": source,
        "plan_levels_degc": None if plan is None else list(plan.levels),
        "off_label_plateaus": off,
        "unplanned_plateaus": unplanned,
        "plateau_spans_s": [[float(t[p.start]), float(t[p.stop - 1])] for p, _ in plats],
    }
    return _Labelled(plats, found_index, labels, problems, info)


def analyze_thermal(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    temp_degc: np.ndarray,
    conditions: Conditions,
    device: Device,
    temp_tolerance_degc: float | None = None,
) -> BiasAnalysis:
    """Bias over the temperature loop TBASE-TMAX-TBASE-TMIN-TBASE (IEC 62047-20 5.3.4.4).

    Plateaus come from the recorded temperature itself (:func:`_settled_segments`): the
    segments where it holds still, in time order, lasting at least half of ``hold_time_s``
    (when stated), trimmed to the samples where it holds still and cut to ``hold_time_s``
    from the arrival (5.3.4.4 e: "keep the temperature for specified time");
    ``settle_time_s`` is dropped at the start of each. Each is labelled by its measured mean
    temperature and matched to the plan's levels (:func:`_thermal_plan`):
    ``temperatures_degc`` in time order (matched in order, so the TBASE plateaus either side
    of a leg stay apart; a list naming each level once is read as the set of levels), or
    TBASE/TMAX/TMIN with ``temp_steps_per_leg`` = m, each leg in m steps of its own size
    (:func:`thermal_loop_levels`), or the grid ``t_base_degc + k * temp_step_degc``, or,
    with none of these, the plateaus' own temperatures. A plateau further than the chamber
    tolerance (``temp_tolerance_degc``, default min(1 degC, a quarter of the smallest level
    spacing)) from its planned level is never used as that level, and a planned level with
    no plateau is missing: every result is then inconclusive, the reason naming the
    plateau's time span and measured temperature, or the levels not found. The bias of a
    plateau is its mean output in deg/s (Earth
    rate subtracted when stated: it is constant and cancels in every result). A plateau's
    leg is the direction it was approached from: +1 up (from a lower level), -1 down; the
    first plateau has leg 0 (approached from neither side).

    - ``bias_temp_sensitivity_min`` / ``_max`` (4.4.12, 5.3.3.6 a): min and max of
      ``bias(T) - bias(TBASE)`` over every plateau except the reference one; the reference
      is the first plateau when it is at TBASE (the start of the profile), otherwise the
      mean of the TBASE plateaus.
    - ``bias_temp_coefficient`` (4.4.12, 5.3.3.6 b, (deg/s)/degC): least-squares slope of
      the plateau biases over their measured mean temperatures (both legs), with its
      standard error.
    - ``bias_hysteresis`` (4.4.15, 5.3.3.7): max over the levels visited both ascending and
      descending of ``|mean bias_up(T) - mean bias_down(T)|``.

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit``.
    temp_degc : measured DUT temperature, degC.
    conditions : ``t_base_degc`` (required); the levels as ``temperatures_degc``, or
        ``t_max_degc``, ``t_min_degc`` and ``temp_steps_per_leg`` (or ``temp_step_degc``),
        or ``temp_step_degc`` alone; ``temp_tolerance_degc``, ``hold_time_s``,
        ``settle_time_s``, Earth-rate fields.
    device : ``output_unit`` and ``scale_factor`` (required for V or LSB output).
    temp_tolerance_degc : chamber tolerance around a level, degC; overrides the condition.

    Returns
    -------
    BiasAnalysis with the four results and the series ``thermal_loop`` (temp_degc,
    level_degc, bias_dps, u_dps, leg).

    Raises
    ------
    ValueError naming ``t_s``, ``out``, ``temp_degc``, ``scale_factor``,
    ``conditions.t_base_degc``, ``conditions.temp_steps_per_leg`` (TMAX and TMIN without
    m or a step) or ``temp_tolerance_degc``.
    """
    t, y = _record(t_s, out)
    temp = _channel("temp_degc", temp_degc, t.size)
    divisor, conv = _conversion(device, required=True)
    assert divisor is not None
    t_base = _required(conditions, "t_base_degc", "thermal")
    plan = _thermal_plan(conditions, t_base, temp)
    stated_tol = (
        conditions.temp_tolerance_degc if temp_tolerance_degc is None else temp_tolerance_degc
    )
    tol = _thermal_tolerance(plan, stated_tol)
    settle, s_inputs = _settle(conditions)
    hold = conditions.hold_time_s
    segments = _settled_segments(
        temp,
        t=t,
        band=tol / 2.0,
        tolerance=tol,
        min_duration_s=0.5 * hold if hold is not None else None,
    )
    found: list[Plateau] = []
    for start, stop in segments:
        if hold is not None:
            stop = min(stop, int(np.searchsorted(t, t[start] + hold, side="left")))
        settled = int(np.searchsorted(t, t[start] + settle, side="left"))
        if stop - settled >= 1:
            found.append(Plateau(start, stop, settled, float(np.median(temp[start:stop]))))
    measured = [_held_temperature(temp[p.steady], tol) for p in found]
    # The leg of each plateau: the direction it was approached from, over every settled
    # segment in time order (also those not used), a repeat of the same level keeps its leg.
    all_legs: list[int] = []
    for i, m in enumerate(measured):
        if i == 0:
            all_legs.append(0)
        elif abs(m - measured[i - 1]) > tol:
            all_legs.append(int(np.sign(m - measured[i - 1])))
        else:
            all_legs.append(all_legs[-1])
    labelled = _label_plateaus(found, measured, plan=plan, t_base=t_base, tol=tol, t=t)
    plats = labelled.plateaus
    legs = [all_legs[i] for i in labelled.found_index]
    levels = labelled.labels
    earth = _earth(conditions)
    offset = earth.value_dps if earth is not None else 0.0
    rows = _pool_plateaus(_plateau_biases(plats, temp, y / divisor - offset, t), plats, y / divisor)
    rows = [
        replace(r, measured=measured[i]) for r, i in zip(rows, labelled.found_index, strict=True)
    ]
    dt = _dt(t)
    base_hits = np.flatnonzero(np.isclose(levels, t_base)) if levels.size else np.empty(0, int)
    base_k = int(base_hits[0]) if base_hits.size else -1
    inputs: dict[str, Any] = {
        **conv,
        **s_inputs,
        "t_base_degc": t_base,
        "temp_step_degc": conditions.temp_step_degc,
        "temp_tolerance_degc": tol,
        "hold_time_s": hold,
        **labelled.info,
        "plateaus": len(rows),
        "levels_degc": [r.level for r in rows],
        "legs": legs,
        "uncertainty_method": ALLAN_METHOD,
        "wander_model": WANDER_MODEL,
        "earth_rate_subtracted": earth is not None,
        "earth_rate_formula": "none: constant over the loop, cancels in every result",
    }
    if earth is not None:
        inputs.update(earth.as_inputs())
    tbase = [i for i, r in enumerate(rows) if r.index == base_k]
    if len(tbase) >= 2 and tbase[0] == 0 and legs[tbase[-1]] == 1:
        # First and last TBASE plateaus are both reached from below: same temperature, same
        # direction, so their difference is the bias wander over the loop (flicker, random
        # walk, ageing), which the within-plateau uncertainty does not show.
        inputs["loop_closure_dps"] = rows[tbase[-1]].bias - rows[0].bias
        inputs["loop_closure_note"] = (
            "last minus first TBASE plateau (both ascending): bias wander over the loop, "
            "in the uncertainties through the wander model"
        )
    series = {
        "thermal_loop": Series(
            name="thermal_loop",
            columns={
                "temp_degc": np.array([r.measured for r in rows]),
                "level_degc": np.array([r.level for r in rows]),
                "bias_dps": np.array([r.bias for r in rows]),
                "u_dps": np.array([np.nan if r.u is None else r.u for r in rows]),
                "leg": np.array(legs, dtype=float),
            },
            units={
                "temp_degc": "degC",
                "level_degc": "degC",
                "bias_dps": "deg/s",
                "u_dps": "deg/s",
                "leg": "1 up, -1 down, 0 start",
            },
        )
    }
    results: list[Result] = []
    # 5.3.3.6 a: sensitivity against the TBASE reference
    base_rows = [i for i, r in enumerate(rows) if r.index == base_k]
    sens_keys = ("bias_temp_sensitivity_min", "bias_temp_sensitivity_max")

    def sensitivity_inconclusive(reason: str, inp: dict[str, Any]) -> None:
        """Both 5.3.3.6 a sensitivities inconclusive for ``reason``."""
        results.extend(
            _inconclusive(key, "4.4.12", "5.3.3.6", "deg/s", reason, inp) for key in sens_keys
        )

    if not base_rows:
        sensitivity_inconclusive(f"no plateau at t_base_degc = {t_base} degC", inputs)
    else:
        if base_rows[0] == 0:
            ref_i: list[int] = [0]
            ref_note = "first plateau (TBASE, start of the profile)"
        else:
            ref_i = base_rows
            ref_note = "mean of the TBASE plateaus (the profile does not start at TBASE)"
        ref = float(np.mean([rows[i].bias for i in ref_i]))
        u_ref = _quad(*[rows[i].u for i in ref_i])
        u_ref = None if u_ref is None else u_ref / len(ref_i)
        others = [i for i in range(len(rows)) if i not in ref_i]
        s_in = {**inputs, "reference": ref_note, "bias_tbase_dps": ref}
        if not others:
            sensitivity_inconclusive("only the reference plateau was found", s_in)
        else:
            devs = np.array([rows[i].bias - ref for i in others])
            for key, j in (
                (sens_keys[0], int(np.argmin(devs))),
                (sens_keys[1], int(np.argmax(devs))),
            ):
                row = rows[others[j]]
                u_w = math.sqrt(_wander_var(rows, ([others[j]], ref_i), dt))
                results.append(
                    Result(
                        key,
                        "4.4.12",
                        "5.3.3.6",
                        float(devs[j]),
                        "deg/s",
                        _quad(row.u, u_ref, u_w),
                        {**s_in, "temp_degc": row.measured, "level_degc": row.level},
                    )
                )
    # 5.3.3.6 b: coefficient
    temps = np.array([r.measured for r in rows])
    c_in = {**inputs, "formula": "least-squares slope of bias over temperature (all plateaus)"}
    if len(rows) < 2 or float(np.ptp(temps)) < tol:
        results.append(
            _inconclusive(
                "bias_temp_coefficient",
                "4.4.12",
                "5.3.3.6",
                "(deg/s)/degC",
                f"{len(rows)} plateau(s) at distinct temperatures; a slope needs 2",
                c_in,
            )
        )
    else:
        fit = fit_line(temps, [r.bias for r in rows])
        c_in["intercept_dps"] = fit.intercept
        c_in["dof"] = fit.dof
        # The slope is sum_i w_i bias_i, w_i = (T_i - mean T) / Sxx: its uncertainty from
        # the plateaus' own (Allan) uncertainties and the wander between them. The fit's
        # residual standard error is not it: the residuals are mostly the bias curve's own
        # departure from a line (hysteresis, curvature), the same in every repetition.
        w = (temps - temps.mean()) / float(np.sum((temps - temps.mean()) ** 2))
        u_own = _quad(
            *[None if r.u is None else float(wi) * r.u for wi, r in zip(w, rows, strict=True)]
        )
        se = None
        if u_own is not None:
            se = math.sqrt(u_own**2 + _wander_var_of_contrast(rows, w, dt))
        c_in["uncertainty_formula"] = (
            "u^2 = sum_i w_i^2 u_i^2 + wander of sum_i w_i bias_i, w_i = (T_i - mean T) / Sxx"
        )
        c_in["fit_residual_slope_se"] = fit.slope_se if np.isfinite(fit.slope_se) else None
        results.append(
            Result(
                "bias_temp_coefficient", "4.4.12", "5.3.3.6", fit.slope, "(deg/s)/degC", se, c_in
            )
        )
    # 5.3.3.7: hysteresis
    pairs: list[tuple[float, float, float | None, float]] = []
    for k in sorted({r.index for r in rows}):
        up = [i for i, r in enumerate(rows) if r.index == k and legs[i] == 1]
        down = [i for i, r in enumerate(rows) if r.index == k and legs[i] == -1]
        if up and down:
            b_up = float(np.mean([rows[i].bias for i in up]))
            b_dn = float(np.mean([rows[i].bias for i in down]))
            u_up = _quad(*[rows[i].u for i in up])
            u_dn = _quad(*[rows[i].u for i in down])
            u = _quad(
                None if u_up is None else u_up / len(up),
                None if u_dn is None else u_dn / len(down),
                math.sqrt(_wander_var(rows, (up, down), dt)),
            )
            pairs.append((float(levels[k]), abs(b_up - b_dn), u, b_up - b_dn))
    h_in = {**inputs, "formula": "max over T of |bias_up(T) - bias_down(T)|"}
    if not pairs:
        results.append(
            _inconclusive(
                "bias_hysteresis",
                "4.4.15",
                "5.3.3.7",
                "deg/s",
                "no temperature was visited both ascending and descending",
                h_in,
            )
        )
    else:
        h_in["differences_dps"] = {f"{lv:g}": d for lv, _, _, d in pairs}
        worst = max(pairs, key=lambda p: p[1])
        h_in["level_degc"] = worst[0]
        results.append(
            Result("bias_hysteresis", "4.4.15", "5.3.3.7", worst[1], "deg/s", worst[2], h_in)
        )
    if labelled.problems:
        # The plan's levels were not all held: an extreme over the range, the loop and the
        # slope over it may be missed or mislabelled, so no result stands as ok.
        reason = "; ".join(labelled.problems)
        extra = {"plan_problems": labelled.problems}
        results = [_demote(r, reason, extra) for r in results]
    return BiasAnalysis(results=tuple(results), series=series)


def _missing_levels(
    stated: tuple[float, ...] | None, measured: list[float], tol: float
) -> list[float]:
    """The stated set points that no plateau's mean channel value is within ``tol`` of."""
    if not stated:
        return []
    m = np.asarray(measured, dtype=float)
    return [float(v) for v in sorted(set(stated)) if not np.any(np.abs(m - v) <= tol)]


def _demote(r: Result, reason: str, extra: Mapping[str, Any]) -> Result:
    """``r`` made inconclusive (value kept) with ``reason``; already-inconclusive ones too."""
    why = reason if r.status == "ok" else f"{r.reason}; {reason}"
    return replace(
        r,
        status="inconclusive",
        reason=why,
        inputs={**r.inputs, **extra},
    )


# --------------------------------------------------------------------------------------
# 5.3.4.4 f supply steps: ratiometric error for bias (26)
# --------------------------------------------------------------------------------------


def analyze_supply_steps(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    vdd_v: np.ndarray,
    conditions: Conditions,
    device: Device,
    vdd_tolerance_v: float | None = None,
) -> BiasAnalysis:
    """Ratiometric error for bias over supply steps (IEC 62047-20 5.3.4.4 f, 5.3.3.3 (26)).

    Plateaus of the measured supply ``vdd_v``: within ``vdd_tolerance_v`` of a listed
    ``conditions.voltages_v`` (default tolerance: a quarter of the smallest spacing, at most
    0.05 V), or, without a list, runs where successive samples differ by at most the
    tolerance (default 0.01 V). ``settle_time_s`` is dropped at each step. The bias at each
    step is its mean output **in the output unit** (no scale factor needed), VBASE is
    ``conditions.v_base_v`` and bBASE the mean bias of the plateaus at VBASE.

    Decision on the unit (4.4.13): Table 4 gives V, the item is for analogue output only,
    and Figure 13 draws the "ratiometric error amount" as a distance on the bias axis (V);
    formula (26) divides that distance by aBASE. The result ``bias_ratiometric_error`` is
    therefore the numerator of (26), ``b_Vi - bBASE * Vi / VBASE`` in V, the largest
    magnitude over the steps other than VBASE; the ratio (26) of each step, in %, is in
    ``inputs`` and in the series. For a dps or LSB output (digital, bBASE near zero, so that
    the ratio of (26) would be meaningless) the result is inconclusive with that reason; the
    per-step biases are still given in the series.

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit`` at zero input rate.
    vdd_v : measured supply voltage, V.
    conditions : ``v_base_v`` (required), ``voltages_v`` (a stated level with no plateau
        makes the result inconclusive), ``settle_time_s``.
    device : ``output_unit`` (V for a value), ``ratiometric`` (noted).
    vdd_tolerance_v : band around a supply level that counts as being on it, V.

    Returns
    -------
    BiasAnalysis with ``bias_ratiometric_error`` and the series ``supply_steps`` (vdd_v,
    bias, error_v, error_pct, u).

    Raises
    ------
    ValueError naming ``t_s``, ``out``, ``vdd_v``, ``conditions.v_base_v`` or
    ``vdd_tolerance_v``.
    """
    t, y = _record(t_s, out)
    vdd = _channel("vdd_v", vdd_v, t.size)
    v_base = _required(conditions, "v_base_v", "supply_steps")
    settle, s_inputs = _settle(conditions)
    if conditions.voltages_v is not None:
        levels = np.unique(np.concatenate((np.asarray(conditions.voltages_v, float), [v_base])))
        spacing = float(np.min(np.diff(levels))) if levels.size > 1 else 1.0
        tol = min(0.25 * spacing, 0.05) if vdd_tolerance_v is None else float(vdd_tolerance_v)
        if not 0 < tol < spacing / 2:
            raise ValueError(f"vdd_tolerance_v must be in (0, half the level spacing), got {tol}")
        plats = _level_plateaus(
            vdd, levels=levels, tolerance=tol, t=t, settle_time_s=settle, min_duration_s=0.0
        )
        found_by = "nearest of conditions.voltages_v"
    else:
        tol = 0.01 if vdd_tolerance_v is None else float(vdd_tolerance_v)
        if not tol > 0:
            raise ValueError(f"vdd_tolerance_v must be > 0, got {tol}")
        plats = _step_plateaus(vdd, tolerance=tol, t=t, settle_time_s=settle)
        found_by = "steps of vdd (no conditions.voltages_v)"
    rows = _pool_plateaus(_plateau_biases(plats, vdd, y, t), plats, y)
    dt = _dt(t)
    unit_label = device.output_unit if device.output_unit != "dps" else "deg/s"
    base_i = [i for i, r in enumerate(rows) if abs(r.measured - v_base) <= tol]
    inputs: dict[str, Any] = {
        "output_unit": device.output_unit,
        **s_inputs,
        "v_base_v": v_base,
        "vdd_tolerance_v": tol,
        "plateaus_found_by": found_by,
        "vdd_levels_v": [r.measured for r in rows],
        "bias_per_step": [r.bias for r in rows],
        "ratiometric_device": device.ratiometric,
        "formula": "(26) numerator: b_Vi - bBASE * Vi / VBASE (V); ratio (26) in inputs",
        "earth_rate_formula": (
            "none: not subtracted (it leaves a*E*(1 - Vi/VBASE), below 1e-5 V for a "
            "mV/(deg/s) part)"
        ),
        "uncertainty_method": ALLAN_METHOD,
        "wander_model": WANDER_MODEL,
    }
    err_v = np.full(len(rows), np.nan)
    err_pct = np.full(len(rows), np.nan)
    u_err = np.full(len(rows), np.nan)
    b_base = None
    if base_i:
        b_base = float(np.mean([rows[i].bias for i in base_i]))
        u_base = _quad(*[rows[i].u for i in base_i])
        u_base = None if u_base is None else u_base / len(base_i)
        for i, r in enumerate(rows):
            err_v[i] = r.bias - b_base * r.measured / v_base
            if b_base != 0:
                err_pct[i] = 100.0 * err_v[i] / b_base
            ue = _quad(
                r.u,
                None if u_base is None else u_base * r.measured / v_base,
                math.sqrt(_wander_var(rows, ([i], base_i), dt)),
            )
            u_err[i] = np.nan if ue is None else ue
        inputs["bias_base"] = b_base
    series = {
        "supply_steps": Series(
            name="supply_steps",
            columns={
                "vdd_v": np.array([r.measured for r in rows]),
                "bias": np.array([r.bias for r in rows]),
                "u": np.array([np.nan if r.u is None else r.u for r in rows]),
                "error_v": err_v,
                "error_pct": err_pct,
            },
            units={
                "vdd_v": "V",
                "bias": unit_label,
                "u": unit_label,
                "error_v": unit_label,
                "error_pct": "%",
            },
        )
    }
    key, item, clause = "bias_ratiometric_error", "4.4.13", "5.3.3.3"
    if device.output_unit != "V":
        reason = (
            f"4.4.13 applies to analogue (V) output only; for {device.output_unit} output the "
            "bias is near zero and the ratio (26) is meaningless"
        )
        return BiasAnalysis(
            results=(_inconclusive(key, item, clause, "V", reason, inputs),), series=series
        )
    if b_base is None:
        reason = f"no supply plateau at v_base_v = {v_base} V (tolerance {tol} V)"
        return BiasAnalysis(
            results=(_inconclusive(key, item, clause, "V", reason, inputs),), series=series
        )
    others = [i for i in range(len(rows)) if i not in base_i]
    if not others:
        reason = "only the VBASE supply level was found; (26) needs other voltages"
        return BiasAnalysis(
            results=(_inconclusive(key, item, clause, "V", reason, inputs),), series=series
        )
    j = max(others, key=lambda i: abs(err_v[i]))
    inputs["ratio_pct_per_step"] = [None if not np.isfinite(e) else float(e) for e in err_pct]
    inputs["worst_vdd_v"] = rows[j].measured
    inputs["worst_signed_v"] = float(err_v[j])
    inputs["worst_ratio_pct"] = float(err_pct[j]) if np.isfinite(err_pct[j]) else None
    u = float(u_err[j]) if np.isfinite(u_err[j]) else None
    result = Result(key, item, clause, float(abs(err_v[j])), "V", u, inputs)
    missing = _missing_levels(conditions.voltages_v, [r.measured for r in rows], tol)
    if missing:
        reason = (
            f"no plateau at the stated supply voltage(s) {missing} V "
            f"(conditions.voltages_v, tolerance {tol:g} V): the largest error may be missed"
        )
        result = _demote(result, reason, {"missing_levels": missing})
    return BiasAnalysis(results=(result,), series=series)


# --------------------------------------------------------------------------------------
# 5.3.4.5 tilt: linear g sensitivity (5.3.3.8, (28))
# --------------------------------------------------------------------------------------


def analyze_tilt(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    tilt_deg: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """Linear g sensitivity from a tilt run (IEC 62047-20 5.3.4.5, 5.3.3.8, (28)).

    Plateaus of the table angle ``tilt_deg`` (within a quarter of ``tilt_step_deg``, at most
    0.5 deg, of a multiple of it when stated; otherwise runs where successive samples differ
    by at most 0.01 deg), ``settle_time_s`` dropped at each. The applied acceleration is
    (28) ``Alin = g0 * sin(gamma)``, in g (``Alin / g0 = sin gamma``), as printed for both
    orientations. The bias of each plateau is its mean output in deg/s; the slope of the
    least-squares line of bias over Alin is ``Out,gp`` (``g_sensitivity_parallel``, input axis
    parallel to gravity, 5.3.4.5.2) or ``Out,gv`` (``g_sensitivity_orthogonal``, 5.3.4.5.3)
    per ``conditions.gravity_orientation``, signed, in (deg/s)/g, with its standard error.
    The Earth-rate component along a tilting input axis changes with the angle (at most
    4.2e-3 deg/s); in the parallel set-up it is removed per angle when the site and the
    axis direction are stated (see :func:`_tilt_earth_rate`). With 3 or more angles, ``inputs`` also hold a fit of
    the bias over both ``sin(gamma)`` and ``cos(gamma)``: with the input axis facing up at
    ``gamma = 0`` the acceleration along it is ``g0 cos(gamma)`` (see :func:`_two_axis_fit`).

    Parameters
    ----------
    t_s : sample times, s, strictly increasing.
    out : gyro output in ``device.output_unit`` at zero input rate.
    tilt_deg : table tilt angle gamma, deg.
    conditions : ``gravity_orientation`` (required), ``tilt_step_deg``, ``settle_time_s``;
        ``latitude_deg``, ``input_axis``, ``azimuth_deg`` for the Earth rate (parallel).
    device : ``output_unit`` and ``scale_factor`` (required for V or LSB output).

    Returns
    -------
    BiasAnalysis with one of ``g_sensitivity_parallel`` / ``g_sensitivity_orthogonal`` and
    the series ``tilt`` (tilt_deg, alin_g, bias_dps with the Earth rate removed when it is,
    u_dps, fit_dps).

    Raises
    ------
    ValueError naming ``t_s``, ``out``, ``tilt_deg``, ``scale_factor`` or
    ``conditions.gravity_orientation``.
    """
    t, y = _record(t_s, out)
    tilt = _channel("tilt_deg", tilt_deg, t.size)
    divisor, conv = _conversion(device, required=True)
    assert divisor is not None
    orientation = conditions.gravity_orientation
    if orientation not in ("parallel", "orthogonal"):
        raise ValueError(
            "conditions.gravity_orientation ('parallel' or 'orthogonal') is required for a "
            f"tilt run, got {orientation!r}"
        )
    settle, s_inputs = _settle(conditions)
    step = conditions.tilt_step_deg
    if step is not None and step > 0:
        tol = min(abs(step) / 4.0, 0.5)
        k_lo = math.floor(float(tilt.min()) / step) - 1
        k_hi = math.ceil(float(tilt.max()) / step) + 1
        levels = np.arange(k_lo, k_hi + 1) * step
        plats = _level_plateaus(
            tilt, levels=levels, tolerance=tol, t=t, settle_time_s=settle, min_duration_s=0.0
        )
        found_by = "multiples of conditions.tilt_step_deg"
    else:
        tol = 0.01
        plats = _step_plateaus(tilt, tolerance=tol, t=t, settle_time_s=settle)
        found_by = "steps of tilt (no conditions.tilt_step_deg)"
    rows = _plateau_biases(plats, tilt, y / divisor, t)
    angles = np.array([r.measured for r in rows])
    alin = np.sin(np.radians(angles))
    earth_dps, earth_inputs = _tilt_earth_rate(angles, conditions, orientation)
    bias = np.array([r.bias for r in rows]) - earth_dps
    key = f"g_sensitivity_{orientation}"
    inputs: dict[str, Any] = {
        **conv,
        **s_inputs,
        **earth_inputs,
        "gravity_orientation": orientation,
        "tilt_step_deg": step,
        "plateaus_found_by": found_by,
        "tilt_deg": angles.tolist(),
        "alin_g": alin.tolist(),
        "bias_dps": bias.tolist(),
        "formula": "(28) Alin = g0 sin(gamma); slope of bias over Alin",
    }
    fit_col = np.full(len(rows), np.nan)
    if len(rows) < 2 or float(np.ptp(alin)) <= 0:
        result = _inconclusive(
            key,
            "4.4.16",
            "5.3.3.8",
            "(deg/s)/g",
            f"{len(rows)} tilt plateau(s) at distinct angles; a slope needs 2",
            inputs,
        )
    else:
        fit = fit_line(alin, bias)
        fit_col = fit.predict(alin)
        inputs["intercept_dps"] = fit.intercept
        inputs["dof"] = fit.dof
        se = fit.slope_se if np.isfinite(fit.slope_se) else None
        inputs.update(_two_axis_fit(angles, bias, orientation))
        result = Result(key, "4.4.16", "5.3.3.8", fit.slope, "(deg/s)/g", se, inputs)
    series = {
        "tilt": Series(
            name="tilt",
            columns={
                "tilt_deg": angles,
                "alin_g": alin,
                "bias_dps": bias,
                "u_dps": np.array([np.nan if r.u is None else r.u for r in rows]),
                "fit_dps": fit_col,
            },
            units={
                "tilt_deg": "deg",
                "alin_g": "g",
                "bias_dps": "deg/s",
                "u_dps": "deg/s",
                "fit_dps": "deg/s",
            },
            meta={"gravity_orientation": orientation},
        )
    }
    return BiasAnalysis(results=(result,), series=series)


def _tilt_earth_rate(
    angles_deg: np.ndarray, conditions: Conditions, orientation: str
) -> tuple[np.ndarray, dict[str, Any]]:
    """Earth-rate component along the input axis at each tilt angle (deg/s), for removal.

    Parallel set-up read so that (28) is the acceleration along the input axis: the axis is
    horizontal at azimuth ``az`` for ``gamma = 0`` and positive ``gamma`` raises it toward
    the zenith. Its Earth-rate component is then ``OMEGA (cos(lat) cos(az) cos(gamma) +
    sin(lat) sin(gamma))`` (the physical components of the (24) erratum, rotated); the
    ``sin(gamma)`` part alone would add ``OMEGA sin(lat)`` to the slope, up to 4.2e-3
    (deg/s)/g. It is removed when ``latitude_deg``, ``input_axis = "horizontal"`` and
    ``azimuth_deg`` are stated. Orthogonal set-up: the table turns about the input axis, so
    the component is constant and cancels in the slope.
    """
    zero = np.zeros(angles_deg.size)
    if orientation == "orthogonal":
        return zero, {
            "earth_rate_formula": "none: constant about the input axis, cancels in the slope"
        }
    lat, axis, az = conditions.latitude_deg, conditions.input_axis, conditions.azimuth_deg
    if lat is None or axis != "horizontal" or az is None:
        return zero, {
            "earth_rate_formula": "none: not corrected",
            "earth_rate_note": (
                "needs latitude_deg, input_axis = 'horizontal' (the axis at gamma = 0) and "
                "azimuth_deg; uncorrected, the slope may carry up to OMEGA sin(lat) "
                "= 4.2e-3 (deg/s)/g"
            ),
        }
    lat_r, az_r = math.radians(lat), math.radians(az)
    g = np.radians(angles_deg)
    earth = OMEGA_E_DPS * (
        math.cos(lat_r) * math.cos(az_r) * np.cos(g) + math.sin(lat_r) * np.sin(g)
    )
    return earth, {
        "earth_rate_formula": (
            "OMEGA*(cos(lat)*cos(az)*cos(gamma) + sin(lat)*sin(gamma)): axis horizontal at "
            "azimuth az for gamma = 0, raised toward the zenith by gamma; subtracted per angle"
        ),
        "latitude_deg": float(lat),
        "azimuth_deg": float(az),
        "earth_rate_dps_per_angle": earth.tolist(),
    }


def _two_axis_fit(angles_deg: np.ndarray, bias: np.ndarray, orientation: str) -> dict[str, Any]:
    """Least-squares ``bias = b + k_sin sin(gamma) + k_cos cos(gamma)``, for ``inputs``.

    (28) takes ``Alin = g0 sin(gamma)`` for both set-ups, which is the acceleration along
    the input axis when the axis is horizontal at ``gamma = 0`` and the table tilts it
    toward the vertical. If instead the input axis faces up at ``gamma = 0`` (the reading
    of 5.3.4.5.2 e), the along-axis acceleration is ``g0 cos(gamma)`` and ``g0 sin(gamma)``
    lies across it. The two-term fit separates the two components whichever convention
    the station used; the two regressors are orthogonal over angles symmetric about 0, so
    the (28) slope is unchanged by the cos term there. Needs at least 3 distinct angles
    with ``cos(gamma)`` varying by more than 1e-3.
    """
    rad = np.radians(angles_deg)
    if np.unique(np.round(angles_deg, 6)).size < 3 or float(np.ptp(np.cos(rad))) <= 1e-3:
        return {"two_term_fit": "not made: needs 3 distinct angles with cos(gamma) varying"}
    design = np.column_stack((np.ones_like(rad), np.sin(rad), np.cos(rad)))
    coef, *_ = np.linalg.lstsq(design, bias, rcond=None)
    note = (
        "k_sin is (28)'s Out,gp when the input axis is horizontal at gamma = 0; if it faces "
        "up at gamma = 0 (5.3.4.5.2 e), k_cos is the along-axis sensitivity instead"
        if orientation == "parallel"
        else "table axis along the input axis (5.3.4.5.3 b): g0 sin(gamma) and g0 cos(gamma) "
        "are the two cross components"
    )
    return {
        "two_term_fit": "bias = b + k_sin sin(gamma) + k_cos cos(gamma), least squares",
        "k_sin_dps_per_g": float(coef[1]),
        "k_cos_dps_per_g": float(coef[2]),
        "two_term_note": note,
    }


def combine_g_sensitivity(*, parallel: Result | None, orthogonal: Result | None) -> Result:
    """Linear g sensitivity of a DUT from its two tilt runs (IEC 62047-20 4.4.16, 5.3.3.8).

    ``g_sensitivity`` is ``Out,gp`` or ``Out,gv``, whichever is greater in magnitude,
    reported as that magnitude ((deg/s)/g) with that run's uncertainty; ``inputs`` hold both
    slopes and which one was used. When one run is missing or inconclusive the result is
    inconclusive, its value the magnitude of the other (a lower bound) when that one is ok.

    Parameters
    ----------
    parallel : the ``g_sensitivity_parallel`` result of a tilt run, or None.
    orthogonal : the ``g_sensitivity_orthogonal`` result of a tilt run, or None.

    Raises
    ------
    ValueError naming ``parallel`` or ``orthogonal`` when a result has another key or unit.
    """
    for name, r in (("parallel", parallel), ("orthogonal", orthogonal)):
        if r is not None and (r.key != f"g_sensitivity_{name}" or r.unit != "(deg/s)/g"):
            raise ValueError(
                f"{name} must be a g_sensitivity_{name} result in (deg/s)/g, "
                f"got {r.key!r} in {r.unit!r}"
            )
    ok = {
        name: r
        for name, r in (("parallel", parallel), ("orthogonal", orthogonal))
        if r is not None and r.status == "ok" and r.value is not None
    }
    inputs: dict[str, Any] = {
        "g_sensitivity_parallel": None if parallel is None else parallel.value,
        "g_sensitivity_orthogonal": None if orthogonal is None else orthogonal.value,
        "formula": "5.3.3.8: the greater of |Out,gp| and |Out,gv|",
        "earth_rate_formula": "as in the tilt results combined",
    }
    if len(ok) == 2:
        name = max(ok, key=lambda n: abs(float(ok[n].value or 0.0)))
        inputs["used"] = name
        r = ok[name]
        return Result(
            "g_sensitivity",
            "4.4.16",
            "5.3.3.8",
            abs(float(r.value or 0.0)),
            "(deg/s)/g",
            r.uncertainty,
            inputs,
        )
    missing = [n for n in ("parallel", "orthogonal") if n not in ok]
    lower = abs(float(next(iter(ok.values())).value or 0.0)) if ok else None
    return _inconclusive(
        "g_sensitivity",
        "4.4.16",
        "5.3.3.8",
        "(deg/s)/g",
        f"no usable {' or '.join(missing)} tilt result"
        + ("; the value is the other orientation's magnitude, a lower bound" if ok else ""),
        inputs,
        lower,
    )
