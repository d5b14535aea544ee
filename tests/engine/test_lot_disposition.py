"""Lot counts and yields on the lots list, and the lot verdict matrix (the lot review).

Hand-made stored verdicts of a category 1 model, whose measurable mandatory items are 4.4.2,
4.4.10 and 4.4.23 (IEC 62047-20 Table 4, mark M for category 1). The expected dispositions
follow the DUT rule (domain/verdicts/dut.py) by hand:

lot A (8 DUTs):
  A1  the three mandatory items pass                                  pass
  A2  4.4.2 marginal (inside the limits), the others pass             pass
  A3  4.4.10 fails                                                    fail
  A4  4.4.23 not measured                                             incomplete
  A5  mandatory items pass, optional 4.4.6 inconclusive               incomplete
  A6  golden unit, 4.4.10 fails                                       excluded (golden)
  A7  no current verdict of 4.4.23 (its old fail row is superseded)   incomplete
  A8  all pass now; retested (attempt 2) and its first attempts
      hold no result, so its first-pass verdict is incomplete         pass (first: incomplete)
  -> 3 pass, 1 fail, 3 incomplete of 7 counted: final yield 3/7, first-pass yield 2/7.
lot B: B1 all pass, B2 never judged -> 1 pass, 1 incomplete, yields 50 %.
lot C: no DUT -> 0 / 0 / 0, yields unknown (None).
"""

from __future__ import annotations

from datetime import UTC, date, datetime
from typing import Any

import pytest
from sqlalchemy import event
from sqlalchemy.orm import Session

from gyroqual.persistence.models import (
    DatasheetLimit,
    Dut,
    GyroModel,
    Lot,
    ResultRow,
    Run,
    VerdictRow,
)

API = "/api/v1"
MANDATORY = ("4.4.2", "4.4.10", "4.4.23")
ALL_PASS = {code: "pass" for code in MANDATORY}


def _run(dut: Dut, attempt: int) -> Run:
    return Run(
        dut_id=dut.id,
        kind="static",
        attempt=attempt,
        status="analyzed",
        sha256=f"{dut.id:032d}{attempt:032d}",
        filename=f"{dut.serial_number}-{attempt}.csv",
        format="csv",
        size_bytes=10,
        output_unit="LSB",
        n_samples=10,
        meta={},
        conditions={},
    )


def _bias_instability(dut_id: int, run_id: int | None = None) -> ResultRow:
    """A 4.4.21 result of 36 +/- 3.6 deg/h (0.01 deg/s)."""
    return ResultRow(
        dut_id=dut_id,
        run_id=run_id,
        key="bias_instability",
        item="4.4.21",
        clause="5.4.5.3",
        value=36.0,
        unit="deg/h",
        uncertainty=3.6,
        algorithm_version="t",
        version=1,
        inputs={},
    )


