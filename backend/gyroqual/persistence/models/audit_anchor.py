"""``audit_anchors``: the audit chain's head as recorded by the records that rely on it.

A signed disposition (each signature), a stored report (and its evidence bundle, which
carries the same head in ``audit-head.json``) records how many entries the chain had and
the last one's ``hash`` when it was made; ``kind = 'switch'`` is the head at the change to the
keyed chain (migration 0017_audit_mac: entries up to ``entries`` are unkeyed). ``gyroqual
verify-audit`` checks the chain against every anchor, so cutting off its last entries, or
re-chaining them, is seen as long as one anchor lies after the cut. Append-only like the
trail (triggers refuse UPDATE, DELETE, TRUNCATE, and on SQLite an INSERT of an existing id).
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import BigInteger, CheckConstraint, DateTime, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

ANCHOR_KINDS = ("switch", "disposition_signature", "stored_report")


class AuditAnchor(Base):
    __tablename__ = "audit_anchors"
    __table_args__ = (
        CheckConstraint(
            "kind IN ('switch', 'disposition_signature', 'stored_report')", name="kind"
        ),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    kind: Mapped[str] = mapped_column(String(32))
    record_id: Mapped[int | None] = mapped_column(Integer, nullable=True)
    entries: Mapped[int] = mapped_column(BigInteger().with_variant(Integer, "sqlite"))
    """How many entries the chain had (the last one's id)."""
    head: Mapped[str] = mapped_column(String(64))
    """The ``hash`` of entry ``entries`` (the genesis hash for an empty chain)."""
