"""Soft deletion: records that bear on qualification are never hard-deleted."""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import DateTime, String, Text
from sqlalchemy.orm import Mapped, mapped_column


class SoftDeletable:
    """``deleted_at`` (UTC), ``deleted_by`` (the actor's name) and ``deleted_reason``; a row
    with ``deleted_at`` set is hidden from listings and kept with everything it refers to."""

    deleted_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    deleted_by: Mapped[str | None] = mapped_column(String(200), nullable=True)
    deleted_reason: Mapped[str | None] = mapped_column(Text, nullable=True)

    @property
    def is_deleted(self) -> bool:
        return self.deleted_at is not None
