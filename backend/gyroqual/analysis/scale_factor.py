"""Scale factor family of IEC 62047-20 clause 5.1 (rate sweep 5.1.4.1, rate hold 5.1.4.2).

Interface stub: the signatures are fixed, the bodies follow.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series


@dataclass(frozen=True)
class MethodAnalysis:
    """What one run-kind entry point returns: its results and its plot series."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


def analyze_rate_sweep(
    *,
    rate_dps: np.ndarray,
    out: np.ndarray,
    t_s: np.ndarray | None = None,
    vdd_v: np.ndarray | None = None,
    conditions: Conditions,
    device: Device,
) -> MethodAnalysis:
    """Rate sweep 5.1.4.1 (time series with ``t_s`` or points file without it)."""
    raise NotImplementedError


def analyze_rate_hold(
    *,
    rate_dps: np.ndarray,
    out: np.ndarray,
    t_s: np.ndarray | None = None,
    vdd_v: np.ndarray | None = None,
    conditions: Conditions,
    device: Device,
    full_scale: float | None = None,
    full_scale_source: str | None = None,
) -> MethodAnalysis:
    """Rate hold 5.1.4.2: scale factor stability (10)(11) per held rate."""
    raise NotImplementedError


def scale_factor_over_temperature(
    *,
    temperatures_degc: Sequence[float],
    scale_factors: Sequence[float],
    a_base: float,
    t_base_degc: float | None = None,
) -> tuple[Result, ...]:
    """(4) and (6): scale_factor_temp_variation_min/_max and scale_factor_temp_coefficient."""
    raise NotImplementedError


def scale_factor_ratiometric(
    *,
    voltages_v: Sequence[float],
    scale_factors: Sequence[float],
    a_base: float,
    v_base_v: float,
) -> tuple[Result, ...]:
    """(7): scale_factor_ratiometric_error, worst over the voltages."""
    raise NotImplementedError
