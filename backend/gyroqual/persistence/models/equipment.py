"""``equipment``: test equipment with its calibration (IEC 62047-20 Annex A)."""

from __future__ import annotations

from datetime import date

from sqlalchemy import CheckConstraint, Date, ForeignKey, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._soft_delete import SoftDeletable

EQUIPMENT_KINDS = (
    "rate_table",
    "thermal_chamber",
    "data_logger",
    "power_supply",
    "reference_rate_sensor",
    "other",
)


class Equipment(SoftDeletable, Base):
    """One instrument; a run recorded with it after ``calibration_due_on`` is flagged."""

    __tablename__ = "equipment"
    __table_args__ = (
        CheckConstraint(
            "kind IN ('rate_table', 'thermal_chamber', 'data_logger', 'power_supply', "
            "'reference_rate_sensor', 'other')",
            name="kind",
        ),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    station_id: Mapped[int | None] = mapped_column(
        ForeignKey("stations.id", ondelete="SET NULL"), index=True, nullable=True
    )
    kind: Mapped[str] = mapped_column(String(32))
    manufacturer: Mapped[str] = mapped_column(String(100), default="")
    model: Mapped[str] = mapped_column(String(100), default="")
    serial_number: Mapped[str] = mapped_column(String(100))
    calibration_certificate: Mapped[str | None] = mapped_column(String(100), nullable=True)
    calibrated_on: Mapped[date | None] = mapped_column(Date, nullable=True)
    calibration_due_on: Mapped[date | None] = mapped_column(Date, nullable=True)

    def is_calibration_due(self, on_date: date) -> bool:
        """True when ``on_date`` is after the calibration due date (Annex A): a run recorded
        with this instrument on ``on_date`` is accepted and flagged.

        Equipment without a due date is not past due (nothing to check against); equipment
        is still in calibration on its due date itself.
        """
        return self.calibration_due_on is not None and on_date > self.calibration_due_on
