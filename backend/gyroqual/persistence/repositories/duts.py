"""Queries on ``duts``."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Dut
from gyroqual.persistence.repositories._paging import page


def get(session: Session, dut_id: int) -> Dut | None:
    return session.get(Dut, dut_id)


def lock(session: Session, dut_id: int) -> None:
    """Lock the DUT's row till the end of the transaction (PostgreSQL ``FOR NO KEY UPDATE``:
    another such lock waits, inserting a run of the DUT does not; SQLite: a no-op, its one
    writer at a time serialises anyway)."""
    session.execute(select(Dut.id).where(Dut.id == dut_id).with_for_update(key_share=True))


def get_many(session: Session, ids: Iterable[int]) -> Sequence[Dut]:
    wanted = sorted(set(ids))
    if not wanted:
        return []
    return session.scalars(select(Dut).where(Dut.id.in_(wanted)).order_by(Dut.id)).all()


def by_serial(
    session: Session,
    serial_number: str,
    *,
    model_id: int | None = None,
    include_deleted: bool = False,
) -> Sequence[Dut]:
    """DUTs with ``serial_number`` (unique per model, so several across models); soft-deleted
    ones only with ``include_deleted``."""
    stmt = select(Dut).where(Dut.serial_number == serial_number)
    if not include_deleted:
        stmt = stmt.where(Dut.deleted_at.is_(None))
    if model_id is not None:
        stmt = stmt.where(Dut.model_id == model_id)
    return session.scalars(stmt.order_by(Dut.id)).all()


def list_all(
    session: Session,
    *,
    lot_id: int | None = None,
    model_id: int | None = None,
    serial_number: str | None = None,
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Dut], int]:
    """A page of DUTs (by serial number) matching the filters, and the total; soft-deleted
    DUTs only with ``include_deleted``."""
    stmt = select(Dut).order_by(Dut.serial_number, Dut.id)
    if not include_deleted:
        stmt = stmt.where(Dut.deleted_at.is_(None))
    if lot_id is not None:
        stmt = stmt.where(Dut.lot_id == lot_id)
    if model_id is not None:
        stmt = stmt.where(Dut.model_id == model_id)
    if serial_number is not None:
        stmt = stmt.where(Dut.serial_number == serial_number)
    return page(session, stmt, limit=limit, offset=offset)


def count_for_lot(session: Session, lot_id: int) -> int:
    stmt = select(func.count(Dut.id)).where(Dut.lot_id == lot_id, Dut.deleted_at.is_(None))
    return int(session.scalar(stmt) or 0)


def add(session: Session, dut: Dut) -> Dut:
    session.add(dut)
    session.flush()
    return dut
