"""Cross axis sensitivity of IEC 62047-20 clause 5.2 (procedure 5.2.5, item 4.4.9).

A rate w is applied about each non-detection axis (x, then y) and the output of the
detection axis recorded. The text's (20..23) read "w_x = Out,x x SF" with SF used as
(deg/s) per output unit; with the scale factor a of 3.3 (output per deg/s) and the
zero-rate output (bias) removed (docs/standard-notes.md section 3):

    w_x = (Out,x - bias) / a,   Kx = w_x / w * 100 %   (and likewise Ky).

The module is pure (numpy only) and returns frozen dataclasses.
"""

from __future__ import annotations

import itertools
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
    output_units,
    time_axis,
)

#: Axis codes of the ``axis`` column (the codes the run-file parser stores: x = 0, y = 1,
#: z = 2). x and y are the non-detection axes of 5.2.5; rows about z are not used here.
AXIS_X = 0.0
AXIS_Y = 1.0
AXIS_Z = 2.0
_AXES = {"x": AXIS_X, "y": AXIS_Y}


def _steps(
    rate: np.ndarray, y: np.ndarray, axis: np.ndarray, t: np.ndarray | None, settle: float
) -> list[tuple[float, float, float, float, int]]:
    """(axis code, rate, mean out, standard error of the mean, n) per step, in time order.

    A step is a run of samples with one axis code and one rate; with no time axis (points
    file) every row is one step, already averaged (standard error unknown: nan).
    """
    if t is None:
        return [
            (float(axis[i]), float(rate[i]), float(y[i]), float("nan"), 1) for i in range(rate.size)
        ]
    edges = np.concatenate(([0], np.flatnonzero(np.diff(axis) != 0) + 1, [axis.size]))
    steps = []
    for lo, hi in itertools.pairwise(edges):
        for p in find_plateaus(rate[lo:hi], t_s=t[lo:hi], settle_time_s=settle, min_samples=1):
            seg = y[lo:hi][p.steady]
            sem = float(seg.std(ddof=1) / np.sqrt(seg.size)) if seg.size > 1 else float("nan")
            steps.append((float(axis[lo]), p.level, float(seg.mean()), sem, int(seg.size)))
    return steps


def _rest_bias(
    rest: list[tuple[float, float, float, float, int]],
) -> tuple[float, float, int] | None:
    """(bias, its standard error, steps) from one mounting's zero-rate steps; None if none."""
    if not rest:
        return None
    n_rest = np.array([s[4] for s in rest], dtype=float)
    b = float(np.dot(n_rest, [s[2] for s in rest]) / n_rest.sum())
    sems = np.array([s[3] for s in rest])
    u_b = float(np.sqrt(np.sum((n_rest * sems) ** 2)) / n_rest.sum())
    return b, u_b, len(rest)


def _inconclusive(key: str, inputs: dict[str, Any], reason: str) -> Result:
    """A cross-axis sensitivity (4.4.9, 5.2) the run cannot give, with the reason."""
    return Result(
        key, "4.4.9", "5.2", None, "%", inputs=inputs, status="inconclusive", reason=reason
    )


