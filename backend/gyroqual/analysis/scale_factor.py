"""Scale factor family of IEC 62047-20 clause 5.1 (rate sweep 5.1.4.1, rate hold 5.1.4.2).

Per run:

- :func:`analyze_rate_sweep` (5.1.4.1): step means of the sweep, least-squares scale factor
  and offset (1)(2), linearity errors (8)(9), full scale, CW and CCW scale factors and the
  symmetry error (5.1.3.8, (17)), initial scale factor variation (3).
- :func:`analyze_rate_hold` (5.1.4.2): scale factor stability (10)(11) at each held rate.

Per DUT, from several runs' scale factors:

- :func:`scale_factor_over_temperature` (5.1.3.3 (4), 5.1.3.4 (6)),
- :func:`scale_factor_ratiometric` (5.1.3.5 (7)).

Outputs are in the device's own unit (V, LSB or deg/s, :class:`Device.output_unit`); a
ratiometric device's raw output is normalised to VBASE first, (18)(19). The module is pure
(numpy only) and returns frozen dataclasses.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from gyroqual.analysis._fit import LineFit, fit_line
from gyroqual.analysis._segments import find_plateaus
from gyroqual.analysis._window_mean import ALLAN_METHOD, _mean_u
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series, Unit

#: Minimum number of sweep points for the least-squares line (2n+1 with n >= 1).
MIN_SWEEP_POINTS = 3
#: Minimum number of points on one side (CW: x > 0, CCW: x < 0) for a line with its own
#: intercept (5.1.3.8): two points fix a line, so no fewer.
MIN_SIDE_POINTS = 2
#: 5.1.3.1: n rate steps each side of rest, "preferably n >= 5".
PREFERRED_SIDE_STEPS = 5

Layout = Literal["series", "points"]


@dataclass(frozen=True)
class MethodAnalysis:
    """What one run-kind entry point returns: its results and its plot series."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


@dataclass(frozen=True)
class SweepPoints:
    """Step means of a rate sweep (5.1.4.1): one entry per step, in time order.

    ``out_mean`` is y_i in the output unit (normalised to VBASE for a ratiometric device),
    ``out_std`` the sample standard deviation over the steady part (``nan`` for a points
    file or a single sample), ``n`` the number of samples averaged, ``out_u`` the standard
    uncertainty of each y_i from the step's own noise (the Allan deviation at the step's
    averaging time, IEEE 952 C; ``nan`` for a points file).
    """

    rate_dps: np.ndarray
    out_mean: np.ndarray
    out_std: np.ndarray
    n: np.ndarray
    layout: Layout
    inputs: Mapping[str, Any]
    out_u: np.ndarray | None = None


# --------------------------------------------------------------------------- helpers
# (shared with cross_axis and resolution of this package)


def as_column(
    name: str, values: np.ndarray | Sequence[float] | None, size: int | None = None
) -> np.ndarray:
    """A finite 1-D float column, ``ValueError`` naming ``name`` (and the sample) if not."""
    if values is None:
        raise ValueError(f"{name} is required")
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} is empty")
    if size is not None and arr.size != size:
        raise ValueError(f"{name} has {arr.size} samples, expected {size} (as rate_dps)")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name} must be finite; sample {int(bad[0])} is {arr[bad[0]]}")
    return arr


def output_units(device: Device) -> tuple[Unit, Unit]:
    """(scale factor unit, output unit) for the device's output unit (4.4.2, 4.4.10)."""
    if device.output_unit == "V":
        return "V/(deg/s)", "V"
    if device.output_unit == "LSB":
        return "LSB/(deg/s)", "LSB"
    return "(deg/s)/(deg/s)", "deg/s"


def conversion_scale_factor(
    device: Device, scale_factor: float | None, scale_factor_source: str | None
) -> tuple[float, str]:
    """The scale factor that converts output to deg/s, and where it came from.

    An explicit ``scale_factor`` wins, then ``device.scale_factor``; an output already in
    deg/s uses 1 (deg/s)/(deg/s) when neither is given. A V or LSB output without a scale
    factor raises ``ValueError`` naming ``scale_factor``: it is never guessed.
    """
    if scale_factor is not None:
        if not np.isfinite(scale_factor) or scale_factor == 0:
            raise ValueError(f"scale_factor must be finite and non-zero, got {scale_factor}")
        return float(scale_factor), scale_factor_source or "argument"
    if device.scale_factor is not None:
        return float(device.scale_factor), device.scale_factor_source or "device"
    if device.output_unit == "dps":
        return 1.0, "unity: output already in deg/s"
    raise ValueError(
        f"scale_factor is required to convert {device.output_unit} output to deg/s "
        "(pass the DUT's measured scale factor or set device.scale_factor); it is never guessed"
    )


def time_axis(
    n: int, t_s: np.ndarray | Sequence[float] | None, conditions: Conditions
) -> np.ndarray | None:
    """Sample times: ``t_s`` if given, else ``arange(n) / conditions.sample_rate_hz``, else None."""
    if t_s is not None:
        t = as_column("t_s", t_s, n)
        if n > 1 and not np.all(np.diff(t) > 0):
            bad = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise ValueError(f"t_s must increase strictly; sample {bad} does not")
        return t
    if conditions.sample_rate_hz is not None:
        return np.arange(n, dtype=float) / conditions.sample_rate_hz
    return None


