"""Resolution of IEC 62047-20 clause 5.6 (procedure 5.6.4, item 4.4.25).

Small rate increments are applied (a staircase around a base rate, or base / base + d /
base ...). The resolution is the smallest increment for which the output change is more
than 50 % of the applied change, read after a stated noise filter; the minimum resolution
is the larger of that and the in-band noise rms of 5.4.5.1 (5.6.3).

The module is pure (numpy only) and returns frozen dataclasses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from gyroqual.analysis._segments import find_plateaus
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series
from gyroqual.analysis.scale_factor import (
    MethodAnalysis,
    as_column,
    conversion_scale_factor,
    normalise_ratiometric,
    time_axis,
)

#: An increment qualifies when (output change in deg/s) / (applied change) exceeds this (5.6).
RESPONSE_THRESHOLD = 0.5
#: A deciding response must lie this many standard errors from the threshold.
DECISION_SIGMAS = 2.0
#: Coverage factor of the expanded uncertainty of a judged result (GUM 6.3: U = k u).
COVERAGE_K = 2.0
RESOLUTION_U_METHOD = (
    "GUM: the resolution lies in (next smaller increment tested, increment found]; "
    "u_grid = width / sqrt(3), the rms distance of the reported upper end from a threshold "
    "uniform in that interval, and u_noise = the largest standard error of the output "
    "changes at the increment found (white-noise standard errors of the step means), in "
    "quadrature"
)


def _set_value_difference(levels: np.ndarray) -> np.ndarray:
    """Differences of consecutive set rates, rounded to 12 digits of the largest |rate|.

    Set values such as 1.03 and 1.0 deg/s differ by 0.030000000000000027 in binary floating
    point; a resolution compared with a datasheet limit of 0.03 deg/s must read 0.03.
    """
    dx = np.diff(levels)
    scale = float(np.max(np.abs(levels)))
    if scale == 0 or not np.isfinite(scale):
        return dx
    # np.round divides by an exact power of ten: the nearest double to the decimal value.
    return np.round(dx, 12 - math.floor(math.log10(scale)))


def _max_or_none(values: np.ndarray) -> float | None:
    finite = values[np.isfinite(values)]
    return float(finite.max()) if finite.size else None


def _inconclusive(inputs: dict[str, Any], reason: str) -> Result:
    return Result(
        "resolution",
        "4.4.25",
        "5.6",
        None,
        "deg/s",
        inputs=inputs,
        status="inconclusive",
        reason=reason,
    )


def moving_average(y: np.ndarray, k: int) -> np.ndarray:
    """Trailing moving average over ``k`` samples; the first ``k - 1`` values are ``nan``.

    Computed from a float64 cumulative sum of the mean-removed record (one pass, so tens of
    millions of samples cost one array). Raises ValueError if ``k < 1``.
    """
    if k < 1:
        raise ValueError(f"k must be >= 1, got {k}")
    if k == 1:
        return y.astype(float, copy=True)
    m = float(y.mean())
    c = np.cumsum(y - m)
    out = np.full(y.size, np.nan)
    if y.size >= k:
        out[k - 1] = c[k - 1] / k
        out[k:] = (c[k:] - c[:-k]) / k
        out[k - 1 :] += m
    return out


def analyze_resolution(
    *,
    rate_dps: np.ndarray | Sequence[float],
    out: np.ndarray | Sequence[float],
    t_s: np.ndarray | Sequence[float] | None = None,
    vdd_v: np.ndarray | Sequence[float] | None = None,
    conditions: Conditions,
    device: Device,
    scale_factor: float | None = None,
    scale_factor_source: str | None = None,
    in_band_noise_dps: float | None = None,
    in_band_noise_u_dps: float | None = None,
) -> MethodAnalysis:
    """Resolution from small rate increments (IEC 62047-20 5.6.4; minimum resolution 5.6.3).

    The record is split into steps of constant ``rate_dps`` (``conditions.settle_time_s``
    dropped). The output is filtered by a trailing moving average over
    ``conditions.resolution_filter_s`` (none when not stated; the filter is recorded in
    inputs) and each step's level is the mean of the filtered output once the window lies
    wholly inside the steady part. For each pair of consecutive steps the applied change
    dx = x_j - x_(j-1) and the output change dy = (m_j - m_(j-1)) / a in deg/s give the
    response dy / dx. An increment |dx| qualifies when every step of that size responds by
    more than 50 %; the resolution is the smallest qualifying increment above which every
    tested increment qualifies too (so one lucky noise reading does not make a resolution).
    Noise must not decide it either: each step level has a white-noise standard error
    (sd / sqrt(n) of its steady raw samples), and when a response at the increment found or
    at the next smaller one tested lies within 2 standard errors of 50 %, the result is
    inconclusive. With ``in_band_noise_dps`` the result is max(resolution, in-band noise rms)
    (5.6.3).

    Uncertainty (GUM, standard; :data:`RESOLUTION_U_METHOD`): the tested increments bracket
    the resolution in (d_below, d_found], d_below the next smaller increment tested (0 when
    none): the reported d_found is off a threshold lying uniformly in that interval by
    ``(d_found - d_below) / sqrt(3)`` rms; the noise of the step means (the standard error of
    the output changes at d_found, in deg/s) adds in quadrature.

    Parameters
    ----------
    rate_dps : applied rate per sample (per step for a points file), deg/s.
    out : output in ``device.output_unit``, same length.
    t_s : sample times in s (else ``conditions.sample_rate_hz``; neither: a points file,
        one row per step, already averaged, no filter).
    vdd_v : measured supply (ratiometric normalisation, 5.6.4 e (31), same as (18)(19)).
    scale_factor : a in output units per deg/s (falls back to ``device.scale_factor``);
        required for V or LSB output.
    scale_factor_source : where ``scale_factor`` came from (recorded).
    in_band_noise_dps : in-band noise rms of 5.4.5.1 in deg/s, for the minimum resolution.
    in_band_noise_u_dps : its standard uncertainty (used when it limits the result).

    Returns
    -------
    MethodAnalysis with ``resolution`` (4.4.25, 5.6, deg/s) and the ``resolution`` series
    (one row per step change). Inconclusive when fewer than 2 steps are found, no
    increment qualifies, or noise leaves the deciding responses too close to 50 %.

    Raises
    ------
    ValueError naming a bad column, a missing ``scale_factor`` (V or LSB output), or a
    negative or non-finite ``in_band_noise_dps``.
    """
    rate = as_column("rate_dps", rate_dps)
    y = as_column("out", out, rate.size)
    if in_band_noise_dps is not None and not (
        np.isfinite(in_band_noise_dps) and in_band_noise_dps >= 0
    ):
        raise ValueError(f"in_band_noise_dps must be finite and >= 0, got {in_band_noise_dps}")
    a, a_src = conversion_scale_factor(device, scale_factor, scale_factor_source)
    y, norm = normalise_ratiometric(y, vdd_v, conditions=conditions, device=device)
    t = time_axis(rate.size, t_s, conditions)
    settle = conditions.settle_time_s or 0.0
    w_s = conditions.resolution_filter_s
    inputs: dict[str, Any] = {
        **norm,
        "scale_factor": a,
        "scale_factor_source": a_src,
        "settle_time_s": float(settle),
        "threshold": "output change > 50 % of the applied change (5.6)",
        "rule": "smallest increment above which every tested increment qualifies",
    }
    if t is None:
        levels = rate
        means = y
        noise = np.full(rate.size, np.nan)
        se = np.full(rate.size, np.nan)
        starts = np.arange(rate.size, dtype=float)
        inputs["filter"] = "none: points file, one row per step"
        inputs["layout"] = "points"
    else:
        dt = float(np.median(np.diff(t))) if t.size > 1 else float("nan")
        k = max(1, round(w_s / dt)) if w_s is not None and np.isfinite(dt) else 1
        yf = moving_average(y, k)
        inputs["filter"] = (
            f"trailing moving average over {k} samples ({k * dt:g} s; stated {w_s:g} s)"
            if w_s is not None
            else "none stated (conditions.resolution_filter_s)"
        )
        inputs["layout"] = "series"
        kept = []
        for p in find_plateaus(rate, t_s=t, settle_time_s=settle, min_samples=1):
            lo = p.settled_start + k - 1  # first filtered value whose window is all steady
            if lo < p.stop:
                raw = y[p.settled_start : p.stop]
                sem = float(raw.std(ddof=1)) / np.sqrt(raw.size) if raw.size > 1 else np.nan
                kept.append((p.level, yf[lo : p.stop], t[p.start], sem))
        levels = np.array([q[0] for q in kept])
        means = np.array([float(q[1].mean()) for q in kept])
        noise = np.array([float(q[1].std()) / abs(a) for q in kept])
        starts = np.array([q[2] for q in kept])
        se = np.array([q[3] for q in kept]) / abs(a)
    if levels.size < 2:
        reason = (
            f"{levels.size} step(s) found after settling and filtering; increments need at least 2"
        )
        return MethodAnalysis((_inconclusive(inputs, reason),))
    dx = _set_value_difference(levels)
    dy = np.diff(means) / a
    # A points file may repeat a rate on consecutive rows: no increment was applied there.
    moved = dx != 0
    if not np.any(moved):
        return MethodAnalysis(
            (_inconclusive(inputs, "the applied rate never changes: no increment to test"),)
        )
    # Standard error of each output change (white noise: sd / sqrt(n) of each step's level).
    u_dy = np.hypot(se[1:], se[:-1])[moved]
    dx, dy, starts, noise = dx[moved], dy[moved], starts[1:][moved], noise[1:][moved]
    resp = dy / dx
    u_resp = u_dy / np.abs(dx)
    ok = resp > RESPONSE_THRESHOLD
    size = np.abs(dx)
    # Group increments of one size (set values: equal to 1e-9 of the largest increment).
    tol = 1e-9 * float(size.max())
    sizes: list[float] = []
    for s in np.sort(size):
        if not sizes or s - sizes[-1] > tol:
            sizes.append(float(s))
    qualifies = [bool(np.all(ok[np.abs(size - s) <= tol])) for s in sizes]
    tested = [
        {
            "increment_dps": s,
            "qualifies": q,
            "min_response": float(resp[np.abs(size - s) <= tol].min()),
            "count": int(np.count_nonzero(np.abs(size - s) <= tol)),
            "max_response_u": _max_or_none(u_resp[np.abs(size - s) <= tol]),
        }
        for s, q in zip(sizes, qualifies, strict=True)
    ]
    inputs["increments_tested"] = tested
    res_dps: float | None = None
    for i in range(len(sizes) - 1, -1, -1):
        if not qualifies[i]:
            break
        res_dps = sizes[i]
    # The decisions that fix the result (the increment found and the next smaller one tested)
    # must not be a matter of noise luck: each response there must lie at least
    # DECISION_SIGMAS standard errors from the 50 % threshold.
    i_res = len(sizes) if res_dps is None else sizes.index(res_dps)
    deciding = [i for i in (i_res - 1, i_res) if 0 <= i < len(sizes)]
    unclear = [
        (sizes[i], float(resp[j]), float(u_resp[j]))
        for i in deciding
        for j in np.flatnonzero(np.abs(size - sizes[i]) <= tol)
        if np.isfinite(u_resp[j])
        and abs(resp[j] - RESPONSE_THRESHOLD) < DECISION_SIGMAS * u_resp[j]
    ]
    inputs["decision_check"] = (
        f"responses at the deciding increments at least {DECISION_SIGMAS:g} standard errors "
        "from 50 % (white-noise standard error of the step means)"
        if np.any(np.isfinite(u_resp))
        else "not assessed: points file without per-step noise"
    )
    series = Series(
        name="resolution",
        columns={
            "t_s": starts,
            "increment_dps": dx,
            "output_change_dps": dy,
            "response": resp,
            "response_u": u_resp,
            "filtered_noise_dps": noise,
        },
        units={
            "t_s": "s" if t is not None else "row",
            "increment_dps": "deg/s",
            "output_change_dps": "deg/s",
            "response": "(deg/s)/(deg/s)",
            "response_u": "(deg/s)/(deg/s)",
            "filtered_noise_dps": "deg/s",
        },
        meta={"threshold": RESPONSE_THRESHOLD, "resolution_dps": res_dps},
    )
    if res_dps is None:
        reason = (
            f"the largest increment tested ({sizes[-1]:g} deg/s) did not move the output "
            "by more than 50 % of it"
        )
        return MethodAnalysis((_inconclusive(inputs, reason),), {"resolution": series})
    if unclear:
        d, r_, u_ = unclear[0]
        reason = (
            f"noise too large to decide: increment {d:g} deg/s gives a response of {r_:.2f} "
            f"+/- {u_:.2f} against the 50 % threshold; lengthen the steps or state a filter"
        )
        return MethodAnalysis((_inconclusive(inputs, reason),), {"resolution": series})
    inputs["out_resolution_dps"] = res_dps
    inputs["bounded_by_smallest_tested"] = bool(res_dps == sizes[0])
    below = sizes[i_res - 1] if i_res > 0 else 0.0
    u_grid = (res_dps - below) / math.sqrt(3.0)
    at_found = np.abs(size - res_dps) <= tol
    u_noise_all = u_resp[at_found] * size[at_found]
    u_noise = _max_or_none(u_noise_all)
    u_value: float | None = math.hypot(u_grid, u_noise or 0.0)
    inputs.update(
        uncertainty_kind="standard",
        uncertainty_method=RESOLUTION_U_METHOD
        + ("" if u_noise is not None else "; no step noise known (points file): u_grid only"),
        coverage_factor_k=COVERAGE_K,
        resolution_interval_dps=[below, res_dps],
        u_grid_dps=u_grid,
        u_noise_dps=u_noise,
    )
    value = res_dps
    if in_band_noise_dps is not None:
        value = max(res_dps, float(in_band_noise_dps))
        inputs["in_band_noise_dps"] = float(in_band_noise_dps)
        inputs["minimum_resolution"] = "max(Out,resolution, in-band noise rms) (5.6.3)"
        inputs["limited_by"] = "in-band noise" if in_band_noise_dps > res_dps else "increment"
        if in_band_noise_dps > res_dps:
            u_value = in_band_noise_u_dps
            inputs["uncertainty_method"] = "the in-band noise rms's own (5.4.5.1)"
    res = Result("resolution", "4.4.25", "5.6", value, "deg/s", uncertainty=u_value, inputs=inputs)
    return MethodAnalysis((res,), {"resolution": series})
