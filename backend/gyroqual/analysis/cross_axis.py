"""Cross axis sensitivity of IEC 62047-20 clause 5.2 (procedure 5.2.5).

Interface stub: the signature is fixed, the body follows.
"""

from __future__ import annotations

import numpy as np

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.scale_factor import MethodAnalysis

#: Axis codes of the ``axis`` column (the same codes as the run-file parser uses).
AXIS_X = 0.0
AXIS_Y = 1.0
AXIS_Z = 2.0


def analyze_cross_axis(
    *,
    rate_dps: np.ndarray,
    out: np.ndarray,
    axis: np.ndarray,
    t_s: np.ndarray | None = None,
    vdd_v: np.ndarray | None = None,
    conditions: Conditions,
    device: Device,
    scale_factor: float | None = None,
    scale_factor_source: str | None = None,
    bias: float | None = None,
) -> MethodAnalysis:
    """Kx, Ky (20..23) with the bias removed; cross_axis_max."""
    raise NotImplementedError
