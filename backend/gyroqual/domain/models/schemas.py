"""Request and response shapes for gyro models and datasheet limits."""

from __future__ import annotations

from datetime import date
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.catalogue.schemas import MissingItemOut
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.timestamps import UtcDatetime
from gyroqual.limits import Notes


class GyroModelCreate(InputModel):
    model_config = ConfigDict(extra="forbid")
    part_number: str = Field(min_length=1, max_length=100)
    manufacturer: str = Field(min_length=1, max_length=100)
    iec_category: Literal[1, 2, 3] = Field(description="IEC 62047-20 Table 1 category")
    output_kind: Literal["V", "LSB", "dps"]
    ratiometric: bool = False
    notes: Notes = ""


class GyroModelOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    part_number: str
    manufacturer: str
    iec_category: int
    output_kind: str
    ratiometric: bool
    notes: str
    created_at: UtcDatetime | None


class LimitValues(InputModel):
    """The values of one limit version; at least one of min, typ, max."""

    model_config = ConfigDict(extra="forbid")
    min: float | None = Field(default=None, allow_inf_nan=False)
    typ: float | None = Field(default=None, allow_inf_nan=False)
    max: float | None = Field(default=None, allow_inf_nan=False)
    unit: str = Field(min_length=1, max_length=32)
    note: Notes = ""
    definition: str | None = Field(
        default=None,
        max_length=100,
        description="how the vendor defines the item (vocabulary: GET /catalogue/definitions)",
    )
    warning_band_pct: float | None = Field(
        default=None, ge=0, le=100, description="band inside the limits that gives 'marginal'"
    )
    effective_from: date | None = Field(
        default=None,
        description="defaults to today (UTC); not after today: a version applies once saved",
    )


class LimitVersion(LimitValues):
    """A new version of a limit (``PUT``): the values and why the limit changes."""

    reason: str | None = Field(
        default=None,
        max_length=2000,
        description="why the limit changes (required: kept on the audit entry)",
    )


class LimitCreate(LimitValues):
    item_code: str = Field(min_length=1, max_length=16, description="IEC item, e.g. 4.4.20")


class LimitOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    model_id: int
    item_code: str
    item_name: str = ""
    min: float | None
    typ: float | None
    max: float | None
    unit: str
    note: str
    definition: str | None
    warning_band_pct: float | None
    version: int
    effective_from: date
    superseded_at: UtcDatetime | None
    unused_columns: list[str] = Field(
        default_factory=list,
        description="columns given that the catalogue says this item does not use",
    )


class ModelLimitsOut(BaseModel):
    model_id: int
    iec_category: int
    limits: list[LimitOut]
    missing_mandatory: list[MissingItemOut] = Field(
        description="items mandatory for the model's category that have no current limit"
    )
