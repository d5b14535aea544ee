"""``duts``: one device under test, a serial number of a model, in a lot."""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import (
    Boolean,
    CheckConstraint,
    DateTime,
    ForeignKey,
    Integer,
    String,
    UniqueConstraint,
    func,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._soft_delete import SoftDeletable

INPUT_AXES = ("x", "y", "z")


class Dut(SoftDeletable, Base):
    """A DUT. ``input_axis`` is the package axis that is the input axis (x|y|z);
    ``input_axis_definition`` says how it is mounted (e.g. "z, pin 1 up")."""

    __tablename__ = "duts"
    __table_args__ = (
        UniqueConstraint("model_id", "serial_number"),
        CheckConstraint("input_axis IN ('x', 'y', 'z')", name="input_axis"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    model_id: Mapped[int] = mapped_column(
        ForeignKey("gyro_models.id", ondelete="RESTRICT"), index=True
    )
    lot_id: Mapped[int | None] = mapped_column(
        ForeignKey("lots.id", ondelete="RESTRICT"), index=True, nullable=True
    )
    serial_number: Mapped[str] = mapped_column(String(100), index=True)
    input_axis: Mapped[str] = mapped_column(String(1), default="z")
    input_axis_definition: Mapped[str] = mapped_column(String(200), default="")
    golden: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
