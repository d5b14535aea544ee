"""The canonical columns of a run file; the run kinds and the columns each requires are in
:mod:`gyroqual.analysis.kinds` (one registry, re-exported here for the parser)."""

from __future__ import annotations

from dataclasses import dataclass

from gyroqual.analysis.kinds import KINDS, KindSpec, RunKind

__all__ = ["AXIS_CODES", "AXIS_NAMES", "COLUMNS", "KINDS", "Column", "KindSpec", "RunKind"]


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    description: str


#: Canonical columns, units fixed. ``out`` is in the run's ``output_unit``.
COLUMNS: dict[str, Column] = {
    c.name: c
    for c in (
        Column("t", "s", "time since the start of the record"),
        Column("out", "output_unit", "gyro output in the run's output_unit (V, LSB or dps)"),
        Column("rate", "deg/s", "rate applied about the input axis (CW positive)"),
        Column("temp", "degC", "temperature at the DUT"),
        Column("vdd", "V", "measured supply voltage"),
        Column("tilt", "deg", "table tilt angle"),
        Column("axis", "-", "axis the rate is applied about: x, y or z"),
        Column("power", "-", "DUT power: 0 off, 1 on"),
        Column("ref", "deg/s", "rate from the reference rate sensor"),
    )
}

#: ``axis`` is text in files and stored as these float codes.
AXIS_CODES: dict[str, float] = {"x": 0.0, "y": 1.0, "z": 2.0}
AXIS_NAMES: dict[float, str] = {v: k for k, v in AXIS_CODES.items()}
