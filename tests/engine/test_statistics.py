"""Lot statistics, each number computed by hand in the test."""

from __future__ import annotations

import math

import pytest

from gyroqual.domain.statistics import (
    DutOutcome,
    ItemLimits,
    cpk,
    item_statistics,
    item_trend,
    lot_summary,
)

VALUES = [("d1", 1.0), ("d2", 2.0), ("d3", 3.0), ("d4", 4.0), ("d5", 5.0)]
# mean = 15/5 = 3; squared deviations 4+1+0+1+4 = 10; s = sqrt(10/4) = sqrt(2.5) = 1.5811388
S = math.sqrt(2.5)


def test_item_statistics_two_sided() -> None:
    st = item_statistics("4.4.3", VALUES, ItemLimits(0.0, 8.0, "%"))
    assert (st.n, st.mean, st.min, st.max) == (5, 3.0, 1.0, 5.0)
    assert st.std == pytest.approx(S, rel=1e-15)
    # Cpk = min(8 - 3, 3 - 0) / (3 s) = 3 / 4.7434165 = 0.6324555
    assert st.cpk == pytest.approx(3.0 / (3.0 * S), rel=1e-14)
    assert st.cpk == pytest.approx(0.6324555, rel=1e-7)
    assert st.cpk_note == "two-sided"
    # worst DUT: nearest a limit; d1 is 1 from LSL 0, d5 is 3 from USL 8
    assert (st.worst_dut, st.worst_value) == ("d1", 1.0)


def test_item_statistics_one_sided() -> None:
    st = item_statistics("4.4.21", VALUES, ItemLimits(None, 8.0, "deg/h"))
    # Cpk(USL) = (8 - 3) / (3 s) = 5 / 4.7434165 = 1.0540926
    assert st.cpk == pytest.approx(1.0540926, rel=1e-7)
    assert st.cpk_note == "one-sided (USL)"
    assert st.worst_dut == "d5"  # 8 - 5 = 3, the smallest margin
    st = item_statistics("4.4.23", VALUES, ItemLimits(0.5, None, "Hz"))
    # Cpk(LSL) = (3 - 0.5) / (3 s) = 2.5 / 4.7434165 = 0.5270463
    assert st.cpk == pytest.approx(0.5270463, rel=1e-7)
    assert st.worst_dut == "d1"


def test_item_statistics_without_limit_or_spread() -> None:
    st = item_statistics("4.4.2", VALUES)
    assert st.cpk is None and st.cpk_note == "no limit"
    # worst = farthest from the mean: |1-3| = |5-3| = 2, the first of them
    assert st.worst_dut == "d1"
    st = item_statistics("4.4.2", [("a", 2.0), ("b", 2.0)], ItemLimits(None, 3.0))
    assert st.std == 0.0 and st.cpk is None and "zero spread" in st.cpk_note
    st = item_statistics("4.4.2", [("a", 2.0)], ItemLimits(None, 3.0))
    assert st.n == 1 and st.std is None and st.cpk is None and "n < 2" in st.cpk_note
    st = item_statistics("4.4.2", [], ItemLimits(None, 3.0))
    assert st.n == 0 and st.mean is None


def test_item_statistics_bad_values() -> None:
    with pytest.raises(ValueError, match="d2"):
        item_statistics("4.4.2", [("d1", 1.0), ("d2", math.nan)])
    with pytest.raises(ValueError, match="twice"):
        item_statistics("4.4.2", [("d1", 1.0), ("d1", 2.0)])


def test_cpk_negative_when_mean_outside() -> None:
    # mean 10, s 1, USL 7: (7 - 10) / 3 = -1
    assert cpk(10.0, 1.0, None, 7.0) == (-1.0, "one-sided (USL)")


def test_lot_summary_yields_exclude_golden() -> None:
    outcomes = [
        DutOutcome("d1", "pass"),
        DutOutcome("d2", "pass", first_pass="fail"),  # passed on retest
        DutOutcome("d3", "fail"),
        DutOutcome("d4", "incomplete"),
        DutOutcome("d5", "pass"),
        DutOutcome("g1", "fail", golden=True),  # golden unit: excluded
    ]
    values = {"4.4.9": [*VALUES, ("g1", 100.0)]}
    s = lot_summary(outcomes, values, {"4.4.9": ItemLimits(None, 8.0, "%")})
    assert (s.n_duts, s.n_golden, s.n_pass, s.n_fail, s.n_incomplete) == (5, 1, 3, 1, 1)
    # first pass: d1, d5 = 2 of 5; final: d1, d2, d5 = 3 of 5
    assert s.first_pass_yield == pytest.approx(0.4)
    assert s.final_yield == pytest.approx(0.6)
    st = s.items["4.4.9"]
    assert st.n == 5 and st.max == 5.0  # the golden 100 % is not in the statistics
    assert st.cpk == pytest.approx(1.0540926, rel=1e-7)


def test_lot_summary_empty_and_duplicates() -> None:
    s = lot_summary([DutOutcome("g", "pass", golden=True)])
    assert s.n_duts == 0 and s.final_yield is None and s.first_pass_yield is None
    with pytest.raises(ValueError, match="twice"):
        lot_summary([DutOutcome("a", "pass"), DutOutcome("a", "fail")])


def test_item_trend() -> None:
    a = item_statistics("4.4.21", VALUES, ItemLimits(None, 8.0, "deg/h"))
    b = item_statistics("4.4.21", VALUES[:3], ItemLimits(None, 8.0, "deg/h"))
    t = item_trend([("lot1", a), ("lot2", b)])
    assert [p.lot_id for p in t] == ["lot1", "lot2"] and t[1].stats.mean == 2.0
    c = item_statistics("4.4.20", VALUES, ItemLimits(None, 8.0, "deg/sqrt(h)"))
    with pytest.raises(ValueError, match="different items"):
        item_trend([("lot1", a), ("lot3", c)])
