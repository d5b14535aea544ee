"""The audit trail: entries in the same transaction, reasons, savepoints, bulk
statements, the hash chain, append-only triggers and ``gyroqual verify-audit``."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from datetime import UTC, datetime
from typing import Any

import pytest
from sqlalchemy import select, text
from sqlalchemy.exc import DBAPIError
from sqlalchemy.orm import Session
from tests.conftest import PG_ADMIN_URL

from gyroqual.cli import main as cli_main
from gyroqual.domain.actor import Actor, act_as
from gyroqual.domain.audit import because
from gyroqual.domain.audit.chain import KEYED, default_key, entry_hash, entry_mac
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
        assert entry_mac(default_key(), e.prev_hash, e.__dict__) == e.hash
        assert e.chain_version == KEYED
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
    assert "chain broken at entry 3: hash (MAC) does not match the entry's content" in out, out

    # recomputing the changed entry's hash without the key does not help: it is caught there
    engine = make_engine(chain_url)
    with Session(engine) as s:
        e3 = s.get(AuditEntry, 3)
        assert e3 is not None
        forged = entry_hash(e3.prev_hash, e3.__dict__)
    engine.dispose()
    _tamper(chain_url, f"UPDATE audit_entries SET hash = '{forged}' WHERE id = 3")
    assert cli_main(["verify-audit", "--database-url", chain_url]) == 1
    assert "chain broken at entry 3: hash (MAC) does not match" in capsys.readouterr().out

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


# --- tamper evidence: keyed chain, anchors, no REPLACE (docs/deployment.md "Audit trail") ----

_COLUMNS = (
    "id, at, actor_kind, actor_id, actor_name, record_type, record_id, action, before, after, "
    "reason, prev_hash, hash, chain_version"
)
_SQLITE_GUARDS = (
    "audit_entries_no_update",
    "audit_entries_no_delete",
    "audit_entries_no_replace",
    "audit_anchors_no_update",
    "audit_anchors_no_delete",
)


@pytest.fixture(params=["postgres", "sqlite"])
def trail_url(request: pytest.FixtureRequest, tmp_path: Any) -> Iterator[str]:
    """A migrated database of its own on each backend (the tests below commit and tamper)."""
    if request.param == "sqlite":
        url = f"sqlite:///{tmp_path / 'trail.db'}"
        upgrade_head(url)
        yield url
        return
    with scratch_database(PG_ADMIN_URL, "gyroqual_test_tamper") as url:
        upgrade_head(url)
        yield url


def _as_attacker(url: str, *sql: tuple[str, dict[str, Any]]) -> None:
    """Run ``sql`` as someone who can write the database file or is its owner: the
    append-only guards out of the way (PostgreSQL: disabled; SQLite: dropped)."""
    engine = make_engine(url)
    try:
        with engine.begin() as conn:
            if engine.dialect.name == "postgresql":
                conn.execute(text("ALTER TABLE audit_entries DISABLE TRIGGER USER"))
                conn.execute(text("ALTER TABLE audit_anchors DISABLE TRIGGER USER"))
            else:
                for name in _SQLITE_GUARDS:
                    conn.execute(text(f"DROP TRIGGER IF EXISTS {name}"))
            for stmt, params in sql:
                conn.execute(text(stmt), params)
            if engine.dialect.name == "postgresql":
                conn.execute(text("ALTER TABLE audit_entries ENABLE TRIGGER USER"))
                conn.execute(text("ALTER TABLE audit_anchors ENABLE TRIGGER USER"))
    finally:
        engine.dispose()


def _anchor(url: str, report_id: int) -> None:
    from gyroqual.domain.audit.service import record_anchor

    engine = make_engine(url)
    try:
        with make_session_factory(engine)() as s:
            record_anchor(session=s, kind="stored_report", record_id=report_id)
            s.commit()
    finally:
        engine.dispose()


def _trail(url: str) -> str:
    """8 entries; a stored report's anchor after entry 4 and another after entry 8."""
    _commit_models(url, 4, "t")
    _anchor(url, 1)
    _commit_models(url, 4, "u")
    _anchor(url, 2)
    return url


def _verify(url: str, capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str]:
    code = cli_main(["verify-audit", "--database-url", url, *args])
    return code, capsys.readouterr().out


