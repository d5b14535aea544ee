"""Queries on ``audit_entries`` (append-only; written only through :func:`append`)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from datetime import datetime
from typing import Any

from sqlalchemy import Row, Select, insert, select, text
from sqlalchemy.engine import Connection
from sqlalchemy.orm import Session

from gyroqual.persistence.models import GENESIS_HASH, AuditAnchor, AuditEntry
from gyroqual.persistence.repositories._paging import page

#: pg_advisory_xact_lock key of the chain ("audit" in ASCII): one writer extends it at a time
CHAIN_LOCK_KEY = 0x6175646974


def lock_chain_head(conn: Connection) -> tuple[int, str]:
    """Take the chain for this transaction and return the last entry's (id, hash).

    PostgreSQL: a transaction-scoped advisory lock, held until commit or rollback, so the
    next writer reads this transaction's entries as the head (READ COMMITTED takes a new
    snapshot per statement). SQLite: the transaction already holds the database's one write
    lock (it wrote the audited rows). ``(0, GENESIS_HASH)`` on an empty trail.
    """
    if conn.dialect.name == "postgresql":
        conn.execute(text("SELECT pg_advisory_xact_lock(:key)"), {"key": CHAIN_LOCK_KEY})
    head = conn.execute(
        select(AuditEntry.id, AuditEntry.hash).order_by(AuditEntry.id.desc()).limit(1)
    ).first()
    return (0, GENESIS_HASH) if head is None else (int(head[0]), str(head[1]))


def head(session: Session) -> tuple[int, str]:
    """The last committed entry's (id, hash), without taking the chain; ``(0, GENESIS_HASH)``
    on an empty trail."""
    row = session.execute(
        select(AuditEntry.id, AuditEntry.hash).order_by(AuditEntry.id.desc()).limit(1)
    ).first()
    return (0, GENESIS_HASH) if row is None else (int(row[0]), str(row[1]))


def add_anchor(session: Session, anchor: AuditAnchor) -> None:
    session.add(anchor)
    session.flush()


def anchors(session: Session) -> Sequence[AuditAnchor]:
    """Every anchor, oldest first."""
    return session.scalars(select(AuditAnchor).order_by(AuditAnchor.id)).all()


def append(conn: Connection, rows: Sequence[dict[str, Any]]) -> None:
    """Insert chained entries in one executemany (Core: no ORM events, no identity map)."""
    if rows:
        conn.execute(insert(AuditEntry), list(rows))


def _filtered(
    *,
    record_type: str | None = None,
    record_id: str | None = None,
    actor: str | None = None,
    since: datetime | None = None,
    until: datetime | None = None,
    action: str | None = None,
) -> Select[AuditEntry]:  # type: ignore[type-var]
    stmt: Select[AuditEntry] = select(AuditEntry)  # type: ignore[assignment]
    if record_type is not None:
        stmt = stmt.where(AuditEntry.record_type == record_type)
    if record_id is not None:
        stmt = stmt.where(AuditEntry.record_id == record_id)
    if actor is not None:
        stmt = stmt.where(AuditEntry.actor_name == actor)
    if since is not None:
        stmt = stmt.where(AuditEntry.at >= since)
    if until is not None:
        stmt = stmt.where(AuditEntry.at < until)
    if action is not None:
        stmt = stmt.where(AuditEntry.action == action)
    return stmt


def search(
    session: Session, *, limit: int, offset: int, newest_first: bool = True, **filters: Any
) -> tuple[Sequence[AuditEntry], int]:
    """One page of the entries matching ``filters`` (see :func:`_filtered`) and their count."""
    order = AuditEntry.id.desc() if newest_first else AuditEntry.id
    return page(session, _filtered(**filters).order_by(order), limit=limit, offset=offset)


def iter_matching(session: Session, *, batch: int = 1000, **filters: Any) -> Iterator[Row[Any]]:
    """Every entry matching ``filters`` as plain rows (not ORM objects: the session's identity
    map does not grow), oldest first, ``batch`` rows per query."""
    table = AuditEntry.__table__
    after = 0
    while True:
        stmt = _filtered(**filters).where(AuditEntry.id > after).order_by(AuditEntry.id)
        rows = session.execute(stmt.with_only_columns(*table.c).limit(batch)).all()
        if not rows:
            return
        yield from rows
        after = int(rows[-1].id)


def actor_names(session: Session) -> list[str]:
    return list(session.scalars(select(AuditEntry.actor_name).distinct().order_by("actor_name")))
