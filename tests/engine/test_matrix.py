"""Campaign matrix, re-judging after a limit change, golden-unit trend (on both backends)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, date, datetime, timedelta
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import event
from sqlalchemy.orm import Session

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.analysis.dut import process_run
from gyroqual.domain.analysis.judging import item_trend_service
from gyroqual.domain.analysis.matrix import (
    campaign_matrix,
    golden_trend,
    matrix_version,
    rejudge_model,
)
from gyroqual.domain.analysis.schemas import CampaignMatrixOut
from gyroqual.domain.errors import NotFound
from gyroqual.domain.figures.service import lot_allan_overlay
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import (
    Campaign,
    DatasheetLimit,
    Dut,
    GyroModel,
    Lot,
    PlanMeasurement,
    TestPlan,
)
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate

# The default virtual gyro's sweep: initial scale factor variation +1.72 % (simulator truth)


def _setup(session: Session):  # type: ignore[no-untyped-def]
    model = GyroModel(part_number="SIM-M", manufacturer="Virtual", iec_category=2, output_kind="V")
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code="L-M", size=3)
    plan = TestPlan(name="qual", model_id=model.id, version=1)
    session.add_all([lot, plan])
    session.flush()
    duts = [
        Dut(model_id=model.id, lot_id=lot.id, serial_number=s, golden=(s == "G-1"))
        for s in ("A-1", "A-2", "G-1")
    ]
    sweep = PlanMeasurement(
        plan_id=plan.id, ordinal=1, kind="rate_sweep", label="sweep", conditions={}
    )
    static = PlanMeasurement(plan_id=plan.id, ordinal=2, kind="static", label="bias", conditions={})
    campaign = Campaign(code="C-M", plan_id=plan.id, lot_id=lot.id, status="active")
    limit = DatasheetLimit(
        model_id=model.id,
        item_code="4.4.3",
        min=-1.0,
        max=1.0,
        unit="%",
        effective_from=date(2025, 1, 1),
    )
    session.add_all([*duts, sweep, static, campaign, limit])
    session.flush()
    return model, lot, duts, sweep, static, campaign, limit


def _upload(session: Session, settings: Settings, tmp: Path, serial: str, seed: int) -> int:
    sim = simulate("rate_sweep", seed=seed, dut=serial)
    meta = dict(sim.meta, campaign="C-M")
    path = tmp / f"{serial}_{seed}.csv"
    write_run_csv(sim, path)
    run, _ = ingest_run(
        session=session, settings=settings, upload_path=path, filename=path.name, meta=meta
    )
    return run.id


def test_matrix_states(session: Session, settings: Settings, tmp_path: Path) -> None:
    _, _, duts, sweep, static, campaign, _ = _setup(session)
    a1, a2, g1 = duts
    r1 = _upload(session, settings, tmp_path, "A-1", 1)
    process_run(session=session, run_id=r1)  # +1.72 % outside +/-1 %: 4.4.3 fails
    _upload(session, settings, tmp_path, "A-2", 2)  # stored, not analysed yet
    r3 = _upload(session, settings, tmp_path, "G-1", 3)
    bad = runs_repo.get(session, r3)
    assert bad is not None
    bad.conditions = {**bad.conditions, "settle_time_s": -1.0}  # the analysis rejects it
    session.flush()
    process_run(session=session, run_id=r3)
    m = campaign_matrix(session=session, campaign_id=campaign.id)
    assert m.dut_ids == (a1.id, a2.id, g1.id) and m.plan_measurement_ids == (sweep.id, static.id)
    c = m.cell(a1.id, sweep.id)
    assert (c.state, c.run_id, c.items) == ("fail", r1, ("4.4.3",))
    assert c.failed == ("4.4.3",)  # the cell names the item it fails on
    assert c.result_ids and len(c.verdict_ids) == 1
    assert m.cell(a1.id, static.id).state == "pending"
    assert m.cell(a2.id, sweep.id).state == "uploaded"
    err = m.cell(g1.id, sweep.id)
    assert err.state == "error" and "settle_time_s" in (err.error or "")
    out = CampaignMatrixOut.model_validate(m)
    assert [c.state for c in out.cells if c.dut_id == a1.id] == ["fail", "pending"]
    assert [c.failed for c in out.cells if c.dut_id == a1.id] == [["4.4.3"], []]
    with pytest.raises(NotFound):
        campaign_matrix(session=session, campaign_id=10**9)


def test_matrix_cell_of_a_multi_level_measurement(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    """A sweep at TBASE fails 4.4.3 (+1.72 %, limit +/-1 %); the same plan measurement's
    sweep at 85 degC (another level, Table 5: attempt 1 of its own) must not hide it."""
    _, _, duts, sweep, _, campaign, _ = _setup(session)
    a1 = duts[0]
    r1 = _upload(session, settings, tmp_path, "A-1", 1)
    process_run(session=session, run_id=r1)
    sim = simulate("rate_sweep", seed=2, dut="A-1", temp_degc=85.0)
    path = tmp_path / "a1_85.csv"
    write_run_csv(sim, path)
    hot, _ = ingest_run(
        session=session,
        settings=settings,
        upload_path=path,
        filename=path.name,
        meta=dict(sim.meta, campaign="C-M"),
    )
    assert (hot.plan_measurement_id, hot.attempt) == (sweep.id, 1)  # a level, not a retest

    def cell():  # type: ignore[no-untyped-def]
        return campaign_matrix(session=session, campaign_id=campaign.id).cell(a1.id, sweep.id)

    c = cell()
    assert (c.state, c.run_id, c.attempts) == ("uploaded", hot.id, (r1, hot.id))
    process_run(session=session, run_id=hot.id)
    c = cell()
    # both levels analysed: the TBASE level's failing 4.4.3 stays in the cell
    assert (c.state, c.items, c.failed) == ("fail", ("4.4.3",), ("4.4.3",))
    r1_results = {r.id for r in results_repo.current_for_run(session, run_id=r1)}
    assert r1_results <= set(c.result_ids)
    # the TBASE level analysed again and failing in analysis: the cell says error, with it
    bad = runs_repo.get(session, r1)
    assert bad is not None
    bad.status, bad.error_message = "failed", "settle_time_s: too long for the step"
    session.flush()
    c = cell()
    assert (c.state, c.run_id, c.error) == ("error", r1, "settle_time_s: too long for the step")


def _widen_limit(session: Session, model: GyroModel, limit: DatasheetLimit) -> None:
    """The vendor widens 4.4.3 to +/-2.5 % (limit version 2): +1.72 % passes."""
    limit.superseded_at = datetime.now(UTC) - timedelta(seconds=1)
    session.add(
        DatasheetLimit(
            model_id=model.id,
            item_code="4.4.3",
            min=-2.5,
            max=2.5,
            unit="%",
            version=2,
            effective_from=date(2026, 1, 1),
        )
    )
    session.flush()


def test_rejudge_open_lots_only(session: Session, settings: Settings, tmp_path: Path) -> None:
    model, lot, duts, sweep, _, campaign, limit = _setup(session)
    r1 = _upload(session, settings, tmp_path, "A-1", 1)
    process_run(session=session, run_id=r1)
    _widen_limit(session, model, limit)
    # a closed (signed) lot keeps its verdicts
    assert rejudge_model(session=session, model_id=model.id, closed_lot_ids=[lot.id]) == {}
    (v,) = verdicts_repo.current_for_dut(session, dut_id=duts[0].id)
    assert (v.verdict, v.limit_version) == ("fail", 1)
    out = rejudge_model(session=session, model_id=model.id)
    assert set(out) == {d.id for d in duts}
    (v,) = verdicts_repo.current_for_dut(session, dut_id=duts[0].id)
    assert (v.verdict, v.limit_version) == ("pass", 2)
    m = campaign_matrix(session=session, campaign_id=campaign.id)
    assert m.cell(duts[0].id, sweep.id).state == "pass"


def test_golden_trend(session: Session, settings: Settings, tmp_path: Path) -> None:
    model, _, duts, *_ = _setup(session)
    for seed in (5, 6):
        process_run(session=session, run_id=_upload(session, settings, tmp_path, "G-1", seed))
    process_run(session=session, run_id=_upload(session, settings, tmp_path, "A-1", 7))
    trend = golden_trend(session=session, model_id=model.id, key="scale_factor")
    # the golden unit's two sweeps, not A-1's; each slope within 0.1 % of the true 0.006714
    assert [p.dut_id for p in trend] == [duts[2].id, duts[2].id]
    assert all(
        p.unit == "V/(deg/s)" and p.value == pytest.approx(0.0067135, rel=1e-3) for p in trend
    )


def test_item_trend_across_lots(session: Session, settings: Settings, tmp_path: Path) -> None:
    model, lot, *_ = _setup(session)
    lot2 = Lot(model_id=model.id, lot_code="L-M2", size=1)
    session.add(lot2)
    session.flush()
    session.add(Dut(model_id=model.id, lot_id=lot2.id, serial_number="B-1"))
    session.flush()
    process_run(session=session, run_id=_upload(session, settings, tmp_path, "A-1", 1))
    sim = simulate("rate_sweep", seed=2, dut="B-1")
    path = tmp_path / "b1.csv"
    write_run_csv(sim, path)
    run, _ = ingest_run(
        session=session, settings=settings, upload_path=path, filename="b1.csv", meta=sim.meta
    )
    process_run(session=session, run_id=run.id)
    trend = item_trend_service(session=session, model_id=model.id, item="4.4.3")
    assert [lot_id for lot_id, _ in trend] == [lot.id, lot2.id]
    # one DUT per lot, each near the true +1.72 % (slope noise ~0.01 percentage point)
    assert all(st.n == 1 and st.mean == pytest.approx(1.72, abs=0.03) for _, st in trend)


def test_lot_allan_overlay(session: Session, settings: Settings, tmp_path: Path) -> None:
    model, lot, *_ = _setup(session)
    session.add(
        DatasheetLimit(
            model_id=model.id,
            item_code="4.4.21",
            max=10.0,
            unit="deg/h",
            definition="allan_min_raw",
            effective_from=date(2025, 1, 1),
        )
    )
    session.flush()
    assert lot_allan_overlay(session=session, lot_id=lot.id) is None  # no static run yet
    for seed, serial in ((1, "A-1"), (2, "G-1")):
        sim = simulate("static", seed=seed, dut=serial, warmup_s=10.0, data_length_s=120.0)
        path = tmp_path / f"{serial}.csv"
        write_run_csv(sim, path)
        run, _ = ingest_run(
            session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        assert process_run(session=session, run_id=run.id).run.status == "analyzed"
    fig = lot_allan_overlay(session=session, lot_id=lot.id)
    assert fig is not None
    names = [t["name"] for t in fig["data"]]
    assert names[:2] == ["A-1", "G-1 (golden)"]
    limit = fig["data"][2]
    assert limit["meta"]["item"] == "4.4.21" and set(limit["y"]) == {10.0}  # raw minimum: as stated
    assert fig["layout"]["xaxis"]["type"] == "log" and fig["layout"]["yaxis"]["type"] == "log"


@contextmanager
def _statements(session: Session) -> Iterator[list[str]]:
    """The SQL statements the session's connection runs inside the block."""
    seen: list[str] = []
    conn = session.connection()

    def count(*args: Any) -> None:
        seen.append(str(args[2]))

    event.listen(conn, "before_cursor_execute", count)
    try:
        yield seen
    finally:
        event.remove(conn, "before_cursor_execute", count)