def analyze_cross_axis(
    *,
    rate_dps: np.ndarray | Sequence[float],
    out: np.ndarray | Sequence[float],
    axis: np.ndarray | Sequence[float],
    t_s: np.ndarray | Sequence[float] | None = None,
    vdd_v: np.ndarray | Sequence[float] | None = None,
    conditions: Conditions,
    device: Device,
    scale_factor: float | None = None,
    scale_factor_source: str | None = None,
    bias: float | None = None,
) -> MethodAnalysis:
    """Cross axis sensitivities Kx, Ky (IEC 62047-20 5.2.5, (20..23) with the erratum).

    The record is split into steps of one ``axis`` code and one rate (after
    ``conditions.settle_time_s``; without a time axis each row is a step). The DUT is
    switched off, remounted and switched on between the x and y measurements (5.2.5), so
    each mounting has its own zero-rate output (the bias repeatability of 5.3.3.4): the
    bias of an axis is the mean output of the zero-rate steps with that axis code, never
    one averaged over both mountings. Without such a step the ``bias`` argument is used;
    without either, an axis whose rates sum to zero (+w, -w) needs no bias (it cancels) and
    any other is inconclusive. For each of the x and y axes, with its non-zero steps
    (w_i, y_i):

        Kx = sum_i w_i (y_i - bias) / (a sum_i w_i^2) * 100 %

    the least-squares slope through the origin of w_x = (y - bias)/a over w, which is
    w_x / w for a single rate; a +w/-w pair cancels a bias error. The uncertainty combines
    the standard errors of the step means (white-noise assumption) and of the bias from
    the axis's own rest steps (a ``bias`` argument is taken as exact); none for a points
    file. Each result's ``inputs`` give the ``bias`` it used and its ``bias_source``.

    Parameters
    ----------
    rate_dps : rate applied about the axis of each sample, deg/s.
    out : output of the detection axis in ``device.output_unit``, same length.
    axis : axis code of each sample: 0 = x, 1 = y (2 = z rows are ignored).
    t_s : sample times in s (else ``conditions.sample_rate_hz``; neither: points file).
    vdd_v : measured supply (ratiometric normalisation (18)(19)).
    scale_factor : a in output units per deg/s (the DUT's measured sweep, or meta); falls
        back to ``device.scale_factor``; required for V or LSB output.
    scale_factor_source : where ``scale_factor`` came from (recorded).
    bias : zero-rate output in output units, used for an axis with no rest step of its own.

    Returns
    -------
    MethodAnalysis with ``cross_axis_kx``, ``cross_axis_ky`` (4.4.9, 5.2, %, signed) and
    ``cross_axis_max`` = max(|Kx|, |Ky|) (an extension key), and the ``cross_axis`` series.

    Raises
    ------
    ValueError naming a bad column, an axis code other than 0, 1, 2, a missing
    ``scale_factor`` (V or LSB output) or a missing ``bias`` (no rest step in the run).
    """
    rate = as_column("rate_dps", rate_dps)
    y = as_column("out", out, rate.size)
    ax = as_column("axis", axis, rate.size)
    bad = np.flatnonzero(~np.isin(ax, (AXIS_X, AXIS_Y, AXIS_Z)))
    if bad.size:
        raise ValueError(
            f"axis codes must be 0 (x), 1 (y) or 2 (z); sample {int(bad[0])} is {ax[bad[0]]}"
        )
    a, a_src = conversion_scale_factor(device, scale_factor, scale_factor_source)
    y, norm = normalise_ratiometric(y, vdd_v, conditions=conditions, device=device)
    t = time_axis(rate.size, t_s, conditions)
    settle = conditions.settle_time_s or 0.0
    steps = _steps(rate, y, ax, t, settle)
    if bias is not None and not np.isfinite(bias):
        raise ValueError(f"bias must be finite, got {bias}")
    own = {
        name: _rest_bias([s for s in steps if s[0] == code and s[1] == 0])
        for name, code in _AXES.items()
    }
    if all(v is None for v in own.values()) and bias is None:
        raise ValueError(
            "bias is required: the run has no zero-rate step to take the zero-rate output from"
        )
    sf_unit, out_unit = output_units(device)
    common: dict[str, Any] = {
        **norm,
        "formula": "K = sum w_i (y_i - bias) / (a sum w_i^2), w_x = (Out,x - bias)/a (20..23)",
        "scale_factor": a,
        "scale_factor_unit": sf_unit,
        "scale_factor_source": a_src,
        "settle_time_s": float(settle),
        "uncertainty_kind": "standard errors of the step means, white-noise assumption",
    }
    results: list[Result] = []
    ks: dict[str, tuple[float, float | None]] = {}
    biases: dict[str, float] = {}
    for name, code in _AXES.items():
        pts = [s for s in steps if s[0] == code and s[1] != 0]
        key = f"cross_axis_k{name}"
        if not pts:
            results.append(
                _inconclusive(
                    key,
                    common,
                    f"the run has no non-zero rate about the {name} axis (axis code {code:g})",
                )
            )
            continue
        w = np.array([s[1] for s in pts])
        ym = np.array([s[2] for s in pts])
        se = np.array([s[3] for s in pts])
        ssw = float(np.dot(w, w))
        rest_b = own[name]
        if rest_b is not None:
            b, u_b, n_rest = rest_b
            b_src = f"mean output of the {name} mounting's own {n_rest} zero-rate step(s)"
        elif bias is not None:
            b, u_b, b_src = float(bias), 0.0, "bias argument (taken as exact)"
        elif abs(float(w.sum())) <= 1e-12 * float(np.abs(w).sum()):
            b, u_b = 0.0, 0.0
            b_src = "none needed: the rates about this axis sum to zero, the bias cancels"
        else:
            results.append(
                _inconclusive(
                    key,
                    common,
                    f"no zero-rate step about the {name} axis: its mounting's own zero-rate "
                    "output is needed (the DUT is remounted between the axes, 5.2.5) and "
                    "its rates do not cancel a bias",
                )
            )
            continue
        biases[name] = b
        k = float(np.dot(w, ym - b) / (a * ssw) * 100.0)
        u2 = (np.dot(w**2, se**2) + (w.sum() * u_b) ** 2) / (a * ssw) ** 2
        u = float(np.sqrt(u2) * 100.0) if np.isfinite(u2) else None
        ks[name] = (k, u)
        results.append(
            Result(
                key,
                "4.4.9",
                "5.2",
                k,
                "%",
                uncertainty=u,
                inputs={
                    **common,
                    "bias": b,
                    "bias_source": b_src,
                    "rates_dps": [float(v) for v in w],
                    "n_steps": len(pts),
                },
            )
        )
    if len(ks) == 2:
        worst = max(ks, key=lambda n: abs(ks[n][0]))
        results.append(
            Result(
                "cross_axis_max",
                "4.4.9",
                "5.2",
                abs(ks[worst][0]),
                "%",
                uncertainty=ks[worst][1],
                inputs={
                    **common,
                    "formula": "max(|Kx|, |Ky|)",
                    "axis": worst,
                    "bias": biases[worst],
                },
            )
        )
    else:
        results.append(
            Result(
                "cross_axis_max",
                "4.4.9",
                "5.2",
                None,
                "%",
                inputs=common,
                status="inconclusive",
                reason="max(|Kx|, |Ky|) needs both Kx and Ky",
            )
        )
    used = [s for s in steps if s[0] in (AXIS_X, AXIS_Y)]
    cols = np.array([(s[0], s[1], s[2], s[3]) for s in used], dtype=float).reshape(-1, 4)
    b_of = np.array([biases.get("x" if c == AXIS_X else "y", np.nan) for c in cols[:, 0]])
    w_equiv = (cols[:, 2] - b_of) / a
    with np.errstate(divide="ignore", invalid="ignore"):
        k_pts = np.where(cols[:, 1] != 0, w_equiv / cols[:, 1] * 100.0, np.nan)
    series = Series(
        name="cross_axis",
        columns={
            "axis_code": cols[:, 0],
            "rate_dps": cols[:, 1],
            "out_mean": cols[:, 2],
            "rate_equiv_dps": w_equiv,
            "k_pct": k_pts,
        },
        units={
            "axis_code": "0=x, 1=y",
            "rate_dps": "deg/s",
            "out_mean": out_unit,
            "rate_equiv_dps": "deg/s",
            "k_pct": "%",
        },
        meta={"bias": biases, "scale_factor": a, "bias_per": "mounting (axis)"},
    )
    return MethodAnalysis(tuple(results), {"cross_axis": series})
