"""Queries on ``datasheet_limits`` (versioned: the current row has ``superseded_at`` NULL)."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import DatasheetLimit


def current(session: Session, *, model_id: int, item_code: str) -> DatasheetLimit | None:
    stmt = select(DatasheetLimit).where(
        DatasheetLimit.model_id == model_id,
        DatasheetLimit.item_code == item_code,
        DatasheetLimit.superseded_at.is_(None),
    )
    return session.scalars(stmt).one_or_none()


def versions(session: Session, *, model_id: int, item_code: str) -> Sequence[DatasheetLimit]:
    """Every version of one item's limit, oldest first."""
    stmt = (
        select(DatasheetLimit)
        .where(DatasheetLimit.model_id == model_id, DatasheetLimit.item_code == item_code)
        .order_by(DatasheetLimit.version)
    )
    return session.scalars(stmt).all()


def list_for_model(
    session: Session, *, model_id: int, history: bool = False
) -> Sequence[DatasheetLimit]:
    """The model's current limits (or every version with ``history``), by item then version."""
    stmt = select(DatasheetLimit).where(DatasheetLimit.model_id == model_id)
    if not history:
        stmt = stmt.where(DatasheetLimit.superseded_at.is_(None))
    rows = session.scalars(stmt).all()
    return sorted(rows, key=lambda r: (_code_key(r.item_code), r.version))


def _code_key(code: str) -> tuple[int, ...]:
    return tuple(int(p) if p.isdigit() else 0 for p in code.split("."))


def add(session: Session, limit: DatasheetLimit) -> DatasheetLimit:
    session.add(limit)
    session.flush()
    return limit
