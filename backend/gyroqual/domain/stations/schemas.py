"""Request and response shapes for stations and equipment."""

from __future__ import annotations

from datetime import date
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.deletion import DeletedOut
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.pagination import DbId
from gyroqual.limits import Notes
from gyroqual.persistence.models import Equipment

EquipmentKind = Literal[
    "rate_table",
    "thermal_chamber",
    "data_logger",
    "power_supply",
    "reference_rate_sensor",
    "other",
]
CalibrationStatus = Literal["valid", "past_due", "no_due_date"]


class StationCreate(InputModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=100)
    location: str = Field(default="", max_length=200)
    notes: Notes = ""


class Calibration(InputModel):
    model_config = ConfigDict(extra="forbid")
    calibration_certificate: str | None = Field(default=None, max_length=100)
    calibrated_on: date | None = None
    calibration_due_on: date | None = None


class EquipmentCreate(Calibration):
    station_id: DbId | None = None
    kind: EquipmentKind
    manufacturer: str = Field(default="", max_length=100)
    model: str = Field(default="", max_length=100)
    serial_number: str = Field(min_length=1, max_length=100)


class EquipmentOut(DeletedOut):
    id: int
    station_id: int | None
    kind: str
    manufacturer: str
    model: str
    serial_number: str
    calibration_certificate: str | None
    calibrated_on: date | None
    calibration_due_on: date | None
    calibration_status: CalibrationStatus = Field(description="on the date asked (default today)")
    past_due: bool
    days_to_due: int | None = Field(description="negative when past due")

    @classmethod
    def of(cls, e: Equipment, on_date: date) -> EquipmentOut:
        due = e.calibration_due_on
        past = e.is_calibration_due(on_date)
        status: CalibrationStatus = (
            "no_due_date" if due is None else "past_due" if past else "valid"
        )
        return cls(
            id=e.id,
            station_id=e.station_id,
            kind=e.kind,
            manufacturer=e.manufacturer,
            model=e.model,
            serial_number=e.serial_number,
            calibration_certificate=e.calibration_certificate,
            calibrated_on=e.calibrated_on,
            calibration_due_on=due,
            calibration_status=status,
            past_due=past,
            days_to_due=None if due is None else (due - on_date).days,
            **DeletedOut.fields_of(e),
        )


class StationOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    name: str
    location: str
    notes: str


class StationDetail(StationOut):
    equipment: list[EquipmentOut]