def normalise_ratiometric(
    out: np.ndarray,
    vdd_v: np.ndarray | Sequence[float] | None,
    *,
    conditions: Conditions,
    device: Device,
) -> tuple[np.ndarray, dict[str, Any]]:
    """Ratiometric normalisation (18)(19): y = yRAW * VBASE / Vsupply, per sample.

    Applied only when ``device.ratiometric``; VBASE is ``conditions.v_base_v`` (else
    ``conditions.nominal_supply_v``). Returns the output and a record for ``inputs``. A
    ratiometric device without a measured supply is left raw and the record says so.
    """
    if not device.ratiometric:
        return out, {"ratiometric_normalisation": "not applied (device is not ratiometric)"}
    if vdd_v is None:
        return out, {
            "ratiometric_normalisation": "not applied: the run has no vdd column (5.1.4.1 c)"
        }
    vdd = as_column("vdd_v", vdd_v, out.size)
    if np.any(vdd <= 0):
        bad = int(np.flatnonzero(vdd <= 0)[0])
        raise ValueError(f"vdd_v must be > 0; sample {bad} is {vdd[bad]}")
    v_base = conditions.v_base_v if conditions.v_base_v is not None else conditions.nominal_supply_v
    if v_base is None:
        raise ValueError(
            "conditions.v_base_v is required to normalise a ratiometric output (18)(19)"
        )
    return out * (v_base / vdd), {
        "ratiometric_normalisation": "y = yRAW * VBASE / Vsupply (18)(19)",
        "v_base_v": float(v_base),
        "vdd_mean_v": float(vdd.mean()),
    }


def _jsonable(values: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float)]


def _se(value: float) -> float | None:
    return float(value) if np.isfinite(value) else None


# --------------------------------------------------------------------------- 5.1.4.1 sweep


def sweep_points(
    *,
    rate_dps: np.ndarray | Sequence[float],
    out: np.ndarray | Sequence[float],
    t_s: np.ndarray | Sequence[float] | None = None,
    vdd_v: np.ndarray | Sequence[float] | None = None,
    conditions: Conditions,
    device: Device,
) -> SweepPoints:
    """Step means y_i of a rate sweep (IEC 62047-20 5.1.4.1).

    A time series (``t_s`` given, or ``conditions.sample_rate_hz``) is split into steps of
    constant ``rate_dps`` (plateau finder), ``conditions.settle_time_s`` is dropped from the
    start of each step and the rest averaged. Without a time axis the input is a points file:
    each row is one step, averaged already. A ratiometric device's output is normalised to
    VBASE per sample first, (18)(19).

    Parameters
    ----------
    rate_dps : applied rate in deg/s (CW positive), per sample or per step.
    out : device output in its unit (V, LSB or deg/s), same length.
    t_s : sample times in s (time series only).
    vdd_v : measured supply voltage in V, same length (ratiometric normalisation).
    conditions, device : the run's conditions (settle time, VBASE) and device facts.

    Raises
    ------
    ValueError naming the column that is empty, not finite or of another length, or a
    missing VBASE for a ratiometric normalisation.
    """
    rate = as_column("rate_dps", rate_dps)
    y = as_column("out", out, rate.size)
    y, norm = normalise_ratiometric(y, vdd_v, conditions=conditions, device=device)
    t = time_axis(rate.size, t_s, conditions)
    settle = conditions.settle_time_s or 0.0
    if t is None:
        return SweepPoints(
            rate_dps=rate,
            out_mean=y,
            out_std=np.full(rate.size, np.nan),
            n=np.ones(rate.size, dtype=int),
            layout="points",
            inputs={**norm, "layout": "points file: one row per step"},
        )
    plateaus = find_plateaus(rate, t_s=t, settle_time_s=settle, min_samples=1)
    means = np.array([y[p.steady].mean() for p in plateaus])
    stds = np.array([y[p.steady].std(ddof=1) if p.n_steady > 1 else np.nan for p in plateaus])
    step_u = [_mean_u(y[p.steady])[1] for p in plateaus]
    us = np.array([np.nan if u is None else u for u in step_u], dtype=float)
    return SweepPoints(
        rate_dps=np.array([p.level for p in plateaus]),
        out_mean=means,
        out_std=stds,
        n=np.array([p.n_steady for p in plateaus], dtype=int),
        out_u=us,
        layout="series",
        inputs={
            **norm,
            "layout": "time series split into steps of the rate column",
            "settle_time_s": float(settle),
            "steps_found": len(plateaus),
        },
    )


#: Coverage factor of a judged result's expanded uncertainty (GUM 6.3: U = k u, k = 2).
COVERAGE_K = 2.0
STEP_U_METHOD = "each step mean's u from its own noise: " + ALLAN_METHOD


def _u_mean_of(u: np.ndarray) -> float:
    """Standard uncertainty of the mean of independent step means with uncertainties ``u``."""
    return float(np.sqrt(np.sum(u**2)) / u.size)


