"""``audit_entries``: the append-only audit trail of qualification records.

One row per create, update, (soft) delete of an audited record, written in the same
transaction as the change by :mod:`gyroqual.domain.audit`. ``id`` is the entry's place in
the chain (assigned by the writer under the chain lock, so two writers cannot fork it);
``hash`` covers ``prev_hash`` followed by the entry's canonical JSON, by the rule of its
``chain_version`` (:mod:`gyroqual.domain.audit.chain`: 1 unkeyed SHA-256, 2 HMAC-SHA256
under the audit key), so a changed or removed entry breaks the chain (``gyroqual
verify-audit``). Triggers refuse UPDATE and DELETE on the table (migration 0012_audit), and
on SQLite an INSERT of an id or hash that exists (``INSERT OR REPLACE``, an UPSERT; migration
0017_audit_mac).

``before`` / ``after`` are JSON text (not JSONB), so they read back exactly as hashed.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    JSON,
    BigInteger,
    CheckConstraint,
    DateTime,
    Index,
    Integer,
    SmallInteger,
    String,
    Text,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

AUDIT_ACTIONS = ("create", "update", "delete", "soft-delete")
ACTOR_KINDS = ("user", "token", "system")
#: ``prev_hash`` of the first entry
GENESIS_HASH = "0" * 64


class AuditEntry(Base):
    """Who (actor), when (``at``, UTC), what (record type and id), how (action), the changed
    fields ``before`` and ``after``, and why (``reason``)."""

    __tablename__ = "audit_entries"
    __table_args__ = (
        CheckConstraint("action IN ('create', 'update', 'delete', 'soft-delete')", name="action"),
        CheckConstraint("actor_kind IN ('user', 'token', 'system')", name="actor_kind"),
        Index("ix_audit_entries_record", "record_type", "record_id"),
    )

    id: Mapped[int] = mapped_column(
        BigInteger().with_variant(Integer, "sqlite"), primary_key=True, autoincrement=False
    )
    at: Mapped[datetime] = mapped_column(DateTime(timezone=True), index=True)
    actor_kind: Mapped[str] = mapped_column(String(16))
    actor_id: Mapped[int | None] = mapped_column(Integer, nullable=True)
    actor_name: Mapped[str] = mapped_column(String(200), index=True)
    record_type: Mapped[str] = mapped_column(String(64))
    record_id: Mapped[str] = mapped_column(String(64))
    action: Mapped[str] = mapped_column(String(16))
    before: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    after: Mapped[dict[str, Any] | None] = mapped_column(JSON, nullable=True)
    reason: Mapped[str | None] = mapped_column(Text, nullable=True)
    prev_hash: Mapped[str] = mapped_column(String(64))
    hash: Mapped[str] = mapped_column(String(64), unique=True)
    chain_version: Mapped[int] = mapped_column(SmallInteger, default=2, server_default="1")
    """The rule of ``hash``: 1 unkeyed SHA-256 (entries before migration 0017), 2 keyed."""
