"""Lot statistics: disposition counts, yields and per-item capability (IEC 62047-20 clause 4).

Pure python over plain values. Conventions, stated so that reports can quote them:

- Golden (reference) units are excluded from the counts, the yields and the item statistics;
  their results are trended separately as a check of the station.
- First-pass yield = DUTs whose verdict on their first attempts is ``pass`` / DUTs in the
  lot; final yield = DUTs whose verdict on their latest valid attempts is ``pass`` / DUTs in
  the lot (golden units excluded from numerator and denominator). Incomplete DUTs count in
  the denominator: they have not passed.
- Per item: n, mean, sample standard deviation (n - 1 in the denominator), min, max, and
  Cpk = min(USL - mean, mean - LSL) / (3 s) for a two-sided limit, (USL - mean) / (3 s) or
  (mean - LSL) / (3 s) for a one-sided one. Values are in the limit's unit; for an item judged
  by magnitude (a max-only error) they are magnitudes. Cpk is None (with a note) for n < 2,
  zero spread or no limit.
- Worst DUT of an item: the smallest distance to the nearest limit (negative when outside);
  without a limit, the largest distance from the mean.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

DutDisposition = Literal["pass", "fail", "incomplete"]


@dataclass(frozen=True)
class DutOutcome:
    """The disposition of one DUT: on its first attempts and on its latest valid attempts."""

    dut_id: Hashable
    final: DutDisposition
    first_pass: DutDisposition | None = None
    """None when the DUT had no retest: the first-pass verdict is then the final one."""
    golden: bool = False


@dataclass(frozen=True)
class ItemLimits:
    """The bounds of an item in its limit's unit (either may be None: one-sided)."""

    lower: float | None
    upper: float | None
    unit: str = ""


@dataclass(frozen=True)
class ItemStatistics:
    """Summary of one item's values over the (non-golden) DUTs of a lot."""

    item: str
    unit: str
    n: int
    mean: float | None
    std: float | None
    min: float | None
    max: float | None
    cpk: float | None
    cpk_note: str
    worst_dut: Hashable | None
    worst_value: float | None
    lower: float | None
    upper: float | None


@dataclass(frozen=True)
class LotSummary:
    """Counts, yields and item statistics of one lot."""

    n_duts: int
    n_golden: int
    n_pass: int
    n_fail: int
    n_incomplete: int
    first_pass_yield: float | None
    final_yield: float | None
    items: Mapping[str, ItemStatistics]


def cpk(
    mean: float, std: float, lower: float | None, upper: float | None
) -> tuple[float | None, str]:
    """Process capability index Cpk, one-sided when only one limit is given."""
    if lower is None and upper is None:
        return None, "no limit"
    if not std > 0:
        return None, "zero spread: Cpk undefined"
    sides = []
    if upper is not None:
        sides.append((upper - mean) / (3.0 * std))
    if lower is not None:
        sides.append((mean - lower) / (3.0 * std))
    note = (
        "two-sided"
        if len(sides) == 2
        else "one-sided (" + ("USL" if upper is not None else "LSL") + ")"
    )
    return min(sides), note


def item_statistics(
    item: str,
    values: Iterable[tuple[Hashable, float]],
    limits: ItemLimits | None = None,
) -> ItemStatistics:
    """n, mean, std (n - 1), min, max, Cpk and the worst DUT of (dut id, value) pairs.

    Raises
    ------
    ValueError
        A value is not finite (name the DUT), or one DUT appears twice.
    """
    pairs = list(values)
    seen: set[Hashable] = set()
    for dut, v in pairs:
        if dut in seen:
            raise ValueError(f"item {item}: DUT {dut!r} given twice")
        seen.add(dut)
        if not math.isfinite(v):
            raise ValueError(f"item {item}: value of DUT {dut!r} is not finite ({v!r})")
    lo = limits.lower if limits else None
    hi = limits.upper if limits else None
    unit = limits.unit if limits else ""
    n = len(pairs)
    if n == 0:
        return ItemStatistics(
            item, unit, 0, None, None, None, None, None, "no values", None, None, lo, hi
        )
    xs = [v for _, v in pairs]
    mean = math.fsum(xs) / n
    std = math.sqrt(math.fsum((x - mean) ** 2 for x in xs) / (n - 1)) if n > 1 else None
    if std is None:
        c, note = None, "n < 2: Cpk undefined"
    else:
        c, note = cpk(mean, std, lo, hi)

    def margin(x: float) -> float:
        if lo is None and hi is None:
            return -abs(x - mean)
        m = math.inf
        if hi is not None:
            m = min(m, hi - x)
        if lo is not None:
            m = min(m, x - lo)
        return m

    worst_dut, worst_value = min(pairs, key=lambda p: margin(p[1]))
    return ItemStatistics(
        item=item,
        unit=unit,
        n=n,
        mean=mean,
        std=std,
        min=min(xs),
        max=max(xs),
        cpk=c,
        cpk_note=note,
        worst_dut=worst_dut,
        worst_value=worst_value,
        lower=lo,
        upper=hi,
    )


def lot_summary(
    outcomes: Sequence[DutOutcome],
    item_values: Mapping[str, Iterable[tuple[Hashable, float]]] | None = None,
    limits: Mapping[str, ItemLimits] | None = None,
) -> LotSummary:
    """Counts and yields of a lot's DUTs and the statistics of each item (golden excluded).

    Parameters
    ----------
    outcomes
        One per DUT of the lot.
    item_values
        Item code -> (dut id, value in the limit's unit) pairs; values of golden units are
        dropped here.
    limits
        Item code -> its bounds, for Cpk and the worst DUT.
    """
    ids = [o.dut_id for o in outcomes]
    if len(set(ids)) != len(ids):
        raise ValueError("lot_summary: a DUT appears twice in outcomes")
    golden = {o.dut_id for o in outcomes if o.golden}
    counted = [o for o in outcomes if not o.golden]
    n = len(counted)
    n_pass = sum(o.final == "pass" for o in counted)
    n_fail = sum(o.final == "fail" for o in counted)
    n_inc = sum(o.final == "incomplete" for o in counted)
    first = sum((o.first_pass or o.final) == "pass" for o in counted)
    stats = {
        code: item_statistics(
            code,
            ((d, v) for d, v in vals if d not in golden),
            (limits or {}).get(code),
        )
        for code, vals in (item_values or {}).items()
    }
    return LotSummary(
        n_duts=n,
        n_golden=len(golden),
        n_pass=n_pass,
        n_fail=n_fail,
        n_incomplete=n_inc,
        first_pass_yield=first / n if n else None,
        final_yield=n_pass / n if n else None,
        items=stats,
    )


@dataclass(frozen=True)
class TrendPoint:
    """One lot's statistics of an item, for the comparison across lots of one model."""

    lot_id: Hashable
    stats: ItemStatistics


def item_trend(per_lot: Iterable[tuple[Hashable, ItemStatistics]]) -> tuple[TrendPoint, ...]:
    """The statistics of one item across lots, in the order given (oldest first).

    Raises
    ------
    ValueError
        The statistics are of different items or units.
    """
    points = tuple(TrendPoint(lot, s) for lot, s in per_lot)
    if len({(p.stats.item, p.stats.unit) for p in points}) > 1:
        raise ValueError("item_trend: statistics of different items or units")
    return points