def _linearity_u(
    x: np.ndarray,
    u_y: np.ndarray,
    worst: int,
    lin_worst_pct: float,
    fs: float,
    u_fs: float | None,
) -> tuple[float | None, dict[str, Any]]:
    """Standard uncertainty of the worst linearity error (8)(9), GUM propagation.

    The residual e_w = y_w - (a x_w + b) of the OLS line is linear in the step means: with
    the hat matrix H of the line, e = (I - H) y, so u(e_w)^2 = sum_j (I - H)_wj^2 u(y_j)^2
    (the step means independent). The relative error of FullScale adds in quadrature:
    u(L)^2 = (100 u(e_w) / |FS|)^2 + (L u(FS) / FS)^2. The maximum over the points is not
    corrected for the selection (the worst point's u is stated). None for a points file.
    """
    if u_fs is None or not np.all(np.isfinite(u_y)):
        return None, {}
    xc = x - x.mean()
    hat = 1.0 / x.size + np.outer(xc, xc)[worst] / float(np.sum(xc**2))
    row = -hat
    row[worst] += 1.0
    u_e = float(np.sqrt(np.sum(row**2 * u_y**2)))
    u = float(np.hypot(100.0 * u_e / abs(fs), lin_worst_pct * u_fs / fs))
    return _se(u), {
        "uncertainty_kind": "standard",
        "uncertainty_method": "GUM propagation through the OLS residual of the worst point "
        "(hat matrix, step means independent) and FullScale; " + STEP_U_METHOD,
        "coverage_factor_k": COVERAGE_K,
    }


def _side_fit(x: np.ndarray, y: np.ndarray, side: Literal["cw", "ccw"]) -> LineFit | str:
    mask = x > 0 if side == "cw" else x < 0
    name = "CW (x > 0)" if side == "cw" else "CCW (x < 0)"
    k = int(np.count_nonzero(mask))
    if k < MIN_SIDE_POINTS or np.ptp(x[mask]) == 0:
        return (
            f"{name} line needs at least {MIN_SIDE_POINTS} points at different rates, "
            f"the sweep has {k}"
        )
    return fit_line(x[mask], y[mask])


