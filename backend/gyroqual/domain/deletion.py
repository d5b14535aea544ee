"""Soft deletion: a record that bears on qualification is never hard-deleted.

Deleting stamps ``deleted_at`` / ``deleted_by`` / ``deleted_reason`` on the row; listings
hide it by default, nothing it refers to or that refers to it changes (nothing cascades),
and the audit trail records a ``soft-delete`` entry with the reason.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Any

from pydantic import BaseModel, Field
from sqlalchemy.orm import Session

from gyroqual.domain.actor import actor_of
from gyroqual.domain.audit import because
from gyroqual.domain.errors import Conflict, InvalidInput
from gyroqual.domain.timestamps import UtcDatetime
from gyroqual.persistence.models import SoftDeletable


class DeleteIn(BaseModel):
    """The body of a DELETE: why the record is deleted (required)."""

    reason: str | None = Field(
        default=None, max_length=2000, description="why (required: kept on the record and audit)"
    )


class DeletedOut(BaseModel):
    """The soft-deletion fields of an API shape (None while the record is live)."""

    deleted_at: UtcDatetime | None = None
    deleted_by: str | None = None
    deleted_reason: str | None = None

    @staticmethod
    def fields_of(row: SoftDeletable) -> dict[str, Any]:
        return {
            "deleted_at": row.deleted_at,
            "deleted_by": row.deleted_by,
            "deleted_reason": row.deleted_reason,
        }


def soft_delete(*, session: Session, row: SoftDeletable, what: str, data: DeleteIn | None) -> None:
    """Mark ``row`` (named ``what`` in messages) deleted with the request's reason.

    Raises InvalidInput (field ``reason``) without a reason, Conflict when already deleted.
    """
    reason = (data.reason if data else None) or ""
    if not reason.strip():
        raise InvalidInput(f"a reason is required to delete {what}", field="reason")
    if row.deleted_at is not None:
        raise Conflict(f"{what} was deleted already ({row.deleted_at:%Y-%m-%d})")
    with because(session, reason):
        row.deleted_at = datetime.now(UTC)
        row.deleted_by = actor_of(session).name
        row.deleted_reason = reason.strip()
