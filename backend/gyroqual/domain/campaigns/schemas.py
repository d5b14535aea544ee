"""Request and response shapes for campaigns."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.timestamps import UtcDatetime

CampaignStatus = Literal["planned", "active", "complete", "closed"]


class CampaignCreate(BaseModel):
    model_config = ConfigDict(extra="forbid")
    code: str = Field(min_length=1, max_length=100)
    plan_id: int
    lot_id: int
    status: CampaignStatus = "planned"
    notes: str = ""


class CampaignUpdate(BaseModel):
    model_config = ConfigDict(extra="forbid")
    status: CampaignStatus | None = None
    notes: str | None = None


class CampaignOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    code: str
    plan_id: int
    lot_id: int
    status: str
    notes: str
    created_at: UtcDatetime | None
