"""Verdicts: datasheet limits judged against measured characteristics (IEC 62047-20 clause 4).

Pure python over plain values (no database): :func:`judge_item` judges one limit row,
:func:`judge_dut` combines the item verdicts of one DUT by its model's category (Table 1).
"""

from gyroqual.domain.verdicts.dut import DutVerdict, DutVerdictValue, judge_dut
from gyroqual.domain.verdicts.judge import (
    COVERAGE_K,
    DECISION_RULES,
    DEFAULT_KEYS,
    VERDICTS,
    Bounds,
    DecisionRule,
    ItemVerdict,
    Limit,
    LimitError,
    VerdictValue,
    bounds_for,
    full_scale_dps,
    judge_item,
    result_keys_for,
)
from gyroqual.domain.verdicts.units import (
    IncompatibleUnits,
    compatible,
    conversion_factor,
    convert,
    unit_info,
)

__all__ = [
    "COVERAGE_K",
    "DECISION_RULES",
    "DEFAULT_KEYS",
    "VERDICTS",
    "Bounds",
    "DecisionRule",
    "DutVerdict",
    "DutVerdictValue",
    "IncompatibleUnits",
    "ItemVerdict",
    "Limit",
    "LimitError",
    "VerdictValue",
    "bounds_for",
    "compatible",
    "conversion_factor",
    "convert",
    "full_scale_dps",
    "judge_dut",
    "judge_item",
    "result_keys_for",
    "unit_info",
]