def _rechain(url: str, start: int, link: Any, version: int, change: dict[str, Any]) -> None:
    """Change entry ``start`` and recompute every link from it with ``link(prev, entry)``."""
    engine = make_engine(url)
    with Session(engine) as s:
        rows = [
            {c.key: getattr(e, c.key) for c in AuditEntry.__table__.c}
            for e in s.scalars(select(AuditEntry).order_by(AuditEntry.id))
        ]
    engine.dispose()
    prev = rows[start - 2]["hash"]
    stmts = []
    for row in rows[start - 1 :]:
        if row["id"] == start:
            row.update(change)
        row["prev_hash"] = prev
        row["hash"] = prev = link(prev, row)
        stmts.append(
            (
                "UPDATE audit_entries SET actor_name = :actor_name, prev_hash = :prev_hash, "
                "hash = :hash, chain_version = :v WHERE id = :id",
                {**row, "v": version},
            )
        )
    _as_attacker(url, *stmts)


def test_sqlite_refuses_replace_and_upsert_postgres_refuses_upsert(trail_url: str) -> None:
    """INSERT OR REPLACE deletes the old row without firing DELETE triggers and an UPSERT
    rewrites it: both refused on SQLite (BEFORE INSERT trigger on an existing id or hash);
    on PostgreSQL the UPSERT's update is refused by the UPDATE trigger. The same for anchors."""
    _trail(trail_url)
    engine = make_engine(trail_url)
    rewrite = _COLUMNS.replace("reason", "'rewritten'")
    attempts = [
        f"INSERT INTO audit_entries ({_COLUMNS}) SELECT {rewrite} FROM audit_entries WHERE id = 2 "
        "ON CONFLICT (id) DO UPDATE SET reason = 'rewritten'",
        "INSERT INTO audit_anchors (id, at, kind, record_id, entries, head) "
        "SELECT id, at, kind, record_id, 1, head FROM audit_anchors WHERE kind = 'stored_report' "
        "ON CONFLICT (id) DO UPDATE SET entries = 1",
    ]
    if engine.dialect.name == "sqlite":
        attempts += [
            f"INSERT OR REPLACE INTO audit_entries ({_COLUMNS}) "
            f"SELECT {rewrite} FROM audit_entries WHERE id = 2",
            f"REPLACE INTO audit_entries ({_COLUMNS}) SELECT {rewrite} FROM audit_entries "
            "WHERE id = 3",
            "INSERT OR REPLACE INTO audit_anchors (id, at, kind, record_id, entries, head) "
            "SELECT id, at, kind, record_id, 1, head FROM audit_anchors",
        ]
    try:
        for sql in attempts:
            with pytest.raises(DBAPIError, match="append-only"), engine.begin() as conn:
                conn.execute(text(sql))
        with Session(engine) as s:
            assert [e.reason for e in _entries(s)] == [None] * 8
            assert verify_chain(session=s).ok
    finally:
        engine.dispose()


