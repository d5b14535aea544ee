"""Queries on ``equipment``."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import date

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Equipment
from gyroqual.persistence.repositories._paging import page


def get(session: Session, equipment_id: int) -> Equipment | None:
    return session.get(Equipment, equipment_id)


def by_serial(session: Session, serial_number: str) -> Sequence[Equipment]:
    """The live (not soft-deleted) instruments with ``serial_number``."""
    stmt = select(Equipment).where(
        Equipment.serial_number == serial_number, Equipment.deleted_at.is_(None)
    )
    return session.scalars(stmt.order_by(Equipment.id)).all()


def find(session: Session, *, kind: str, serial_number: str) -> Equipment | None:
    stmt = select(Equipment).where(Equipment.kind == kind, Equipment.serial_number == serial_number)
    return session.scalars(stmt).first()


def list_all(
    session: Session,
    *,
    station_id: int | None = None,
    kind: str | None = None,
    past_due_on: date | None = None,
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Equipment], int]:
    """A page of equipment, optionally of one station or kind, or only items past due on a date;
    soft-deleted items only with ``include_deleted``."""
    stmt = select(Equipment).order_by(Equipment.id)
    if not include_deleted:
        stmt = stmt.where(Equipment.deleted_at.is_(None))
    if station_id is not None:
        stmt = stmt.where(Equipment.station_id == station_id)
    if kind is not None:
        stmt = stmt.where(Equipment.kind == kind)
    if past_due_on is not None:
        stmt = stmt.where(Equipment.calibration_due_on < past_due_on)
    return page(session, stmt, limit=limit, offset=offset)


def list_for_station(session: Session, station_id: int) -> Sequence[Equipment]:
    """Every live instrument of a station (a station holds a handful)."""
    stmt = (
        select(Equipment)
        .where(Equipment.station_id == station_id, Equipment.deleted_at.is_(None))
        .order_by(Equipment.id)
    )
    return session.scalars(stmt).all()


def add(session: Session, equipment: Equipment) -> Equipment:
    session.add(equipment)
    session.flush()
    return equipment