def fit_sweep(points: SweepPoints, *, conditions: Conditions, device: Device) -> MethodAnalysis:
    """Results of a rate sweep from its step means (IEC 62047-20 5.1.3.1 to 5.1.3.8).

    - ``scale_factor`` (4.4.2, 5.1.3.1): slope aBASE of the OLS line (1)(2) over all 2n+1
      points; uncertainty = its standard error.
    - ``offset`` (4.4.2, 5.1.3.1): intercept bBASE, output unit; uncertainty = standard error.
    - ``full_scale`` (5.1.3.6 (9)): y(2n+1) - y(1), mean output at the largest rate minus mean
      output at the smallest (CCW-most) rate.
    - ``linearity_error_max`` (4.4.6, 5.1.3.6 (8)): worst |y_i - (a x_i + b)| / |FullScale|
      in %; per-point errors in the ``sweep`` series.
    - ``scale_factor_cw`` / ``scale_factor_ccw`` (5.1.3.8, (13..16) restated): slopes of
      separate OLS lines through the x > 0 and the x < 0 points, each with its own intercept,
      rest point excluded.
    - ``symmetry_error`` (4.4.8, 5.1.3.8 (17)): (aCW - aCCW) / aTYP in %, aTYP =
      ``device.nominal_scale_factor``.
    - ``initial_scale_factor_variation`` (4.4.3, 5.1.3.2 (3)): (aBASE - aTYP) / aTYP in %.

    Fewer than :data:`MIN_SWEEP_POINTS` points, or all at one rate, make every result
    inconclusive; missing CW or CCW points, or a missing aTYP, make the results that need
    them inconclusive, each with its reason.
    """
    sf_unit, out_unit = output_units(device)
    x, y = points.rate_dps, points.out_mean
    n_pts = int(x.size)
    a_typ = device.nominal_scale_factor
    n_cw, n_ccw = int(np.unique(x[x > 0]).size), int(np.unique(x[x < 0]).size)
    common: dict[str, Any] = {
        **points.inputs,
        "n_points": n_pts,
        "rates_dps": _jsonable(x),
        "steps_cw": n_cw,
        "steps_ccw": n_ccw,
        # 5.1.3.1: n steps each side, preferably n >= 5 (a recommendation: stated, not judged)
        "steps_as_5_1_3_1": n_cw >= PREFERRED_SIDE_STEPS and n_ccw >= PREFERRED_SIDE_STEPS,
        "t_base_degc": conditions.t_base_degc,
        "v_base_v": points.inputs.get("v_base_v", conditions.v_base_v),
    }

    def bad(key: str, item: str, clause: str, unit: Unit, reason: str) -> Result:
        return Result(
            key, item, clause, None, unit, inputs=common, status="inconclusive", reason=reason
        )

    specs: tuple[tuple[str, str, str, Unit], ...] = (
        ("scale_factor", "4.4.2", "5.1.3.1", sf_unit),
        ("offset", "4.4.2", "5.1.3.1", out_unit),
        ("full_scale", "4.4.6", "5.1.3.6", out_unit),
        ("linearity_error_max", "4.4.6", "5.1.3.6", "%"),
        ("scale_factor_cw", "4.4.8", "5.1.3.8", sf_unit),
        ("scale_factor_ccw", "4.4.8", "5.1.3.8", sf_unit),
        ("symmetry_error", "4.4.8", "5.1.3.8", "%"),
        ("initial_scale_factor_variation", "4.4.3", "5.1.3.2", "%"),
    )
    reason = None
    if n_pts < MIN_SWEEP_POINTS:
        reason = f"the sweep has {n_pts} step(s); the least-squares line (1)(2) needs at least {MIN_SWEEP_POINTS}"
    elif np.ptp(x) == 0:
        reason = "every step of the sweep is at the same rate; no slope can be fitted"
    if reason is not None:
        return MethodAnalysis(tuple(bad(k, i, c, u, reason) for k, i, c, u in specs))

    fit = fit_line(x, y)
    a, b = fit.slope, fit.intercept
    fs = float(y[x == x.max()].mean() - y[x == x.min()].mean())
    fit_inputs = {
        **common,
        "fit": "ordinary least squares over all points (1)(2)",
        "dof": fit.dof,
        "r2": _se(fit.r2),
    }
    u_y = points.out_u if points.out_u is not None else np.full(n_pts, np.nan)
    sf_inputs = dict(fit_inputs)
    if np.all(np.isfinite(u_y)):
        # The slope's standard error above holds the lack of fit (the device's nonlinearity,
        # the same in every sweep of it); the step noise alone, propagated through the OLS
        # slope sum (x_i - xbar) y_i / Sxx, is what differs between two sweeps, so ratios of
        # sweeps (5.1.3.3, 5.1.3.5) use it.
        xc = x - x.mean()
        sf_inputs["slope_u_step_noise"] = _se(
            float(np.sqrt(np.sum(xc**2 * u_y**2)) / np.sum(xc**2))
        )
        sf_inputs["slope_u_step_noise_method"] = STEP_U_METHOD
    results: list[Result] = [
        Result(
            "scale_factor",
            "4.4.2",
            "5.1.3.1",
            a,
            sf_unit,
            uncertainty=_se(fit.slope_se),
            inputs=sf_inputs,
        ),
        Result(
            "offset",
            "4.4.2",
            "5.1.3.1",
            b,
            out_unit,
            uncertainty=_se(fit.intercept_se),
            inputs=fit_inputs,
        ),
    ]
    fs_inputs = {
        **common,
        "formula": "FullScale = y(2n+1) - y(1) (9)",
        "x_max_dps": float(x.max()),
        "x_min_dps": float(x.min()),
    }
    u_fs: float | None = None
    if np.all(np.isfinite(u_y)):
        u_fs = _se(
            float(
                np.hypot(
                    _u_mean_of(u_y[x == x.max()]),
                    _u_mean_of(u_y[x == x.min()]),
                )
            )
        )
        fs_inputs.update(
            uncertainty_kind="standard",
            uncertainty_method="u(y(2n+1)) and u(y(1)) in quadrature; " + STEP_U_METHOD,
            coverage_factor_k=COVERAGE_K,
        )
    results.append(
        Result("full_scale", "4.4.6", "5.1.3.6", fs, out_unit, uncertainty=u_fs, inputs=fs_inputs)
    )
    if fs == 0:
        lin = np.full(n_pts, np.nan)
        results.append(
            bad(
                "linearity_error_max",
                "4.4.6",
                "5.1.3.6",
                "%",
                "FullScale is 0: the output does not change over the sweep",
            )
        )
    else:
        lin = fit.residuals / abs(fs) * 100.0
        worst = int(np.argmax(np.abs(lin)))
        u_lin, lin_u_inputs = _linearity_u(x, u_y, worst, float(lin[worst]), fs, u_fs)
        results.append(
            Result(
                "linearity_error_max",
                "4.4.6",
                "5.1.3.6",
                float(abs(lin[worst])),
                "%",
                uncertainty=u_lin,
                inputs={
                    **fit_inputs,
                    **lin_u_inputs,
                    "formula": "max_i |y_i - (aBASE x_i + bBASE)| / |FullScale| (8)(9)",
                    "full_scale": fs,
                    "worst_rate_dps": float(x[worst]),
                    "worst_signed_pct": float(lin[worst]),
                },
            )
        )

    sides: dict[str, LineFit | str] = {"cw": _side_fit(x, y, "cw"), "ccw": _side_fit(x, y, "ccw")}
    side_meta: dict[str, Any] = {}
    for side, sfit in sides.items():
        key = f"scale_factor_{side}"
        if isinstance(sfit, str):
            results.append(bad(key, "4.4.8", "5.1.3.8", sf_unit, sfit))
            side_meta[side] = None
            continue
        results.append(
            Result(
                key,
                "4.4.8",
                "5.1.3.8",
                sfit.slope,
                sf_unit,
                uncertainty=_se(sfit.slope_se),
                inputs={
                    **common,
                    "fit": f"OLS over the {'x > 0' if side == 'cw' else 'x < 0'} points with own intercept, rest excluded (5.1.3.8)",
                    "n_side_points": sfit.n,
                    "intercept": sfit.intercept,
                },
            )
        )
        side_meta[side] = {"slope": sfit.slope, "intercept": sfit.intercept}

    cw, ccw = sides["cw"], sides["ccw"]
    if a_typ is None:
        results.append(
            bad(
                "symmetry_error",
                "4.4.8",
                "5.1.3.8",
                "%",
                "needs aTYP: device.nominal_scale_factor is not set",
            )
        )
    elif isinstance(cw, str) or isinstance(ccw, str):
        why = cw if isinstance(cw, str) else ccw
        results.append(bad("symmetry_error", "4.4.8", "5.1.3.8", "%", str(why)))
    else:
        u = np.hypot(cw.slope_se, ccw.slope_se) / abs(a_typ) * 100.0
        results.append(
            Result(
                "symmetry_error",
                "4.4.8",
                "5.1.3.8",
                (cw.slope - ccw.slope) / a_typ * 100.0,
                "%",
                uncertainty=_se(u),
                inputs={
                    **common,
                    "formula": "(aCW - aCCW) / aTYP (17)",
                    "a_cw": cw.slope,
                    "a_ccw": ccw.slope,
                    "a_typ": float(a_typ),
                },
            )
        )
    if a_typ is None:
        results.append(
            bad(
                "initial_scale_factor_variation",
                "4.4.3",
                "5.1.3.2",
                "%",
                "needs aTYP: device.nominal_scale_factor is not set",
            )
        )
    else:
        results.append(
            Result(
                "initial_scale_factor_variation",
                "4.4.3",
                "5.1.3.2",
                (a - a_typ) / a_typ * 100.0,
                "%",
                uncertainty=_se(fit.slope_se / abs(a_typ) * 100.0),
                inputs={
                    **common,
                    "formula": "(aBASE - aTYP) / aTYP (3)",
                    "a_base": a,
                    "a_typ": float(a_typ),
                },
            )
        )

    series = Series(
        name="sweep",
        columns={
            "rate_dps": x,
            "out_mean": y,
            "out_std": points.out_std,
            "n": points.n.astype(float),
            "fit": fit.predict(x),
            "linearity_error_pct": lin,
        },
        units={
            "rate_dps": "deg/s",
            "out_mean": out_unit,
            "out_std": out_unit,
            "n": "-",
            "fit": out_unit,
            "linearity_error_pct": "% of full scale",
        },
        meta={
            "scale_factor": a,
            "offset": b,
            "full_scale": fs,
            "cw": side_meta["cw"],
            "ccw": side_meta["ccw"],
        },
    )
    return MethodAnalysis(tuple(results), {"sweep": series})


