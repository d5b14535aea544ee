"""A run's recorded conditions against its plan measurement's specified ones (ISO/IEC 17025
7.8.2.1: a deviation from the method is reported).

IEC 62047-20 Tables 5 to 8 list the conditions each measurement specifies; a plan measurement
states them and every run records its own. A run whose recorded value lies outside the
condition's tolerance of the planned one is flagged (accepted and analysed, never refused:
the raw data is kept). Each flag holds both values, the unit and the tolerance applied.

Tolerances (:data:`TOLERANCES`, described in ``docs/run-files.md``):

- ``at_least``: the recorded value may exceed the planned one but not fall short of it by more
  than the tolerance (warm-up, data length, hold time, number of repeats or samples: a longer
  record does not harm the method, a shorter one does);
- ``at_most``: the reverse (the rate of temperature change: a slower ramp is fine);
- ``within``: ``|recorded - planned| <= abs + rel |planned|``, element by element for a list of
  levels (which must have as many entries);
- ``same``: equal (the input-axis orientation, the excitation).

A multi-level measurement states its levels as a list (``temperatures_degc``, ``voltages_v``)
and each of its runs records one level (``ambient_temp_degc``, ``nominal_supply_v``): that
level must be one of the planned ones within the condition's tolerance. Only recorded
conditions are compared: one the run does not record is no deviation found here (a condition
an analysis needs and lacks is named by that analysis, in its error or inconclusive reason).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

Rule = Literal["at_least", "at_most", "within", "same"]

CODE = "condition_deviation"


@dataclass(frozen=True)
class Tolerance:
    """How far a recorded condition may lie from the planned one (see module doc)."""

    rule: Rule
    unit: str
    abs: float = 0.0
    rel: float = 0.0
    label: str = ""

    def allowed(self, planned: float) -> float:
        return self.abs + self.rel * abs(planned)

    def text(self) -> str:
        parts = []
        if self.abs:
            parts.append(f"{self.abs:g} {self.unit}".strip())
        if self.rel:
            parts.append(f"{self.rel * 100:g} %")
        width = " + ".join(parts) or "0"
        return {
            "at_least": f"at least the planned value (short by at most {width})",
            "at_most": f"at most the planned value (over by at most {width})",
            "within": f"within +/- {width} of the planned value",
            "same": "the planned value",
        }[self.rule]


#: The default tolerance of each compared condition (Tables 5 to 8, 5.4.6). A chamber holds
#: its set point to about 1 degC and a laboratory supply to 1 % (the DUT-level results use the
#: same bands to call a sweep "at TBASE" / "at VBASE"); a rate table sets a rate to 0.1 %;
#: 0.01 deg of latitude (about 1 km) moves the Earth-rate component by under 1e-6 deg/s.
TOLERANCES: dict[str, Tolerance] = {
    # Table 5/7/8 reference conditions
    "t_base_degc": Tolerance("within", "degC", abs=1.0, label="TBASE"),
    "v_base_v": Tolerance("within", "V", rel=0.01, label="VBASE"),
    # Table 5
    "rates_dps": Tolerance("within", "deg/s", abs=0.01, rel=0.001, label="rate levels"),
    "temperatures_degc": Tolerance("within", "degC", abs=1.0, label="temperatures"),
    "voltages_v": Tolerance("within", "V", rel=0.01, label="supply voltages"),
    "stability_sample_interval_s": Tolerance(
        "within", "s", rel=0.01, label="stability sample interval r"
    ),
    "stability_samples": Tolerance("at_least", "", label="stability samples s"),
    # Table 6
    "ambient_temp_degc": Tolerance("within", "degC", abs=1.0, label="ambient temperature"),
    "warmup_time_s": Tolerance("at_least", "s", rel=0.01, label="warm-up time"),
    "data_length_s": Tolerance("at_least", "s", rel=0.01, label="data length"),
    "input_rate_dps": Tolerance("within", "deg/s", abs=0.01, rel=0.001, label="input rate"),
    "repeats": Tolerance("at_least", "", label="number of repeats"),
    "reference_time_s": Tolerance("within", "s", rel=0.01, label="reference time"),
    "temp_step_degc": Tolerance("within", "degC", abs=0.5, label="temperature step"),
    "hold_time_s": Tolerance("at_least", "s", rel=0.01, label="hold time"),
    "temp_ramp_degc_per_min": Tolerance(
        "at_most", "degC/min", rel=0.1, label="rate of temperature change"
    ),
    "tilt_step_deg": Tolerance("within", "deg", abs=0.1, label="tilt step angle"),
    "gravity_orientation": Tolerance("same", "", label="input axis against gravity"),
    # 5.5.5
    "excitation": Tolerance("same", "", label="excitation"),
    "frequencies_hz": Tolerance("within", "Hz", rel=0.01, label="frequencies"),
    # Earth rate (5.3.3.1)
    "latitude_deg": Tolerance("within", "deg", abs=0.01, label="latitude"),
    "input_axis": Tolerance("same", "", label="input axis orientation"),
    "azimuth_deg": Tolerance("within", "deg", abs=1.0, label="azimuth"),
    # 5.4.6 environment
    "nominal_supply_v": Tolerance("within", "V", rel=0.01, label="supply voltage"),
}


def tolerances_from(overrides: Mapping[str, float]) -> dict[str, Tolerance]:
    """:data:`TOLERANCES` with the laboratory's own widths (``GYROQUAL_CONDITION_TOLERANCES``):
    condition name -> the allowed difference in the condition's unit (absolute, replacing the
    default's absolute and relative parts; the rule stays). Raises ValueError naming an
    unknown condition or a negative or non-finite width."""
    out = dict(TOLERANCES)
    for name, width in overrides.items():
        if name not in TOLERANCES:
            raise ValueError(
                f"condition_tolerances: {name!r} is not a compared condition "
                f"(one of {', '.join(sorted(TOLERANCES))})"
            )
        w = _number(width)
        if w is None or w < 0:
            raise ValueError(f"condition_tolerances: {name!r} must be a number >= 0, got {width!r}")
        out[name] = replace(TOLERANCES[name], abs=w, rel=0.0)
    return out


#: A multi-level measurement's list (planned) and the single level each of its runs records.
LEVELS: dict[str, str] = {
    "temperatures_degc": "ambient_temp_degc",
    "voltages_v": "nominal_supply_v",
}


@dataclass(frozen=True)
class ConditionDeviation:
    """One recorded condition outside its tolerance of the planned value."""

    condition: str
    label: str
    planned: Any
    recorded: Any
    unit: str
    tolerance: str

    def message(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        return (
            f"{self.label} ({self.condition}) deviates from the plan: planned "
            f"{_fmt(self.planned)}{unit}, recorded {_fmt(self.recorded)}{unit} "
            f"(tolerance: {self.tolerance})"
        )

    @classmethod
    def from_flag(cls, flag: Mapping[str, Any]) -> ConditionDeviation:
        """The deviation a run flag of ``as_flag`` records (read back for the reports)."""
        return cls(
            condition=str(flag.get("condition")),
            label=str(flag.get("label") or flag.get("condition")),
            planned=flag.get("planned"),
            recorded=flag.get("recorded"),
            unit=str(flag.get("unit") or ""),
            tolerance=str(flag.get("tolerance") or ""),
        )

    def as_flag(self) -> dict[str, Any]:
        """The run flag (``runs.flags``) of this deviation: JSON."""
        return {
            "code": CODE,
            "condition": self.condition,
            "label": self.label,
            "planned": self.planned,
            "recorded": self.recorded,
            "unit": self.unit,
            "tolerance": self.tolerance,
            "message": self.message(),
        }


def _fmt(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _number(v: Any) -> float | None:
    if isinstance(v, bool) or not isinstance(v, int | float):
        return None
    return float(v) if math.isfinite(v) else None


def _scalar_ok(tol: Tolerance, planned: Any, recorded: Any) -> bool:
    if tol.rule == "same":
        return bool(planned == recorded)
    p, r = _number(planned), _number(recorded)
    if p is None or r is None:
        return bool(planned == recorded)
    slack = tol.allowed(p) * (1 + 1e-9) + 1e-12
    if tol.rule == "at_least":
        return r >= p - slack
    if tol.rule == "at_most":
        return r <= p + slack
    return abs(r - p) <= slack


def _list_ok(tol: Tolerance, planned: Sequence[Any], recorded: Sequence[Any]) -> bool:
    return len(planned) == len(recorded) and all(
        _scalar_ok(tol, p, r) for p, r in zip(planned, recorded, strict=True)
    )


def condition_deviations(
    *,
    planned: Mapping[str, Any],
    recorded: Mapping[str, Any],
    tolerances: Mapping[str, Tolerance] | None = None,
) -> list[ConditionDeviation]:
    """The recorded conditions of a run outside their tolerance of the planned ones.

    Parameters
    ----------
    planned : the plan measurement's conditions (Tables 5 to 8, JSON as stored).
    recorded : the run's conditions (JSON as stored).
    tolerances : per condition, overriding :data:`TOLERANCES`.
    """
    tols = {**TOLERANCES, **(tolerances or {})}
    out: list[ConditionDeviation] = []
    for name, tol in tols.items():
        if name not in planned or planned[name] is None:
            continue
        want = planned[name]
        got = recorded.get(name)
        label = tol.label or name
        if got is None and name in LEVELS:
            level_name = LEVELS[name]
            level = recorded.get(level_name)
            if level is None or not isinstance(want, list | tuple):
                continue  # the run records its level (or the plan its own) elsewhere
            if level_name in planned:
                continue  # compared as that condition itself
            if not any(_scalar_ok(tol, p, level) for p in want):
                out.append(
                    ConditionDeviation(
                        level_name,
                        f"{TOLERANCES[level_name].label} (a level of {label})",
                        list(want),
                        level,
                        tol.unit,
                        f"one of the planned levels, each {tol.text()}",
                    )
                )
            continue
        if got is None:
            continue  # not recorded: nothing to compare (module doc)
        if isinstance(want, list | tuple):
            ok = isinstance(got, list | tuple) and _list_ok(tol, want, got)
            if not ok:
                out.append(
                    ConditionDeviation(
                        name,
                        label,
                        list(want),
                        list(got) if isinstance(got, list | tuple) else got,
                        tol.unit,
                        f"as many levels as planned, each {tol.text()}",
                    )
                )
            continue
        if not _scalar_ok(tol, want, got):
            out.append(ConditionDeviation(name, label, want, got, tol.unit, tol.text()))
    return out
