"""``datasheet_limits``: one versioned datasheet limit of a model for one IEC item (4.4.x).

Limits are never overwritten: a change adds a row with ``version + 1`` and stamps the
previous row's ``superseded_at``. The current limit of an item has ``superseded_at`` NULL.
"""

from __future__ import annotations

from datetime import date, datetime

from sqlalchemy import (
    Date,
    DateTime,
    Float,
    ForeignKey,
    Integer,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base


class DatasheetLimit(Base):
    """min/typ/max of an IEC item for a model, with the vendor's ``definition`` of it."""

    __tablename__ = "datasheet_limits"
    __table_args__ = (UniqueConstraint("model_id", "item_code", "version"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    model_id: Mapped[int] = mapped_column(
        ForeignKey("gyro_models.id", ondelete="CASCADE"), index=True
    )
    item_code: Mapped[str] = mapped_column(String(16))
    min: Mapped[float | None] = mapped_column(Float, nullable=True)
    typ: Mapped[float | None] = mapped_column(Float, nullable=True)
    max: Mapped[float | None] = mapped_column(Float, nullable=True)
    unit: Mapped[str] = mapped_column(String(32))
    note: Mapped[str] = mapped_column(Text, default="")
    definition: Mapped[str | None] = mapped_column(String(64), nullable=True)
    warning_band_pct: Mapped[float | None] = mapped_column(Float, nullable=True)
    version: Mapped[int] = mapped_column(Integer, default=1)
    effective_from: Mapped[date] = mapped_column(Date)
    superseded_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
