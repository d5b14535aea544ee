"""Noise family of IEC 62047-20 clause 5.4 (Allan deviation, PSD, noise levels).

Interface stub: the signature of the entry point is fixed, the body follows.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gyroqual.analysis.results import Result, Series


@dataclass(frozen=True)
class NoiseAnalysis:
    """Results (arw, bias_instability, ...) and series ("allan", "psd") of a static run."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


def analyze_noise(
    rate_dps: np.ndarray,
    *,
    dt_s: float,
    frequency_band_hz: float | None = None,
    arw_tau_range_s: tuple[float, float] | None = None,
    bias_instability_tau_range_s: tuple[float, float] | None = None,
) -> NoiseAnalysis:
    """5.4.5: noise readings of a static record in deg/s sampled every dt_s."""
    raise NotImplementedError