def analyze_rate_sweep(
    *,
    rate_dps: np.ndarray | Sequence[float],
    out: np.ndarray | Sequence[float],
    t_s: np.ndarray | Sequence[float] | None = None,
    vdd_v: np.ndarray | Sequence[float] | None = None,
    conditions: Conditions,
    device: Device,
) -> MethodAnalysis:
    """Rate sweep run (IEC 62047-20 5.1.4.1): :func:`sweep_points` then :func:`fit_sweep`.

    Parameters
    ----------
    rate_dps : applied rate in deg/s (CW positive): per sample (with ``t_s`` or
        ``conditions.sample_rate_hz``) or per step (points file, no time axis).
    out : output in ``device.output_unit``, same length.
    t_s : sample times in s.
    vdd_v : measured supply in V (normalisation (18)(19) of a ratiometric device).
    conditions : ``settle_time_s``, ``v_base_v``, ``t_base_degc`` are used.
    device : ``output_unit``, ``nominal_scale_factor`` (aTYP), ``ratiometric``.

    Returns
    -------
    MethodAnalysis with the results of :func:`fit_sweep` and the ``sweep`` series
    (rate_dps, out_mean, out_std, n, fit, linearity_error_pct; meta holds the CW/CCW lines).

    Raises
    ------
    ValueError naming a column that is empty, not finite or of another length.
    """
    points = sweep_points(
        rate_dps=rate_dps, out=out, t_s=t_s, vdd_v=vdd_v, conditions=conditions, device=device
    )
    return fit_sweep(points, conditions=conditions, device=device)


# --------------------------------------------------------------------------- 5.1.4.2 hold

#: The largest number of y_ij samples the ``hold_trace`` series keeps (decimated beyond).
MAX_TRACE_POINTS = 2000


def _device_full_scale(device: Device) -> tuple[float | None, str]:
    """FullScale from the device: 2 * measurement range * scale factor (output units)."""
    if device.measurement_range_dps is None:
        return None, "device.measurement_range_dps is not set"
    if device.scale_factor is not None:
        a, src = float(device.scale_factor), device.scale_factor_source or "device"
    elif device.output_unit == "dps":
        a, src = 1.0, "unity: output in deg/s"
    else:
        return None, "device.scale_factor is not set"
    return 2.0 * device.measurement_range_dps * abs(a), (
        f"2 * measurement_range_dps ({device.measurement_range_dps}) * scale_factor ({a}, {src})"
    )