def test_a_replace_rewrite_is_detected_at_its_entry(
    trail_url: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Past the guards (the database's owner): entry 3 replaced by a row with another actor,
    its stored hash kept; verify-audit names entry 3."""
    _trail(trail_url)
    code, out = _verify(trail_url, capsys)
    assert code == 0 and "8 entries, chain intact, 2 anchors hold" in out, out
    assert "after the last anchor" not in out  # the anchor after entry 8 covers them all
    _commit_models(trail_url, 1, "late")
    out = _verify(trail_url, capsys)[1]
    assert "entries 9 to 9 are after the last anchor: a cut there would not be seen" in out
    sqlite = trail_url.startswith("sqlite")
    replace = (
        f"INSERT OR REPLACE INTO audit_entries ({_COLUMNS}) SELECT "
        + _COLUMNS.replace("actor_name", "'someone else'")
        + " FROM audit_entries WHERE id = 3"
        if sqlite
        else f"INSERT INTO audit_entries ({_COLUMNS}) SELECT {_COLUMNS} FROM audit_entries "
        "WHERE id = 3 ON CONFLICT (id) DO UPDATE SET actor_name = 'someone else'"
    )
    _as_attacker(trail_url, (replace, {}))
    code, out = _verify(trail_url, capsys)
    assert code == 1
    assert "chain broken at entry 3: hash (MAC) does not match the entry's content" in out, out


@pytest.mark.parametrize(
    "how",
    ["unkeyed function", "unkeyed, marked as the old rule", "wrong key", "right key"],
)
def test_a_rechained_rewrite_is_detected(
    trail_url: str, capsys: pytest.CaptureFixture[str], how: str
) -> None:
    """Entry 6 rewritten and every link from it recomputed, so the chain is consistent:
    with the project's unkeyed function, or marked as the pre-keyed rule, or under a wrong
    key, entry 6 itself fails its MAC rule; even with the right key (a stolen key), the
    anchor after entry 8 no longer holds (an entry from 5 to 8 was rewritten)."""
    _trail(trail_url)
    links = {
        "unkeyed function": (entry_hash, KEYED),
        "unkeyed, marked as the old rule": (entry_hash, 1),
        "wrong key": (lambda p, e: entry_mac(b"not the key", p, e), KEYED),
        "right key": (lambda p, e: entry_mac(default_key(), p, e), KEYED),
    }
    link, version = links[how]
    _rechain(trail_url, 6, link, version, {"actor_name": "someone else"})
    code, out = _verify(trail_url, capsys)
    assert code == 1
    expected = {
        "unkeyed function": "chain broken at entry 6: hash (MAC) does not match",
        "unkeyed, marked as the old rule": "chain broken at entry 6: entry is chained without "
        "the key (version 1) after the keyed chain began at entry 1",
        "wrong key": "chain broken at entry 6: hash (MAC) does not match",
        "right key": "chain broken at entry 5: entry 8 is not the head stored report 2 recorded",
    }[how]
    assert expected in out, out


def test_a_truncation_is_detected_against_the_anchors_and_a_bundle(
    trail_url: str, capsys: pytest.CaptureFixture[str], tmp_path: Any
) -> None:
    """The last entries cut off: the anchor after entry 8 names the first missing entry; with
    the anchors deleted too, an evidence bundle's audit-head.json still does."""
    import json
    import zipfile

    from gyroqual.domain.reports.bundle import AUDIT_HEAD

    _trail(trail_url)
    bundle = tmp_path / "evidence.zip"
    with zipfile.ZipFile(bundle, "w") as zf:  # the head an evidence bundle made now records
        engine = make_engine(trail_url)
        with Session(engine) as s:
            head = _entries(s)[-1]
            zf.writestr(AUDIT_HEAD, json.dumps({"entries": head.id, "head": head.hash}))
        engine.dispose()
    assert _verify(trail_url, capsys, "--bundle", str(bundle))[0] == 0
    _as_attacker(trail_url, ("DELETE FROM audit_entries WHERE id >= 7", {}))
    code, out = _verify(trail_url, capsys)
    assert code == 1
    assert (
        "chain broken at entry 7: entries 7 to 8 are missing: stored report 2 recorded 8 "
        "entries (cut off)"
    ) in out, out
    _as_attacker(trail_url, ("DELETE FROM audit_anchors WHERE kind = 'stored_report'", {}))
    assert _verify(trail_url, capsys)[0] == 0  # nothing left to see the cut by ...
    code, out = _verify(trail_url, capsys, "--bundle", str(bundle))
    assert code == 1 and "chain broken at entry 7: entries 7 to 8 are missing" in out, out
    assert f"evidence bundle {bundle} recorded 8 entries" in out


def test_deployment_refuses_to_start_without_the_audit_key(tmp_path: Any) -> None:
    from gyroqual.api.app import create_app
    from gyroqual.settings import Settings
    from gyroqual.worker.app import create_celery

    settings = Settings(mode="deployment", secret_key="s3cret", data_dir=tmp_path)
    with pytest.raises(RuntimeError, match="GYROQUAL_AUDIT_KEY must be set"):
        create_app(settings)
    with pytest.raises(RuntimeError, match="GYROQUAL_AUDIT_KEY must be set"):
        create_celery(settings)
    with pytest.raises(RuntimeError, match="GYROQUAL_AUDIT_KEY must be set"):
        settings.audit_mac_key()  # nor does any other process chain under a derived key
    keyed = settings.model_copy(update={"audit_key": "k"})
    assert keyed.audit_mac_key() == b"k"
    # the embedded demo derives its key from the secret key: never the secret key itself
    demo = Settings()
    assert demo.audit_mac_key() not in (b"", demo.secret_key.encode())


@pytest.mark.postgres
def test_the_documented_app_role_may_only_insert_and_select_audit_rows(chain_url: str) -> None:
    """docs/deployment.md "A database role for the app": with those grants the app writes its
    entries and anchors, but cannot change, delete or truncate them, nor disable the triggers
    (it owns nothing)."""
    import uuid

    from sqlalchemy.engine import make_url

    role = f"gyroqual_app_{uuid.uuid4().hex[:8]}"
    _commit_models(chain_url, 2, "role")
    owner = make_engine(chain_url)
    grants = [
        f"CREATE ROLE {role} LOGIN",
        f"GRANT USAGE ON SCHEMA public TO {role}",
        f"GRANT SELECT, INSERT, UPDATE, DELETE ON ALL TABLES IN SCHEMA public TO {role}",
        f"GRANT USAGE, SELECT ON ALL SEQUENCES IN SCHEMA public TO {role}",
        f"REVOKE UPDATE, DELETE, TRUNCATE ON audit_entries, audit_anchors FROM {role}",
    ]
    with owner.begin() as conn:
        for sql in grants:
            conn.execute(text(sql))
    app_url = make_url(chain_url).set(username=role).render_as_string(hide_password=False)
    app = make_engine(app_url)
    try:
        _commit_models(app_url, 2, "as-app")  # entries written and chained by the app role
        _anchor(app_url, 7)
        for sql in (
            "UPDATE audit_entries SET reason = 'x' WHERE id = 1",
            "DELETE FROM audit_entries WHERE id = 1",
            "TRUNCATE audit_entries",
            "DELETE FROM audit_anchors",
            "ALTER TABLE audit_entries DISABLE TRIGGER USER",
        ):
            with (
                pytest.raises(DBAPIError, match=r"permission denied|must be owner"),
                app.begin() as conn,
            ):
                conn.execute(text(sql))
        with Session(app) as s:
            check = verify_chain(session=s)
            assert check.ok and check.entries == 4 and check.anchors == 1, check
    finally:
        app.dispose()
        with owner.begin() as conn:
            conn.execute(text(f"DROP OWNED BY {role}"))
            conn.execute(text(f"DROP ROLE {role}"))
        owner.dispose()


def test_a_chain_from_before_the_keyed_rule_verifies_across_the_switch(
    trail_url: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Migration 0017_audit_mac on a trail written with the unkeyed rule: the old entries
    keep it (chain_version 1) up to the head recorded at the switch, new entries are keyed;
    verify-audit holds; a rewrite of an old entry re-chained with the unkeyed function up to
    the switch is caught where the keyed chain begins (its MAC covers the last old hash)."""
    from alembic import command

    from gyroqual.persistence.migrate import alembic_config

    command.downgrade(alembic_config(trail_url), "0016_job_queue")
    engine = make_engine(trail_url)
    prev, old = "0" * 64, []
    for n in range(1, 4):  # what the writer stored before: SHA-256 links, no key
        row = {
            "id": n,
            "at": datetime(2026, 12, 1, 12, n, tzinfo=UTC),
            "actor_kind": "system",
            "actor_id": None,
            "actor_name": "system",
            "record_type": "lots",
            "record_id": str(n),
            "action": "create",
            "before": None,
            "after": {"lot_code": f"OLD-{n}"},
            "reason": None,
            "prev_hash": prev,
        }
        row["hash"] = prev = entry_hash(prev, row)
        old.append(row)
    from sqlalchemy import JSON, DateTime, column, table

    before_0017 = table(  # the table as it was: no chain_version
        "audit_entries",
        *(column(k) for k in old[0] if k not in ("at", "before", "after")),
        column("at", DateTime(timezone=True)),
        column("before", JSON),
        column("after", JSON),
    )
    with engine.begin() as conn:
        conn.execute(before_0017.insert(), old)
    engine.dispose()
    upgrade_head(trail_url)
    _commit_models(trail_url, 2, "new")
    code, out = _verify(trail_url, capsys)
    assert code == 0 and "5 entries, chain intact" in out, out
    engine = make_engine(trail_url)
    with Session(engine) as s:
        assert [e.chain_version for e in _entries(s)] == [1, 1, 1, KEYED, KEYED]
    engine.dispose()

    _rechain(trail_url, 2, entry_hash, 1, {"actor_name": "someone else"})  # rewrites 2..5
    code, out = _verify(trail_url, capsys)
    assert code == 1
    assert "chain broken at entry 3: the unkeyed entries before the keyed chain were changed" in out
