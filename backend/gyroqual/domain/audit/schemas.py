"""API shapes of the audit trail."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.timestamps import UtcDatetime

AuditAction = Literal["create", "update", "delete", "soft-delete"]


class AuditEntryOut(BaseModel):
    """One audit entry: who, when (UTC), which record, what changed (before/after), why."""

    model_config = ConfigDict(from_attributes=True)
    id: int = Field(description="place in the hash chain, from 1")
    at: UtcDatetime
    actor_kind: Literal["user", "token", "system"]
    actor_id: int | None
    actor_name: str
    record_type: str = Field(description="the table, e.g. datasheet_limits")
    record_id: str = Field(description="the row's primary key (comma-separated if composite)")
    action: AuditAction
    before: dict[str, Any] | None = Field(description="changed fields before (None: created)")
    after: dict[str, Any] | None = Field(description="changed fields after (None: deleted)")
    reason: str | None
    prev_hash: str
    hash: str = Field(description="SHA-256 of prev_hash + the entry's canonical JSON")


class AuditFacetsOut(BaseModel):
    record_types: list[str] = Field(description="record types the trail records")
    actors: list[str] = Field(description="names of the actors that appear in the trail")