def _setup(session: Session) -> dict[str, Any]:
    model = GyroModel(
        part_number="DISP-1", manufacturer="Virtual", iec_category=1, output_kind="LSB"
    )
    session.add(model)
    session.flush()
    lots = {code: Lot(model_id=model.id, lot_code=f"L-{code}") for code in "ABC"}
    limits = {
        code: DatasheetLimit(
            model_id=model.id,
            item_code=code,
            min=0.0,
            max=1.0,
            unit=unit,
            effective_from=date(2025, 1, 1),
        )
        for code, unit in (
            ("4.4.2", "LSB/(deg/s)"),
            ("4.4.10", "LSB"),
            ("4.4.23", "Hz"),
            ("4.4.6", "%"),
            ("4.4.21", "deg/s"),
        )
    }
    session.add_all([*lots.values(), *limits.values()])
    session.flush()
    plan: dict[str, tuple[str, dict[str, str], bool]] = {
        "A1": ("A", ALL_PASS, False),
        "A2": ("A", {**ALL_PASS, "4.4.2": "marginal"}, False),
        "A3": ("A", {**ALL_PASS, "4.4.10": "fail", "4.4.21": "pass"}, False),
        "A4": ("A", {**ALL_PASS, "4.4.23": "not_measured"}, False),
        "A5": ("A", {**ALL_PASS, "4.4.6": "inconclusive"}, False),
        "A6": ("A", {**ALL_PASS, "4.4.10": "fail"}, True),
        "A7": ("A", {"4.4.2": "pass", "4.4.10": "pass"}, False),
        "A8": ("A", ALL_PASS, False),
        "B1": ("B", ALL_PASS, False),
        "B2": ("B", {}, False),
    }
    duts = {
        serial: Dut(model_id=model.id, lot_id=lots[lot].id, serial_number=serial, golden=golden)
        for serial, (lot, _, golden) in plan.items()
    }
    session.add_all(duts.values())
    session.flush()
    # bias instability of A3 measured in deg/h (36 +/- 3.6), judged in deg/s (0.01)
    bi = _bias_instability(duts["A3"].id)
    session.add(bi)
    session.flush()
    rows = []
    for serial, (_, verdicts, _) in plan.items():
        for code, verdict in verdicts.items():
            rows.append(
                VerdictRow(
                    dut_id=duts[serial].id,
                    item=code,
                    limit_id=limits[code].id,
                    limit_version=1,
                    verdict=verdict,
                    reason=f"{serial} {code} {verdict}",
                    decision_rule="simple",
                    value=0.01 if code == "4.4.21" else 0.5,
                    unit=limits[code].unit,
                    result_id=bi.id if code == "4.4.21" else None,
                )
            )
    # A7's 4.4.23 failed once; that verdict is superseded and no current one replaces it
    rows.append(
        VerdictRow(
            dut_id=duts["A7"].id,
            item="4.4.23",
            limit_id=limits["4.4.23"].id,
            limit_version=1,
            verdict="fail",
            reason="old",
            decision_rule="simple",
            superseded_at=datetime(2025, 6, 1, tzinfo=UTC),
        )
    )
    session.add_all([*rows, _run(duts["A8"], 1), _run(duts["A8"], 2)])
    session.commit()
    return {"model": model, "lots": lots, "duts": duts}


def _lot(body: dict[str, Any], code: str) -> dict[str, Any]:
    return next(x for x in body["items"] if x["lot_code"] == f"L-{code}")


def test_lots_list_counts_and_yields(session: Session, client: Any) -> None:
    s = _setup(session)
    body = client.get(f"{API}/lots", params={"model_id": s["model"].id}).json()
    a, b, c = _lot(body, "A"), _lot(body, "B"), _lot(body, "C")
    assert a["counts"] == {"pass": 3, "fail": 1, "incomplete": 3, "golden": 1}
    assert a["yield_pct"]["final"] == pytest.approx(100 * 3 / 7)
    assert a["yield_pct"]["first_pass"] == pytest.approx(100 * 2 / 7)
    assert b["counts"] == {"pass": 1, "fail": 0, "incomplete": 1, "golden": 0}
    assert b["yield_pct"] == {"first_pass": 50.0, "final": 50.0}
    assert c["counts"] == {"pass": 0, "fail": 0, "incomplete": 0, "golden": 0}
    assert c["yield_pct"] == {"first_pass": None, "final": None}
    # the single lot answers the same
    one = client.get(f"{API}/lots/{s['lots']['A'].id}").json()
    assert (one["counts"], one["yield_pct"]) == (a["counts"], a["yield_pct"])


def test_lots_list_costs_the_same_queries_for_more_duts(
    session: Session, client: Any, engine: Any
) -> None:
    s = _setup(session)
    statements: list[str] = []

    def count(*args: Any) -> None:
        statements.append(str(args[2]))

    def queries() -> int:
        statements.clear()
        event.listen(engine, "before_cursor_execute", count)
        try:
            r = client.get(f"{API}/lots", params={"model_id": s["model"].id})
        finally:
            event.remove(engine, "before_cursor_execute", count)
        assert r.status_code == 200
        return len(statements)

    before = queries()
    assert before >= 3  # the count, the page of lots, the grouped verdicts (the listener sees them)
    # 30 more DUTs in lot B and 2 more lots: the page still costs the same statements
    limits = {
        x.item_code: x for x in session.query(DatasheetLimit).filter_by(model_id=s["model"].id)
    }
    more = [Lot(model_id=s["model"].id, lot_code=f"L-D{i}") for i in range(2)]
    session.add_all(more)
    session.flush()
    extra = [
        Dut(model_id=s["model"].id, lot_id=lot.id, serial_number=f"X{lot.id}-{i}")
        for lot in (s["lots"]["B"], *more)
        for i in range(10)
    ]
    session.add_all(extra)
    session.flush()
    session.add_all(
        VerdictRow(
            dut_id=d.id,
            item=code,
            limit_id=limits[code].id,
            limit_version=1,
            verdict="pass",
            reason="",
            decision_rule="simple",
        )
        for d in extra
        for code in MANDATORY
    )
    session.commit()
    assert queries() == before
    body = client.get(f"{API}/lots", params={"model_id": s["model"].id}).json()
    assert _lot(body, "B")["counts"]["pass"] == 11


