"""``run_equipment``: the equipment a run was recorded with (IEC 62047-20 Annex A)."""

from __future__ import annotations

from sqlalchemy import Boolean, ForeignKey
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base


class RunEquipment(Base):
    """``past_due``: the equipment's calibration was past due when the run was uploaded."""

    __tablename__ = "run_equipment"

    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), primary_key=True)
    equipment_id: Mapped[int] = mapped_column(
        ForeignKey("equipment.id", ondelete="RESTRICT"), primary_key=True, index=True
    )
    past_due: Mapped[bool] = mapped_column(Boolean, default=False)
