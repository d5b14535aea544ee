"""Request and response shapes for lots."""

from __future__ import annotations

from datetime import date
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.inputs import InputModel
from gyroqual.domain.pagination import DbId, Page
from gyroqual.domain.timestamps import UtcDatetime
from gyroqual.persistence.repositories.lots import LotRow

LotState = Literal["none", "planned", "active", "complete", "closed"]


class LotCreate(InputModel):
    model_config = ConfigDict(extra="forbid")
    model_id: DbId
    lot_code: str = Field(min_length=1, max_length=100)
    size: int | None = Field(
        default=None, ge=1, le=1_000_000, description="number of DUTs in the lot"
    )
    manufactured_on: date | None = None
    received_on: date | None = None


class LotOut(BaseModel):
    id: int
    model_id: int
    part_number: str
    manufacturer: str
    iec_category: int
    lot_code: str
    size: int | None
    manufactured_on: date | None
    received_on: date | None
    created_at: UtcDatetime | None
    state: LotState = Field(description="status of the lot's newest campaign, 'none' without")
    dut_count: int

    @classmethod
    def of(cls, row: LotRow) -> LotOut:
        lot, model = row.lot, row.model
        return cls(
            id=lot.id,
            model_id=lot.model_id,
            part_number=model.part_number,
            manufacturer=model.manufacturer,
            iec_category=model.iec_category,
            lot_code=lot.lot_code,
            size=lot.size,
            manufactured_on=lot.manufactured_on,
            received_on=lot.received_on,
            created_at=lot.created_at,
            state=row.state,  # type: ignore[arg-type]
            dut_count=row.dut_count,
        )


LotPage = Page[LotOut]
