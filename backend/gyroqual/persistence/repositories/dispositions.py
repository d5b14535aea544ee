"""Queries on ``dispositions`` and ``disposition_signatures`` (rows are only ever added)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from sqlalchemy import Integer, String, column, inspect, select, table
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Disposition, DispositionSignature


def get(session: Session, disposition_id: int) -> Disposition | None:
    return session.get(Disposition, disposition_id)


def for_lot(session: Session, lot_id: int) -> Sequence[Disposition]:
    """The lot's dispositions (the lot's and its DUTs'), oldest first."""
    stmt = select(Disposition).where(Disposition.lot_id == lot_id).order_by(Disposition.id)
    return session.scalars(stmt).all()


def signatures_of(session: Session, disposition_id: int) -> Sequence[DispositionSignature]:
    stmt = (
        select(DispositionSignature)
        .where(DispositionSignature.disposition_id == disposition_id)
        .order_by(DispositionSignature.signed_at, DispositionSignature.id)
    )
    return session.scalars(stmt).all()


def add(session: Session, row: Disposition | DispositionSignature) -> None:
    session.add(row)
    session.flush()


#: The audit trail's table, read here without its model: the users
#: who created or changed a run (upload, re-analysis) are the authors of its results.
_AUDIT = table(
    "audit_entries",
    column("actor_kind", String),
    column("actor_id", Integer),
    column("record_type", String),
    column("record_id", String),
)


def run_authors(session: Session, run_ids: Iterable[int]) -> set[int]:
    """The ids of the users the audit trail names as creating or changing any of the runs
    (none when the database has no audit trail)."""
    ids = sorted({str(i) for i in run_ids})
    if not ids or not inspect(session.connection()).has_table("audit_entries"):
        return set()
    stmt = (
        select(_AUDIT.c.actor_id)
        .where(
            _AUDIT.c.actor_kind == "user",
            _AUDIT.c.record_type == "runs",
            _AUDIT.c.record_id.in_(ids),
        )
        .distinct()
    )
    return {int(i) for i in session.scalars(stmt) if i is not None}
