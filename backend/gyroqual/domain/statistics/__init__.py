"""Lot statistics: yields, per-item n / mean / std / min / max / Cpk, worst DUT."""

from gyroqual.domain.statistics.lot import (
    DutOutcome,
    ItemLimits,
    ItemStatistics,
    LotSummary,
    TrendPoint,
    cpk,
    item_statistics,
    item_trend,
    lot_summary,
)

__all__ = [
    "DutOutcome",
    "ItemLimits",
    "ItemStatistics",
    "LotSummary",
    "TrendPoint",
    "cpk",
    "item_statistics",
    "item_trend",
    "lot_summary",
]
