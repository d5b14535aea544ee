"""Request and response shapes for test plans."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.catalogue.schemas import MissingItemOut
from gyroqual.domain.deletion import DeletedOut
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.pagination import DbId
from gyroqual.domain.timestamps import UtcDatetime
from gyroqual.limits import Notes
from gyroqual.runfiles.kinds import RunKind


class MeasurementIn(InputModel):
    model_config = ConfigDict(extra="forbid")
    kind: RunKind
    label: str = Field(default="", max_length=200)
    conditions: dict[str, Any] = Field(
        default_factory=dict,
        description="specified conditions of IEC 62047-20 Tables 5 to 8 (Conditions fields)",
    )
    repeats: int = Field(default=1, ge=1, le=1000, description="runs of this measurement per DUT")


class PlanCreate(InputModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(min_length=1, max_length=100)
    model_id: DbId
    notes: Notes = ""
    measurements: list[MeasurementIn] = Field(default_factory=list)


class MeasurementOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    ordinal: int
    kind: str
    label: str
    conditions: dict[str, Any]
    repeats: int


class PlanOut(DeletedOut):
    id: int
    name: str
    model_id: int
    version: int
    notes: str
    created_at: UtcDatetime | None
    measurements: list[MeasurementOut]
    missing_items: list[MissingItemOut] = Field(
        description="items mandatory for the model's category that no measurement produces"
    )