def analyze_rate_hold(
    *,
    rate_dps: np.ndarray | Sequence[float],
    out: np.ndarray | Sequence[float],
    t_s: np.ndarray | Sequence[float] | None = None,
    vdd_v: np.ndarray | Sequence[float] | None = None,
    conditions: Conditions,
    device: Device,
    full_scale: float | None = None,
    full_scale_source: str | None = None,
) -> MethodAnalysis:
    """Scale factor stability at each held rate (IEC 62047-20 5.1.4.2, 5.1.3.7 (10)(11)).

    The record is split into plateaus of constant ``rate_dps``; rest plateaus (x = 0) are
    skipped (the stability is measured "not at rest"). On each held rate x_i, after
    ``conditions.settle_time_s``, the samples y_ij are taken at interval r
    (``conditions.stability_sample_interval_s``: each y_ij is the mean output over one
    interval r; without r the raw samples are used) and the first s of them
    (``conditions.stability_samples``; all without s). Then

        delta_i = sqrt( (1/s) sum_j (y_ij - mean_i)^2 ) / |FullScale| * 100  [%]

    Parameters
    ----------
    rate_dps, out, t_s, vdd_v : columns as for :func:`analyze_rate_sweep`; a time axis is
        needed (``t_s`` or ``conditions.sample_rate_hz``).
    full_scale : FullScale in output units (from the DUT's sweep, (9)); when absent,
        2 * ``device.measurement_range_dps`` * ``device.scale_factor``.
    full_scale_source : where ``full_scale`` came from (recorded in inputs).

    Returns
    -------
    MethodAnalysis with one ``scale_factor_stability`` result per held rate (qualifier
    ``"x=100 deg/s"``; uncertainty delta / sqrt(2 (s - 1)), the standard error of an rms
    from s independent samples), the ``hold`` series (one row per held rate) and the
    ``hold_trace`` series (the samples y_ij over time as deviations from their hold's mean,
    in output units and in % of FullScale; at most ``MAX_TRACE_POINTS``).

    Raises
    ------
    ValueError naming a bad column, a missing time axis, or a non-finite ``full_scale``.
    """
    rate = as_column("rate_dps", rate_dps)
    y = as_column("out", out, rate.size)
    y, norm = normalise_ratiometric(y, vdd_v, conditions=conditions, device=device)
    t = time_axis(rate.size, t_s, conditions)
    if t is None:
        raise ValueError("t_s is required for a rate hold (or conditions.sample_rate_hz)")
    if full_scale is not None:
        if not np.isfinite(full_scale) or full_scale == 0:
            raise ValueError(f"full_scale must be finite and non-zero, got {full_scale}")
        fs: float | None = abs(float(full_scale))
        fs_src = full_scale_source or "argument"
    else:
        fs, fs_src = _device_full_scale(device)
    settle = conditions.settle_time_s or 0.0
    r = conditions.stability_sample_interval_s
    s = conditions.stability_samples
    dt = float(np.median(np.diff(t))) if t.size > 1 else float("nan")
    k = max(1, round(r / dt)) if r is not None and np.isfinite(dt) else 1
    common: dict[str, Any] = {
        **norm,
        "formula": "sqrt(mean_j (y_ij - mean_i)^2) / |FullScale| (10)(11)",
        "full_scale": fs,
        "full_scale_source": fs_src,
        "settle_time_s": float(settle),
        "r_s": float(r) if r is not None else None,
        "r_used_s": float(k * dt) if np.isfinite(dt) else None,
        "y_ij": f"mean of each interval r ({k} samples)" if k > 1 else "raw samples",
        "s": s,
    }
    plateaus = [
        p for p in find_plateaus(rate, t_s=t, settle_time_s=settle, min_samples=1) if p.level != 0
    ]
    _, out_unit = output_units(device)
    if not plateaus:
        res = Result(
            "scale_factor_stability",
            "4.4.7",
            "5.1.3.7",
            None,
            "%",
            inputs=common,
            status="inconclusive",
            reason="the record holds no rate other than rest (x = 0)",
        )
        return MethodAnalysis((res,))
    results: list[Result] = []
    rows: list[tuple[float, float, float, float, int]] = []
    trace: list[np.ndarray] = []
    seen: dict[str, int] = {}
    for p in plateaus:
        seg = y[p.steady]
        nblk = seg.size // k
        yij = seg[: nblk * k].reshape(nblk, k).mean(axis=1)
        tij = t[p.steady][: nblk * k].reshape(nblk, k).mean(axis=1)
        if s is not None:
            yij, tij = yij[:s], tij[:s]
        if yij.size:
            dev = yij - yij.mean()
            pct = dev / fs * 100.0 if fs else np.full(dev.size, np.nan)
            trace.append(np.column_stack([tij, np.full(dev.size, p.level), dev, pct]))
        qual = f"x={p.level:g} deg/s"
        seen[qual] = seen.get(qual, 0) + 1
        if seen[qual] > 1:
            qual = f"{qual} #{seen[qual]}"
        inputs = {
            **common,
            "rate_dps": p.level,
            "n_samples": int(yij.size),
            "t_start_s": float(t[p.settled_start]),
        }
        rms = float(np.sqrt(np.mean((yij - yij.mean()) ** 2))) if yij.size else float("nan")
        reason = None
        if s is not None and yij.size < s:
            reason = f"only {yij.size} of s = {s} samples at r fit in the steady part of the hold at {p.level:g} deg/s"
        elif yij.size < 2:
            reason = f"the hold at {p.level:g} deg/s has {yij.size} sample(s) after settling; at least 2 are needed"
        elif fs is None:
            reason = f"FullScale unknown: pass full_scale (from the sweep) or set the device facts ({fs_src})"
        if reason is not None:
            results.append(
                Result(
                    "scale_factor_stability",
                    "4.4.7",
                    "5.1.3.7",
                    None,
                    "%",
                    inputs=inputs,
                    status="inconclusive",
                    reason=reason,
                    qualifier=qual,
                )
            )
            rows.append((p.level, float(seg.mean()), rms, float("nan"), int(yij.size)))
            continue
        assert fs is not None
        delta = rms / fs * 100.0
        results.append(
            Result(
                "scale_factor_stability",
                "4.4.7",
                "5.1.3.7",
                delta,
                "%",
                uncertainty=delta / np.sqrt(2.0 * (yij.size - 1)),
                inputs={
                    **inputs,
                    "uncertainty_kind": "standard error of an rms of independent samples",
                },
                qualifier=qual,
            )
        )
        rows.append((p.level, float(yij.mean()), rms, delta, int(yij.size)))
    arr = np.array(rows, dtype=float)
    series = Series(
        name="hold",
        columns={
            "rate_dps": arr[:, 0],
            "out_mean": arr[:, 1],
            "out_rms_dev": arr[:, 2],
            "stability_pct": arr[:, 3],
            "n_samples": arr[:, 4],
        },
        units={
            "rate_dps": "deg/s",
            "out_mean": out_unit,
            "out_rms_dev": out_unit,
            "stability_pct": "% of full scale",
            "n_samples": "-",
        },
        meta={"full_scale": fs, "full_scale_source": fs_src},
    )
    # the samples y_ij over time, as deviations from their hold's mean (the stability is their
    # rms), at most MAX_TRACE_POINTS of them for the figure
    tr = np.concatenate(trace) if trace else np.zeros((0, 4))
    tr = tr[:: max(1, math.ceil(tr.shape[0] / MAX_TRACE_POINTS))]
    hold_trace = Series(
        name="hold_trace",
        columns={
            "t_s": tr[:, 0],
            "rate_dps": tr[:, 1],
            "out_dev": tr[:, 2],
            "deviation_pct": tr[:, 3],
        },
        units={
            "t_s": "s",
            "rate_dps": "deg/s",
            "out_dev": out_unit,
            "deviation_pct": "% of full scale",
        },
        meta={"samples": "y_ij - mean_i of each held rate (5.1.3.7 (10))"},
    )
    return MethodAnalysis(tuple(results), {"hold": series, "hold_trace": hold_trace})


