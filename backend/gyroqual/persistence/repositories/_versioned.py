"""Shared writes on the versioned tables (``results``, ``verdicts``): a row is current while
its ``superseded_at`` is NULL."""

from __future__ import annotations

from collections.abc import Iterable
from datetime import datetime

from sqlalchemy import update
from sqlalchemy.orm import Session

from gyroqual.persistence.models import ResultRow, VerdictRow


def supersede_rows(
    session: Session, model: type[ResultRow] | type[VerdictRow], *, ids: Iterable[int], at: datetime
) -> int:
    """Stamp ``superseded_at = at`` on the still-current rows ``ids`` of ``model``; the number
    of rows stamped."""
    id_list = list(ids)
    if not id_list:
        return 0
    res = session.execute(
        update(model)
        .where(model.id.in_(id_list), model.superseded_at.is_(None))
        .values(superseded_at=at)
        .execution_options(synchronize_session="fetch")
    )
    return int(getattr(res, "rowcount", 0) or 0)
