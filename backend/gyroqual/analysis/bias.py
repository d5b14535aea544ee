"""Bias family of IEC 62047-20 clause 5.3 (procedures 5.3.4.1 to 5.3.4.5).

Interface stub: the signatures are fixed, the bodies follow.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series


@dataclass(frozen=True)
class BiasAnalysis:
    """What one run-kind entry point of the bias family returns: results and plot series."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


def analyze_static_bias(
    *, t_s: np.ndarray, out: np.ndarray, conditions: Conditions, device: Device
) -> BiasAnalysis:
    """5.3.4.1: nominal_bias (24) and initial_bias_variation (25)."""
    raise NotImplementedError


def analyze_power_cycles(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    power: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """5.3.4.2: bias_repeatability_min / _max (5.3.3.4)."""
    raise NotImplementedError


def analyze_power_on(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    conditions: Conditions,
    device: Device,
    power: np.ndarray | None = None,
) -> BiasAnalysis:
    """5.3.4.3: bias_drift_power_on (27) and startup_time (5.3.3.9)."""
    raise NotImplementedError


def analyze_thermal(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    temp_degc: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """5.3.4.4: bias temperature sensitivity, coefficient (5.3.3.6) and hysteresis (5.3.3.7)."""
    raise NotImplementedError


def analyze_supply_steps(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    vdd_v: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """5.3.4.4 f: bias_ratiometric_error (26)."""
    raise NotImplementedError


def analyze_tilt(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    tilt_deg: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> BiasAnalysis:
    """5.3.4.5: g_sensitivity_parallel or _orthogonal (28), per conditions.gravity_orientation."""
    raise NotImplementedError


def combine_g_sensitivity(*, parallel: Result | None, orthogonal: Result | None) -> Result:
    """4.4.16 g_sensitivity (DUT level): the larger magnitude of Out,gp and Out,gv (5.3.3.8)."""
    raise NotImplementedError
