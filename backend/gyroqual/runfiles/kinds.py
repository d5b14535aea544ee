"""Run kinds (named after IEC 62047-20 procedures) and the canonical columns each requires."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum


class RunKind(StrEnum):
    rate_sweep = "rate_sweep"  # 5.1.4.1
    rate_hold = "rate_hold"  # 5.1.4.2
    cross_axis = "cross_axis"  # 5.2.5
    static = "static"  # 5.3.4.1 and 5.4.5
    power_cycles = "power_cycles"  # 5.3.4.2
    power_on = "power_on"  # 5.3.4.3
    thermal = "thermal"  # 5.3.4.4
    supply_steps = "supply_steps"  # 5.3.4.4 f
    tilt = "tilt"  # 5.3.4.5
    frequency_response = "frequency_response"  # 5.5.5
    resolution = "resolution"  # 5.6.4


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


@dataclass(frozen=True)
class KindSpec:
    kind: RunKind
    clause: str
    title: str
    required: tuple[str, ...]
    optional: tuple[str, ...]


KINDS: dict[RunKind, KindSpec] = {
    s.kind: s
    for s in (
        KindSpec(
            RunKind.rate_sweep,
            "5.1.4.1",
            "scale factor: stepped rates CCW to CW",
            ("out", "rate"),
            ("t", "temp", "vdd"),
        ),
        KindSpec(
            RunKind.rate_hold,
            "5.1.4.2",
            "scale factor stability at held rates",
            ("t", "out", "rate"),
            ("temp", "vdd"),
        ),
        KindSpec(
            RunKind.cross_axis,
            "5.2.5",
            "cross axis sensitivity: rate about the non-detection axes",
            ("out", "rate", "axis"),
            ("t", "temp"),
        ),
        KindSpec(
            RunKind.static,
            "5.3.4.1, 5.4.5",
            "bias and noise at zero input rate",
            ("t", "out"),
            ("temp", "vdd"),
        ),
        KindSpec(
            RunKind.power_cycles,
            "5.3.4.2",
            "bias repeatability over power cycles",
            ("t", "out", "power"),
            ("temp",),
        ),
        KindSpec(
            RunKind.power_on,
            "5.3.4.3",
            "bias drift after power on and start-up time",
            ("t", "out"),
            ("power", "temp"),
        ),
        KindSpec(
            RunKind.thermal,
            "5.3.4.4",
            "bias over a temperature loop",
            ("t", "out", "temp"),
            ("vdd",),
        ),
        KindSpec(
            RunKind.supply_steps,
            "5.3.4.4 f",
            "bias ratiometric error over supply steps",
            ("t", "out", "vdd"),
            ("temp",),
        ),
        KindSpec(
            RunKind.tilt,
            "5.3.4.5",
            "linear g sensitivity over tilt angles",
            ("t", "out", "tilt"),
            ("temp",),
        ),
        KindSpec(
            RunKind.frequency_response,
            "5.5.5",
            "frequency band: output against a reference rate sensor",
            ("t", "out", "ref"),
            ("rate",),
        ),
        KindSpec(
            RunKind.resolution,
            "5.6.4",
            "resolution: small rate increments",
            ("t", "out", "rate"),
            ("temp",),
        ),
    )
}
