"""The audit trail: entries in the same transaction, reasons, savepoints, bulk
statements, the hash chain, append-only triggers and ``gyroqual verify-audit``."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from datetime import UTC, datetime

import pytest
from sqlalchemy import select, text
from sqlalchemy.exc import DBAPIError
from sqlalchemy.orm import Session
from tests.conftest import PG_ADMIN_URL

from gyroqual.cli import main as cli_main
from gyroqual.domain.actor import Actor, act_as
from gyroqual.domain.audit import because
from gyroqual.domain.audit.chain import entry_hash
from gyroqual.domain.audit.service import verify_chain
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import AuditEntry, GyroModel, Lot, ResultRow, ResultSeriesRow
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.scratch import scratch_database


def _entries(session: Session, after_id: int = 0) -> list[AuditEntry]:
    return list(
        session.scalars(select(AuditEntry).where(AuditEntry.id > after_id).order_by(AuditEntry.id))
    )


def _head(session: Session) -> int:
    return int(session.scalar(select(AuditEntry.id).order_by(AuditEntry.id.desc()).limit(1)) or 0)


def _model(tag: str = "A") -> GyroModel:
    return GyroModel(
        part_number=f"AUD-{tag}", manufacturer="Audit", iec_category=1, output_kind="dps"
    )


def test_create_update_delete_are_recorded_with_actor_and_reason(session: Session) -> None:
    start = _head(session)
    act_as(session, Actor("user", 7, "e.engineer", "engineer"))
    model = _model()
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code="L-1", size=12)
    session.add(lot)
    session.commit()
    assert _entries(session, start) and all(
        e.actor_name == "e.engineer" for e in _entries(session, start)
    )

    with because(session, "lot code mistyped at receipt"):
        lot.lot_code = "L-01"
        lot.size = 12  # unchanged: not recorded
    session.commit()
    session.delete(lot)
    session.commit()

    got = [(e.record_type, e.record_id, e.action) for e in _entries(session, start)]
    assert got == [
        ("gyro_models", str(model.id), "create"),
        ("lots", str(lot.id), "create"),
        ("lots", str(lot.id), "update"),
        ("lots", str(lot.id), "delete"),
    ]
    created, updated, deleted = _entries(session, start)[1:]
    assert created.before is None and created.after is not None
    assert created.after["lot_code"] == "L-1" and created.after["size"] == 12
    assert (updated.before, updated.after) == ({"lot_code": "L-1"}, {"lot_code": "L-01"})
    assert updated.reason == "lot code mistyped at receipt"
    assert created.reason is None and deleted.reason is None
    assert deleted.after is None and deleted.before is not None
    assert deleted.before["lot_code"] == "L-01"
    assert (updated.actor_kind, updated.actor_id) == ("user", 7)
    # one transaction's entries take one time, in UTC, and chain onto each other
    assert (
        abs(
            (
                updated.at.replace(tzinfo=updated.at.tzinfo or UTC) - datetime.now(UTC)
            ).total_seconds()
        )
        < 60
    )
    for prev, e in zip(_entries(session, start), _entries(session, start)[1:], strict=False):
        assert e.prev_hash == prev.hash and e.id == prev.id + 1
        assert entry_hash(e.prev_hash, e.__dict__) == e.hash
    assert verify_chain(session=session).ok


def test_rolled_back_work_leaves_no_entry(session: Session) -> None:
    start = _head(session)
    session.add(_model("kept"))
    with session.begin_nested():
        session.add(_model("savepoint-kept"))
        session.flush()
    with pytest.raises(RuntimeError), session.begin_nested():
        session.add(_model("savepoint-undone"))
        session.flush()
        raise RuntimeError
    session.commit()
    names = [e.after["part_number"] for e in _entries(session, start) if e.after]
    assert names == ["AUD-kept", "AUD-savepoint-kept"]

    session.add(_model("rolled-back"))
    session.flush()
    session.rollback()
    session.add(_model("next"))
    session.commit()
    names = [e.after["part_number"] for e in _entries(session, start) if e.after]
    assert names == ["AUD-kept", "AUD-savepoint-kept", "AUD-next"]
    assert [e.actor_kind for e in _entries(session, start)] == ["system"] * 3


def test_bulk_supersede_and_series_blobs(session: Session) -> None:
    """supersede_rows is one UPDATE statement: each row it stamps gets its entry; a series'
    arrays are stored as their SHA-256 and size, not as values."""
    model = _model("bulk")
    session.add(model)
    session.flush()
    from gyroqual.persistence.models import Dut, Run

    dut = Dut(model_id=model.id, serial_number="AUD-1")
    session.add(dut)
    session.flush()
    run = Run(
        dut_id=dut.id,
        kind="static",
        sha256="0" * 64,
        filename="r.csv",
        format="csv",
        size_bytes=1,
        n_samples=1,
    )
    session.add(run)
    session.flush()
    rows = [
        ResultRow(
            dut_id=dut.id,
            run_id=run.id,
            key=k,
            item="4.4.6",
            clause="5.4.5",
            value=1.0 + n,
            unit="deg/h",
            algorithm_version="t",
            inputs={"n": n},
        )
        for n, k in enumerate(("bias", "bias_instability"))
    ]
    results_repo.add_all(session, rows)
    series = ResultSeriesRow(
        run_id=run.id, name="allan", algorithm_version="t", data={"tau_s": list(range(1000))}
    )
    results_repo.add_series(session, [series])
    session.commit()
    start = _head(session)
    at = datetime(2026, 12, 16, 12, 0, tzinfo=UTC)
    with because(session, "re-analysis: new fixture"):
        assert results_repo.supersede(session, ids=[r.id for r in rows], at=at) == 2
        assert results_repo.supersede_series(session, run_id=run.id, at=at) == 1
    session.commit()
    got = _entries(session, start)
    assert sorted((e.record_type, e.record_id) for e in got) == sorted(
        [
            ("results", str(rows[0].id)),
            ("results", str(rows[1].id)),
            ("result_series", str(series.id)),
        ]
    )
    for e in got:
        assert e.action == "update" and e.reason == "re-analysis: new fixture"
        assert e.before == {"superseded_at": None}
        assert e.after is not None and e.after["superseded_at"].startswith("2026-12-16")
    created = session.scalars(
        select(AuditEntry).where(
            AuditEntry.record_type == "result_series", AuditEntry.action == "create"
        )
    ).all()
    data = [e.after["data"] for e in created if e.after and e.after.get("name") == "allan"][-1]
    assert set(data) == {"sha256", "size"} and data["size"] > 1000


def _tamper(url: str, sql: str) -> None:
    engine = make_engine(url)
    try:
        with engine.begin() as conn:
            conn.execute(text("ALTER TABLE audit_entries DISABLE TRIGGER USER"))
            conn.execute(text(sql))
            conn.execute(text("ALTER TABLE audit_entries ENABLE TRIGGER USER"))
    finally:
        engine.dispose()


@pytest.fixture
def chain_url() -> Iterator[str]:
    with scratch_database(PG_ADMIN_URL, "gyroqual_test_audit") as url:
        upgrade_head(url)
        yield url


def _commit_models(url: str, n: int, tag: str) -> None:
    engine = make_engine(url)
    try:
        factory = make_session_factory(engine)
        for i in range(n):
            with factory() as s:
                s.add(_model(f"{tag}-{i}"))
                s.commit()
    finally:
        engine.dispose()


@pytest.mark.postgres
def test_the_apps_connection_cannot_change_or_delete_entries(chain_url: str) -> None:
    _commit_models(chain_url, 2, "ro")
    engine = make_engine(chain_url)
    try:
        for sql in (
            "UPDATE audit_entries SET reason = 'x' WHERE id = 1",
            "DELETE FROM audit_entries WHERE id = 2",
            "TRUNCATE audit_entries",
        ):
            with pytest.raises(DBAPIError, match="append-only"), engine.begin() as conn:
                conn.execute(text(sql))
        with Session(engine) as s:
            assert [e.reason for e in _entries(s)] == [None, None]
    finally:
        engine.dispose()


def test_triggers_refuse_update_and_delete_on_both_backends(session: Session) -> None:
    session.add(_model("tr"))
    session.commit()
    head = _head(session)
    for sql in (
        "UPDATE audit_entries SET reason = 'x' WHERE id = :id",
        "DELETE FROM audit_entries WHERE id = :id",
    ):
        with pytest.raises(DBAPIError, match="append-only"), session.begin_nested():
            session.execute(text(sql), {"id": head})
    assert session.get(AuditEntry, head) is not None


@pytest.mark.postgres
def test_verify_audit_names_the_first_broken_entry(
    chain_url: str, capsys: pytest.CaptureFixture[str]
) -> None:
    _commit_models(chain_url, 5, "chain")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 0
    assert "5 entries, chain intact" in capsys.readouterr().out

    _tamper(chain_url, "UPDATE audit_entries SET actor_name = 'someone else' WHERE id = 3")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 1
    out = capsys.readouterr().out
    assert "chain broken at entry 3: hash does not match the entry's content" in out, out

    # recomputing the changed entry's hash does not help: the next one no longer links
    engine = make_engine(chain_url)
    with Session(engine) as s:
        e3 = s.get(AuditEntry, 3)
        assert e3 is not None
        forged = entry_hash(e3.prev_hash, e3.__dict__)
    engine.dispose()
    _tamper(chain_url, f"UPDATE audit_entries SET hash = '{forged}' WHERE id = 3")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 1
    assert "chain broken at entry 4: prev_hash is not the hash" in capsys.readouterr().out

    _tamper(chain_url, "DELETE FROM audit_entries WHERE id >= 3")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 0
    capsys.readouterr()
    _commit_models(chain_url, 2, "more")
    _tamper(chain_url, "DELETE FROM audit_entries WHERE id = 1")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 1
    assert "chain broken at entry 2: entry 1 is missing" in capsys.readouterr().out


@pytest.mark.postgres
def test_concurrent_writers_keep_one_linear_chain(chain_url: str) -> None:
    """Four writers committing at once: every entry is kept and the chain has no fork."""
    errors: list[BaseException] = []

    def writer(tag: str) -> None:
        try:
            _commit_models(chain_url, 10, tag)
        except BaseException as exc:  # pragma: no cover - reported below
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(f"w{i}",)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not errors, errors
    engine = make_engine(chain_url)
    try:
        with Session(engine) as s:
            check = verify_chain(session=s)
            assert check.ok, check
            assert check.entries == 40
            assert len({e.hash for e in _entries(s)}) == 40
    finally:
        engine.dispose()
