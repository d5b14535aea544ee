"""Least-squares line fits shared by the clause 5 procedures.

Private helper: the best-fit straight lines of IEC 62047-20 5.1.3.1 (1)(2) (scale factor
and offset), 5.1.3.4 (6) (temperature coefficient of scale factor), 5.1.3.8 (CW/CCW lines),
5.3.3.6 (bias temperature coefficient) and 5.3.3.8 (g sensitivity) are all ordinary (or
weighted) least-squares lines ``y = slope * x + intercept``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LineFit:
    """A least-squares line ``y = slope * x + intercept``.

    ``slope_se`` and ``intercept_se`` are the standard errors of the coefficients from the
    residual scatter (``s^2 = sum(w * r^2) / dof``, unweighted: ``w = 1``); they are ``nan``
    when ``dof == 0`` (two points: the line passes through both, no scatter is left).
    ``residuals`` are ``y - (slope * x + intercept)`` at each input point, in the unit of
    ``y``. ``r2`` is the coefficient of determination (``nan`` if ``y`` is constant).
    ``dof`` = number of points - 2.
    """

    slope: float
    intercept: float
    slope_se: float
    intercept_se: float
    residuals: np.ndarray
    r2: float
    dof: int
    n: int

    def predict(self, x: np.ndarray | float) -> np.ndarray:
        """The line at ``x``."""
        return self.slope * np.asarray(x, dtype=float) + self.intercept


def _as_1d(name: str, values: np.ndarray | list[float] | tuple[float, ...]) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ValueError(f"{name} must be finite; index {bad} is {arr[bad]}")
    return arr


def fit_line(
    x: np.ndarray | list[float] | tuple[float, ...],
    y: np.ndarray | list[float] | tuple[float, ...],
    weights: np.ndarray | list[float] | tuple[float, ...] | None = None,
) -> LineFit:
    """Least-squares straight line of ``y`` over ``x`` (IEC 62047-20 5.1.3.1 (1)(2)).

    Ordinary least squares by default; with ``weights`` (for example ``1 / sigma^2`` of each
    point) a weighted fit minimising ``sum(w * (y - a x - b)^2)``. The standard errors scale
    with the residual scatter in both cases (the weights are relative).

    Parameters
    ----------
    x : abscissae (applied rate in deg/s, temperature in degC, ...).
    y : ordinates, same length as ``x``.
    weights : optional non-negative weights, same length, at least two positive.

    Returns
    -------
    LineFit

    Raises
    ------
    ValueError
        naming ``x``, ``y`` or ``weights`` if it is not 1-D and finite, the lengths differ,
        fewer than 2 points are given, the weights are negative, or all ``x`` are equal.
    """
    xa = _as_1d("x", x)
    ya = _as_1d("y", y)
    if xa.size != ya.size:
        raise ValueError(f"x and y differ in length ({xa.size} != {ya.size})")
    if xa.size < 2:
        raise ValueError(f"x needs at least 2 points for a line, got {xa.size}")
    if weights is None:
        w = np.ones_like(xa)
    else:
        w = _as_1d("weights", weights)
        if w.size != xa.size:
            raise ValueError(f"weights and x differ in length ({w.size} != {xa.size})")
        if np.any(w < 0):
            raise ValueError("weights must be >= 0")
    n_eff = int(np.count_nonzero(w > 0))
    if n_eff < 2:
        raise ValueError("weights: at least 2 points need a positive weight")
    sw = float(w.sum())
    xm = float(np.dot(w, xa) / sw)
    ym = float(np.dot(w, ya) / sw)
    dx = xa - xm
    sxx = float(np.dot(w, dx * dx))
    if not sxx > 0:
        raise ValueError("x: all points have the same abscissa, the slope is undefined")
    slope = float(np.dot(w, dx * (ya - ym)) / sxx)
    intercept = ym - slope * xm
    residuals = ya - (slope * xa + intercept)
    dof = n_eff - 2
    ss_res = float(np.dot(w, residuals * residuals))
    ss_tot = float(np.dot(w, (ya - ym) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    if dof > 0:
        s2 = ss_res / dof
        slope_se = float(np.sqrt(s2 / sxx))
        intercept_se = float(np.sqrt(s2 * (1.0 / sw + xm * xm / sxx)))
    else:
        slope_se = intercept_se = float("nan")
    return LineFit(
        slope=slope,
        intercept=float(intercept),
        slope_se=slope_se,
        intercept_se=intercept_se,
        residuals=residuals,
        r2=float(r2),
        dof=dof,
        n=n_eff,
    )
