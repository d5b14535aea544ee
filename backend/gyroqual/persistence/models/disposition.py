"""``dispositions`` and ``disposition_signatures``: a reviewer's signed decision on a lot or
one DUT.

A disposition accepts or rejects a lot (``dut_id`` NULL) or one DUT with a reason and the
SHA-256 of the results and verdicts it covers (``results_sha256``). Rows are never updated:
a disposition takes signatures (each with the signer's name, the meaning of the signature,
the time and the hash the signer saw) until it has ``required_signatures``; it is stale when
the current results no longer hash to ``results_sha256``, and a new disposition is signed.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import (
    CheckConstraint,
    DateTime,
    ForeignKey,
    Integer,
    String,
    Text,
    UniqueConstraint,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

DISPOSITION_DECISIONS = ("accept", "reject")
SIGNATURE_MEANINGS = ("reviewed", "approved")


class Disposition(Base):
    __tablename__ = "dispositions"
    __table_args__ = (
        CheckConstraint("decision IN ('accept', 'reject')", name="decision"),
        CheckConstraint("required_signatures IN (1, 2)", name="required_signatures"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    lot_id: Mapped[int] = mapped_column(ForeignKey("lots.id", ondelete="RESTRICT"), index=True)
    dut_id: Mapped[int | None] = mapped_column(
        ForeignKey("duts.id", ondelete="RESTRICT"), index=True, nullable=True
    )
    decision: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str] = mapped_column(Text)
    results_sha256: Mapped[str] = mapped_column(String(64))
    required_signatures: Mapped[int] = mapped_column(Integer, default=1)
    created_by_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="RESTRICT"))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))


class DispositionSignature(Base):
    __tablename__ = "disposition_signatures"
    __table_args__ = (
        UniqueConstraint("disposition_id", "user_id"),
        CheckConstraint("meaning IN ('reviewed', 'approved')", name="meaning"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    disposition_id: Mapped[int] = mapped_column(
        ForeignKey("dispositions.id", ondelete="RESTRICT"), index=True
    )
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="RESTRICT"))
    signer_name: Mapped[str] = mapped_column(String(200))
    meaning: Mapped[str] = mapped_column(String(16))
    results_sha256: Mapped[str] = mapped_column(String(64))
    signed_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
