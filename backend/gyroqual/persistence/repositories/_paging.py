"""One page of a select and the total count of rows matching it (limit/offset paging)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, TypeVar

from sqlalchemy import Select, func, select
from sqlalchemy.orm import Session

T = TypeVar("T")


def page(session: Session, stmt: Select[T], *, limit: int, offset: int) -> tuple[Sequence[T], int]:
    """Rows ``offset .. offset + limit`` of ``stmt`` (which carries its ORDER BY) and the total."""
    counted: Select[Any] = select(func.count()).select_from(stmt.order_by(None).subquery())
    total = int(session.scalar(counted) or 0)
    rows = session.scalars(stmt.limit(limit).offset(offset)).all()
    return rows, total
