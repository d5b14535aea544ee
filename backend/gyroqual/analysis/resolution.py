"""Resolution of IEC 62047-20 clause 5.6 (procedure 5.6.4).

Interface stub: the signature is fixed, the body follows.
"""

from __future__ import annotations

import numpy as np

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.scale_factor import MethodAnalysis


def analyze_resolution(
    *,
    rate_dps: np.ndarray,
    out: np.ndarray,
    t_s: np.ndarray | None = None,
    conditions: Conditions,
    device: Device,
    scale_factor: float | None = None,
    scale_factor_source: str | None = None,
    in_band_noise_dps: float | None = None,
) -> MethodAnalysis:
    """Smallest increment whose output change exceeds 50 % of it (5.6.4), vs in-band noise."""
    raise NotImplementedError
