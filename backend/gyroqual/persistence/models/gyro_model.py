"""``gyro_models``: a gyroscope part (part number, manufacturer, IEC category, output kind)."""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import (
    Boolean,
    CheckConstraint,
    DateTime,
    Integer,
    String,
    Text,
    UniqueConstraint,
    func,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

IEC_CATEGORIES = (1, 2, 3)
OUTPUT_KINDS = ("V", "LSB", "dps")


class GyroModel(Base):
    """A gyro model; its IEC 62047-20 category (Table 1) decides which items are mandatory."""

    __tablename__ = "gyro_models"
    __table_args__ = (
        UniqueConstraint("manufacturer", "part_number"),
        CheckConstraint("iec_category IN (1, 2, 3)", name="iec_category"),
        CheckConstraint("output_kind IN ('V', 'LSB', 'dps')", name="output_kind"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    part_number: Mapped[str] = mapped_column(String(100))
    manufacturer: Mapped[str] = mapped_column(String(100))
    iec_category: Mapped[int] = mapped_column(Integer)
    output_kind: Mapped[str] = mapped_column(String(3))
    ratiometric: Mapped[bool] = mapped_column(Boolean, default=False)
    notes: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
