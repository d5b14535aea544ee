"""Request and response shapes for DUTs."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

from gyroqual.domain.deletion import DeletedOut
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.pagination import DbId
from gyroqual.domain.timestamps import UtcDatetime


class DutFields(InputModel):
    model_config = ConfigDict(extra="forbid")
    serial_number: str = Field(min_length=1, max_length=100)
    input_axis: Literal["x", "y", "z"] = Field(
        default="z", description="package axis used as the input axis"
    )
    input_axis_definition: str = Field(
        default="", max_length=200, description='how it is mounted, e.g. "z, pin 1 up"'
    )
    golden: bool = Field(default=False, description="a reference unit kept for comparison")


class DutCreate(DutFields):
    model_id: DbId | None = Field(default=None, description="taken from the lot when omitted")
    lot_id: DbId | None = None


class DutUpdate(InputModel):
    """Fields of a DUT that may change; the serial number and model never do."""

    model_config = ConfigDict(extra="forbid")
    input_axis: Literal["x", "y", "z"] | None = None
    input_axis_definition: str | None = Field(default=None, max_length=200)
    golden: bool | None = Field(default=None, description="a reference unit (excluded from yield)")


class DutOut(DeletedOut):
    model_config = ConfigDict(from_attributes=True)
    id: int
    model_id: int
    lot_id: int | None
    serial_number: str
    input_axis: str
    input_axis_definition: str
    golden: bool
    created_at: UtcDatetime | None
