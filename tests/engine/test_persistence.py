"""Migration 0003 (results, verdicts) on PostgreSQL and SQLite, and the versioned rows."""

from __future__ import annotations

from datetime import UTC, date, datetime
from pathlib import Path

import pytest
from alembic import command
from sqlalchemy import inspect
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gyroqual.persistence.db import make_engine
from gyroqual.persistence.migrate import alembic_config, upgrade_head
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel, ResultRow, Run, VerdictRow
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

ENGINE_TABLES = {"results", "result_series", "verdicts"}


def _tables(url: str) -> set[str]:
    engine = make_engine(url)
    try:
        return set(inspect(engine).get_table_names())
    finally:
        engine.dispose()


def _down_up(url: str) -> None:
    upgrade_head(url)
    assert _tables(url) >= ENGINE_TABLES | {"runs"}
    command.downgrade(alembic_config(url), "0002")
    left = _tables(url)
    assert not left & ENGINE_TABLES and "runs" in left  # 0002's tables stay
    upgrade_head(url)
    assert _tables(url) >= ENGINE_TABLES


@pytest.mark.postgres
def test_0003_down_and_up_postgres(empty_pg_url: str) -> None:
    _down_up(empty_pg_url)


def test_0003_down_and_up_sqlite(tmp_path: Path) -> None:
    _down_up(f"sqlite:///{tmp_path / 'e.db'}")


def _dut_and_run(session: Session) -> tuple[Dut, Run, DatasheetLimit]:
    model = GyroModel(
        part_number="SCH16T-K01", manufacturer="Murata", iec_category=2, output_kind="LSB"
    )
    session.add(model)
    session.flush()
    dut = Dut(model_id=model.id, serial_number="SN-0001")
    limit = DatasheetLimit(
        model_id=model.id,
        item_code="4.4.21",
        max=0.5,
        unit="deg/h",
        definition="allan_min_over_0664",
        effective_from=date(2024, 1, 1),
    )
    session.add_all([dut, limit])
    session.flush()
    run = Run(
        dut_id=dut.id,
        kind="static",
        sha256="0" * 64,
        filename="static.csv",
        format="csv",
        size_bytes=10,
        n_samples=1,
    )
    session.add(run)
    session.flush()
    return dut, run, limit


def _row(dut: Dut, run: Run | None, version: int, value: float | None = 0.4, **kw) -> ResultRow:  # type: ignore[no-untyped-def]
    return ResultRow(
        dut_id=dut.id,
        run_id=None if run is None else run.id,
        key=kw.pop("key", "bias_instability"),
        item="4.4.21",
        clause="5.4.5.3",
        value=value,
        unit="deg/h",
        inputs={"tau_s": [10.0, 100.0]},
        algorithm_version="1.0",
        version=version,
        **kw,
    )


def test_result_versions_and_current(session: Session) -> None:
    dut, run, _ = _dut_and_run(session)
    results_repo.add_all(session, [_row(dut, run, 1), _row(dut, run, 1, key="arw", value=0.01)])
    assert results_repo.max_version(session, dut_id=dut.id, run_id=run.id) == 1
    now = datetime.now(UTC)
    old = results_repo.current_for_run(session, run_id=run.id)
    assert [r.key for r in old] == ["arw", "bias_instability"]
    assert results_repo.supersede(session, ids=[r.id for r in old], at=now) == 2
    results_repo.add_all(session, [_row(dut, run, 2, 0.41)])
    cur = results_repo.current_for_run(session, run_id=run.id)
    assert [(r.key, r.version, r.value) for r in cur] == [("bias_instability", 2, 0.41)]
    assert len(results_repo.history_for_run(session, run_id=run.id)) == 3
    assert cur[0].inputs == {"tau_s": [10.0, 100.0]}  # JSON round trip
    # DUT-level results (run_id NULL) have their own version sequence
    results_repo.add_all(session, [_row(dut, None, 1, key="scale_factor_temp_coefficient")])
    assert results_repo.max_version(session, dut_id=dut.id, run_id=None) == 1
    dut_level = results_repo.current_for_dut(session, dut_id=dut.id, dut_level_only=True)
    assert [r.key for r in dut_level] == ["scale_factor_temp_coefficient"]
    assert len(results_repo.current_for_dut(session, dut_id=dut.id)) == 2


def test_same_version_twice_is_refused(session: Session) -> None:
    dut, run, _ = _dut_and_run(session)
    results_repo.add_all(session, [_row(dut, run, 1)])
    with pytest.raises(IntegrityError), session.begin_nested():
        results_repo.add_all(session, [_row(dut, run, 1)])
    # also for DUT-level rows, through the partial unique index
    results_repo.add_all(session, [_row(dut, None, 1)])
    with pytest.raises(IntegrityError), session.begin_nested():
        results_repo.add_all(session, [_row(dut, None, 1)])


def test_ok_result_needs_a_value(session: Session) -> None:
    dut, run, _ = _dut_and_run(session)
    with pytest.raises(IntegrityError), session.begin_nested():
        results_repo.add_all(session, [_row(dut, run, 1, value=None)])
    results_repo.add_all(
        session, [_row(dut, run, 1, value=None, status="inconclusive", reason="too short")]
    )


def test_verdict_rows_record_result_and_limit_version(session: Session) -> None:
    dut, run, limit = _dut_and_run(session)
    (res,) = results_repo.add_all(session, [_row(dut, run, 1)])
    v = VerdictRow(
        dut_id=dut.id,
        item="4.4.21",
        result_id=res.id,
        limit_id=limit.id,
        limit_version=limit.version,
        verdict="fail",
        reason="0.602 > 0.5",
        decision_rule="simple",
        value=0.602,
        unit="deg/h",
    )
    verdicts_repo.add_all(session, [v])
    (cur,) = verdicts_repo.current_for_dut(session, dut_id=dut.id)
    assert (cur.result_id, cur.limit_id, cur.limit_version, cur.verdict) == (
        res.id,
        limit.id,
        1,
        "fail",
    )
    assert verdicts_repo.supersede(session, ids=[cur.id], at=datetime.now(UTC)) == 1
    assert verdicts_repo.current_for_dut(session, dut_id=dut.id) == []
    assert len(verdicts_repo.history_for_item(session, dut_id=dut.id, item="4.4.21")) == 1
    bad = VerdictRow(
        dut_id=dut.id, item="4.4.21", limit_id=limit.id, limit_version=1, verdict="maybe"
    )
    with pytest.raises(IntegrityError), session.begin_nested():
        verdicts_repo.add_all(session, [bad])