def test_lot_verdicts_page_by_dut(session: Session, client: Any) -> None:
    s = _setup(session)
    lot_a = s["lots"]["A"].id
    first = client.get(f"{API}/lots/{lot_a}/verdicts", params={"limit": 3}).json()
    assert first["total"] == 8 and first["mandatory"] == list(MANDATORY)
    assert [d["serial_number"] for d in first["items"]] == ["A1", "A2", "A3"]
    a1, a2, a3 = first["items"]
    assert (a1["verdict"], a2["verdict"], a3["verdict"]) == ("pass", "pass", "fail")
    assert a2["warnings"] == ["4.4.2 nominal scale factor: marginal: A2 4.4.2 marginal"]
    assert a3["reasons"] == ["4.4.10 nominal bias: fail: A3 4.4.10 fail"]
    bi = next(i for i in a3["items"] if i["item"] == "4.4.21")
    # 3.6 deg/h = 0.001 deg/s: the uncertainty follows the value into the limit's unit
    assert (bi["value"], bi["unit"], bi["mandatory"]) == (0.01, "deg/s", False)
    assert bi["uncertainty"] == pytest.approx(0.001)
    rest = client.get(f"{API}/lots/{lot_a}/verdicts", params={"limit": 3, "offset": 6}).json()
    assert [d["serial_number"] for d in rest["items"]] == ["A7", "A8"]
    a7 = rest["items"][0]
    assert a7["verdict"] == "incomplete" and [i["item"] for i in a7["items"]] == ["4.4.10", "4.4.2"]
    assert a7["reasons"] == [
        "4.4.23 frequency band (mandatory): no datasheet limit to judge against"
    ]
    assert client.get(f"{API}/lots/999999/verdicts").status_code == 404


def test_lot_summary_costs_the_same_queries_for_more_duts(
    session: Session, client: Any, engine: Any
) -> None:
    """The summary of a lot of hundreds of DUTs reads runs, results and limits once for the
    lot, not once per DUT (lots of hundreds of DUTs)."""
    s = _setup(session)
    lot_a = s["lots"]["A"]
    statements: list[str] = []

    def count(*args: Any) -> None:
        statements.append(str(args[2]))

    def summary() -> tuple[int, dict[str, Any]]:
        statements.clear()
        event.listen(engine, "before_cursor_execute", count)
        try:
            r = client.get(f"{API}/lots/{lot_a.id}/summary")
        finally:
            event.remove(engine, "before_cursor_execute", count)
        assert r.status_code == 200, r.text
        return len(statements), r.json()

    before, body = summary()
    assert body["n_duts"] == 7  # A1..A8 less the golden A6
    # 20 more DUTs, each retested (attempts 1 and 2) with a 4.4.21 result on attempt 2
    extra = [
        Dut(model_id=s["model"].id, lot_id=lot_a.id, serial_number=f"AX{i}") for i in range(20)
    ]
    session.add_all(extra)
    session.flush()
    runs = [_run(d, attempt) for d in extra for attempt in (1, 2)]
    session.add_all(runs)
    session.flush()
    session.add_all(_bias_instability(r.dut_id, r.id) for r in runs if r.attempt == 2)
    session.commit()
    after, body = summary()
    assert after == before
    assert body["n_duts"] == 27
    # 36 deg/h = 0.01 deg/s against [0, 1] deg/s: the item statistics hold the 20 new DUTs
    # (and A3's own 36 deg/h result)
    assert body["items"]["4.4.21"]["n"] == 21
    assert body["items"]["4.4.21"]["mean"] == pytest.approx(0.01)