def test_matrix_costs_the_same_statements_for_more_duts(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    """The matrix reads the lot's runs, results and verdicts once, not once per DUT
    (lots of hundreds of DUTs; the campaign page polls it)."""
    model, lot, duts, sweep, _, campaign, _ = _setup(session)
    process_run(session=session, run_id=_upload(session, settings, tmp_path, "A-1", 1))
    with _statements(session) as sql:
        before = campaign_matrix(session=session, campaign_id=campaign.id)
    n_before = len(sql)
    session.add_all(
        Dut(model_id=model.id, lot_id=lot.id, serial_number=f"B-{i}") for i in range(10)
    )
    session.flush()
    _upload(session, settings, tmp_path, "B-0", 2)  # stored, not analysed
    with _statements(session) as sql:
        after = campaign_matrix(session=session, campaign_id=campaign.id)
    assert len(sql) == n_before
    assert len(after.dut_ids) == len(before.dut_ids) + 10 == 13
    assert after.cell(duts[0].id, sweep.id).state == "fail"  # +1.72 % outside +/-1 %
    b0 = next(d for d in after.dut_ids if d not in before.dut_ids)
    assert after.cell(b0, sweep.id).state == "uploaded"


def test_matrix_version_follows_every_change(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    model, lot, duts, sweep, _, campaign, limit = _setup(session)
    # another lot of the same model and plan: its runs are not this campaign's business
    other = Lot(model_id=model.id, lot_code="L-O", size=1)
    session.add(other)
    session.flush()
    session.add(Dut(model_id=model.id, lot_id=other.id, serial_number="O-1"))
    session.flush()

    def version() -> str:
        return matrix_version(session=session, campaign_id=campaign.id)

    v0 = version()
    assert version() == v0  # nothing changed: the same token
    with _statements(session) as sql:
        version()
    assert 1 <= len(sql) <= 3  # the campaign and two aggregates, whatever the lot size
    seen = {v0}

    def changed() -> str:
        v = version()
        assert v not in seen
        seen.add(v)
        return v

    r1 = _upload(session, settings, tmp_path, "A-1", 1)  # a new run: pending -> uploaded
    changed()
    run = runs_repo.get(session, r1)
    assert run is not None
    run.status = "queued"  # a status change within the same clock tick of updated_at
    session.flush()
    changed()
    process_run(session=session, run_id=r1)  # analysed, results and a failing verdict
    assert (
        campaign_matrix(session=session, campaign_id=campaign.id).cell(duts[0].id, sweep.id).state
        == "fail"
    )
    v_analysed = changed()
    # the other lot's upload leaves the token alone
    sim = simulate("rate_sweep", seed=9, dut="O-1")
    path = tmp_path / "o1.csv"
    write_run_csv(sim, path)
    ingest_run(
        session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
    )
    assert version() == v_analysed
    # a new limit version and re-judging: new verdict rows, the cell turns to pass
    _widen_limit(session, model, limit)
    rejudge_model(session=session, model_id=model.id)
    changed()
    session.add(Dut(model_id=model.id, lot_id=lot.id, serial_number="A-3"))  # a new row
    session.flush()
    changed()
    with pytest.raises(NotFound):
        matrix_version(session=session, campaign_id=10**9)


def test_matrix_route_etag_304(
    session: Session, settings: Settings, client: Any, tmp_path: Path
) -> None:
    _, _, duts, sweep, _, campaign, _ = _setup(session)
    session.commit()
    url = f"/api/v1/campaigns/{campaign.id}/matrix"
    first = client.get(url)
    assert first.status_code == 200
    body = first.json()
    etag = first.headers["etag"]
    assert etag == f'"{body["version"]}"' and first.headers["cache-control"] == "no-cache"
    assert {c["state"] for c in body["cells"]} == {"pending"}
    # nothing changed: 304, no body, the same ETag (also when it is one of several)
    same = client.get(url, headers={"If-None-Match": f'"stale", {etag}'})
    assert (same.status_code, same.content, same.headers["etag"]) == (304, b"", etag)
    r1 = _upload(session, settings, tmp_path, "A-1", 1)
    session.commit()
    after = client.get(url, headers={"If-None-Match": etag})
    assert after.status_code == 200 and after.headers["etag"] != etag
    cell = next(
        c
        for c in after.json()["cells"]
        if c["dut_id"] == duts[0].id and c["plan_measurement_id"] == sweep.id
    )
    assert (cell["state"], cell["run_id"], cell["run_url"], cell["failed"]) == (
        "uploaded",
        r1,
        f"/api/v1/runs/{r1}",
        [],
    )
    missing = client.get("/api/v1/campaigns/999999/matrix", headers={"If-None-Match": etag})
    assert missing.status_code == 404