# --------------------------------------------------------------------------- multi-run


def _multi(name: str, values: Sequence[float], other: str, n_other: int) -> np.ndarray:
    arr = as_column(name, values)
    if arr.size != n_other:
        raise ValueError(f"{name} has {arr.size} values, {other} has {n_other}")
    return arr


def _a_base(a_base: float) -> float:
    if not np.isfinite(a_base) or a_base == 0:
        raise ValueError(f"a_base must be finite and non-zero, got {a_base}")
    return float(a_base)


def _ratio_u(
    a: np.ndarray,
    a0: float,
    u_a: Sequence[float | None] | None,
    u_a0: float | None,
    base_index: int | None,
) -> np.ndarray | None:
    """u of 100 (a_i / a0 - const) in %, GUM first order: the two slopes independent,
    u^2 = (100 / a0)^2 (u(a_i)^2 + (a_i / a0)^2 u(a0)^2); 0 at the sweep that gave a0.
    None when an uncertainty is missing."""
    if u_a is None or u_a0 is None or len(u_a) != a.size:
        return None
    if any(u is None or not np.isfinite(u) for u in u_a) or not np.isfinite(u_a0):
        return None
    ua = np.array(u_a, dtype=float)
    u = 100.0 / abs(a0) * np.sqrt(ua**2 + (a / a0) ** 2 * u_a0**2)
    if base_index is not None:
        u[base_index] = 0.0
    return u


def _ratio_u_inputs(u: np.ndarray) -> dict[str, Any]:
    return {
        "uncertainty_kind": "standard",
        "uncertainty_method": "GUM propagation of the sweeps' slope uncertainties from their "
        "step noise (scale_factor inputs slope_u_step_noise) through the ratio a_i / aBASE of (4) and (7), the sweeps independent; 0 at "
        "the aBASE sweep",
        "coverage_factor_k": COVERAGE_K,
        "variation_u_pct": _jsonable(u),
    }


