"""What makes two runs attempts of the same measurement of a DUT.

Ingestion numbers attempts with it (a retest is attempt 2, 3, ...) and the engine picks the
latest valid attempt per measurement with it, so both always agree.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

MeasurementKey = tuple[str, int | None, float | None, float | None, str | None]


def measurement_key_of(
    kind: str, plan_measurement_id: int | None, conditions: Mapping[str, Any] | None
) -> MeasurementKey:
    """Kind, plan measurement, the chamber temperature / supply level of a multi-level
    measurement (``ambient_temp_degc``, ``nominal_supply_v``; Table 5 T1..T(m+1),
    V1..V(p+1)) and the set-up of a tilt run (``gravity_orientation``, 5.3.4.5: parallel
    and orthogonal). A rate sweep at TMAX is a different measurement from one at TBASE,
    not a retest of it."""
    cond = conditions or {}

    def level(name: str) -> float | None:
        v = cond.get(name)
        return None if v is None else round(float(v), 2)

    orientation = cond.get("gravity_orientation")
    return (
        kind,
        plan_measurement_id,
        level("ambient_temp_degc"),
        level("nominal_supply_v"),
        None if orientation is None else str(orientation),
    )
