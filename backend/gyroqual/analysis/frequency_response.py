"""Frequency band of IEC 62047-20 clause 5.5 (procedure 5.5.5).

Interface stub: the signature is fixed, the body follows.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result, Series


@dataclass(frozen=True)
class FrequencyResponseAnalysis:
    """Results (bandwidth_3db, bandwidth_90deg, gain_peak, gain_peak_frequency) and the Bode."""

    results: tuple[Result, ...]
    series: Mapping[str, Series] = field(default_factory=dict)


def analyze_frequency_response(
    *,
    t_s: np.ndarray,
    out: np.ndarray,
    ref_dps: np.ndarray,
    conditions: Conditions,
    device: Device,
) -> FrequencyResponseAnalysis:
    """5.5.5: stepped sine (LS sine fit per step) or chirp (H1 = Pxy/Pxx), (30)."""
    raise NotImplementedError