def scale_factor_over_temperature(
    *,
    temperatures_degc: Sequence[float],
    scale_factors: Sequence[float],
    a_base: float,
    t_base_degc: float | None = None,
    scale_factor_uncertainties: Sequence[float | None] | None = None,
    a_base_uncertainty: float | None = None,
    a_base_index: int | None = None,
) -> tuple[Result, ...]:
    """Scale factor variation with temperature and its coefficient (5.1.3.3 (4), 5.1.3.4 (6)).

    - ``scale_factor_temp_variation_min`` / ``_max`` (4.4.4, 5.1.3.3, %): min and max over
      the temperatures T_i of (aT,i - aBASE) / aBASE (4).
    - ``scale_factor_temp_coefficient`` (4.4.4, 5.1.3.4, %/degC): the slope of the
      least-squares line of aT,i over T_i (6), expressed as % of aBASE per degC (slope /
      aBASE * 100); uncertainty = the slope's standard error on the same scale.

    These key names extend the result-key vocabulary (Table 4 names no keys).

    Parameters
    ----------
    temperatures_degc : T_1 .. T_(m+1) in degC (the standard prefers m >= 4).
    scale_factors : aT,i measured at each T_i, in one unit (V/(deg/s), LSB/(deg/s), ...).
    a_base : aBASE, the scale factor at TBASE, VBASE, in the same unit.
    t_base_degc : TBASE, recorded in inputs.
    scale_factor_uncertainties, a_base_uncertainty : standard uncertainties of aT,i and of
        aBASE (each sweep's slope standard error); with them the variations carry
        ``u(v_i)`` by GUM propagation (:func:`_ratio_u`).
    a_base_index : the index of the sweep that gave aBASE, if it is one of the aT,i (its
        variation is 0 exactly, u = 0).

    Raises
    ------
    ValueError naming a parameter that is empty, not finite, of another length, or zero
    (``a_base``).
    """
    temps = as_column("temperatures_degc", temperatures_degc)
    a_t = _multi("scale_factors", scale_factors, "temperatures_degc", temps.size)
    a0 = _a_base(a_base)
    var = (a_t - a0) / a0 * 100.0
    inputs: dict[str, Any] = {
        "temperatures_degc": _jsonable(temps),
        "scale_factors": _jsonable(a_t),
        "a_base": a0,
        "t_base_degc": t_base_degc,
        "variation_pct": _jsonable(var),
        "formula": "(aT,i - aBASE) / aBASE (4)",
    }
    i_min, i_max = int(np.argmin(var)), int(np.argmax(var))
    u_var = _ratio_u(a_t, a0, scale_factor_uncertainties, a_base_uncertainty, a_base_index)
    if u_var is not None:
        inputs.update(_ratio_u_inputs(u_var))
    out = [
        Result(
            "scale_factor_temp_variation_min",
            "4.4.4",
            "5.1.3.3",
            float(var[i_min]),
            "%",
            uncertainty=None if u_var is None else _se(u_var[i_min]),
            inputs={**inputs, "at_temperature_degc": float(temps[i_min])},
        ),
        Result(
            "scale_factor_temp_variation_max",
            "4.4.4",
            "5.1.3.3",
            float(var[i_max]),
            "%",
            uncertainty=None if u_var is None else _se(u_var[i_max]),
            inputs={**inputs, "at_temperature_degc": float(temps[i_max])},
        ),
    ]
    coef_inputs = {
        **inputs,
        "formula": "LS slope of aT,i over T_i (6), / aBASE * 100 (% of aBASE per degC)",
    }
    if temps.size < 2 or np.ptp(temps) == 0:
        out.append(
            Result(
                "scale_factor_temp_coefficient",
                "4.4.4",
                "5.1.3.4",
                None,
                "%/degC",
                inputs=coef_inputs,
                status="inconclusive",
                reason=f"the coefficient needs scale factors at 2 or more different temperatures, got {np.unique(temps).size}",
            )
        )
    else:
        fit = fit_line(temps, a_t)
        out.append(
            Result(
                "scale_factor_temp_coefficient",
                "4.4.4",
                "5.1.3.4",
                fit.slope / a0 * 100.0,
                "%/degC",
                uncertainty=_se(fit.slope_se / abs(a0) * 100.0),
                inputs={**coef_inputs, "slope_per_degc": fit.slope, "dof": fit.dof},
            )
        )
    return tuple(out)


def scale_factor_ratiometric(
    *,
    voltages_v: Sequence[float],
    scale_factors: Sequence[float],
    a_base: float,
    v_base_v: float,
    scale_factor_uncertainties: Sequence[float | None] | None = None,
    a_base_uncertainty: float | None = None,
    a_base_index: int | None = None,
) -> tuple[Result, ...]:
    """Ratiometric error for scale factor (IEC 62047-20 5.1.3.5 (7)), worst over V_i.

    e_i = (aV,i - aBASE * V_i / VBASE) / aBASE * 100 [%]; ``scale_factor_ratiometric_error``
    (4.4.5, 5.1.3.5) is max_i |e_i|, the signed e_i and the voltage of the worst in inputs.
    The key name extends the result-key vocabulary.

    Parameters
    ----------
    voltages_v : V_1 .. V_(p+1) in V (p >= 2 in the standard).
    scale_factors : the raw (not normalised) scale factor aV,i measured at each V_i.
    a_base : aBASE at VBASE, same unit.
    v_base_v : VBASE in V.
    scale_factor_uncertainties, a_base_uncertainty, a_base_index : as for
        :func:`scale_factor_over_temperature` (the supply voltages taken as exact).

    Raises
    ------
    ValueError naming a parameter that is empty, not finite, of another length, zero
    (``a_base``) or not positive (``voltages_v``, ``v_base_v``).
    """
    volts = as_column("voltages_v", voltages_v)
    if np.any(volts <= 0):
        raise ValueError("voltages_v must all be > 0")
    a_v = _multi("scale_factors", scale_factors, "voltages_v", volts.size)
    a0 = _a_base(a_base)
    if not np.isfinite(v_base_v) or v_base_v <= 0:
        raise ValueError(f"v_base_v must be > 0, got {v_base_v}")
    err = (a_v - a0 * volts / v_base_v) / a0 * 100.0
    worst = int(np.argmax(np.abs(err)))
    # e_i = 100 (aV,i / aBASE - V_i / VBASE): the same ratio as (4), the voltages exact
    u_err = _ratio_u(a_v, a0, scale_factor_uncertainties, a_base_uncertainty, a_base_index)
    return (
        Result(
            "scale_factor_ratiometric_error",
            "4.4.5",
            "5.1.3.5",
            float(abs(err[worst])),
            "%",
            uncertainty=None if u_err is None else _se(u_err[worst]),
            inputs={
                **({} if u_err is None else _ratio_u_inputs(u_err)),
                "formula": "max_i |aV,i - aBASE * V_i / VBASE| / aBASE (7)",
                "voltages_v": _jsonable(volts),
                "scale_factors": _jsonable(a_v),
                "a_base": a0,
                "v_base_v": float(v_base_v),
                "error_pct": _jsonable(err),
                "worst_voltage_v": float(volts[worst]),
                "worst_signed_pct": float(err[worst]),
            },
        ),
    )
