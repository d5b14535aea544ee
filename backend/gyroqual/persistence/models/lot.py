"""``lots``: a manufacturing lot of one gyro model."""

from __future__ import annotations

from datetime import date, datetime

from sqlalchemy import Date, DateTime, ForeignKey, Integer, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._soft_delete import SoftDeletable


class Lot(SoftDeletable, Base):
    __tablename__ = "lots"
    __table_args__ = (UniqueConstraint("model_id", "lot_code"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    model_id: Mapped[int] = mapped_column(
        ForeignKey("gyro_models.id", ondelete="RESTRICT"), index=True
    )
    lot_code: Mapped[str] = mapped_column(String(100))
    size: Mapped[int | None] = mapped_column(Integer, nullable=True)
    manufactured_on: Mapped[date | None] = mapped_column(Date, nullable=True)
    received_on: Mapped[date | None] = mapped_column(Date, nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
