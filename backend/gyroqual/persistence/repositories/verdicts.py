"""Queries on ``verdicts`` (versioned: the current verdict of a DUT item has
``superseded_at`` NULL)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from datetime import datetime

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import VerdictRow
from gyroqual.persistence.repositories._versioned import supersede_rows


def current_for_dut(session: Session, *, dut_id: int) -> Sequence[VerdictRow]:
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id, VerdictRow.superseded_at.is_(None))
        .order_by(VerdictRow.item, VerdictRow.id)
    )
    return session.scalars(stmt).all()


def current_for_duts(session: Session, *, dut_ids: Iterable[int]) -> Sequence[VerdictRow]:
    ids = list(dut_ids)
    if not ids:
        return []
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id.in_(ids), VerdictRow.superseded_at.is_(None))
        .order_by(VerdictRow.dut_id, VerdictRow.item)
    )
    return session.scalars(stmt).all()


def history_for_dut(session: Session, *, dut_id: int) -> Sequence[VerdictRow]:
    """Every verdict of a DUT, current and superseded, by item, oldest first."""
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id)
        .order_by(VerdictRow.item, VerdictRow.id)
    )
    return session.scalars(stmt).all()


def history_for_item(session: Session, *, dut_id: int, item: str) -> Sequence[VerdictRow]:
    """Every verdict of one DUT item, oldest first."""
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id, VerdictRow.item == item)
        .order_by(VerdictRow.id)
    )
    return session.scalars(stmt).all()


def supersede(session: Session, *, ids: Iterable[int], at: datetime) -> int:
    """Stamp ``superseded_at`` on the rows ``ids``; the number of rows stamped."""
    return supersede_rows(session, VerdictRow, ids=ids, at=at)


def add_all(session: Session, rows: Sequence[VerdictRow]) -> Sequence[VerdictRow]:
    session.add_all(rows)
    session.flush()
    return rows
