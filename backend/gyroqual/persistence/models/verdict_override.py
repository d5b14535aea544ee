"""``verdict_overrides``: a reviewer's recorded decision that one stored item verdict is wrong
for a reason the data cannot show (a fixture fault in an NCR, engineering judgement).

An override names the verdict row it overrides (``verdict_id``: one version of the (DUT, item)
verdict), the computed verdict (``original_verdict``) and the verdict decided instead
(``verdict``), with the reviewer's reason. The verdict row itself is never edited. An override
applies while it is not withdrawn and its verdict row is current; once the item is re-judged
(a new result or limit version supersedes the row) it has lapsed. Withdrawing stamps
``withdrawn_at``, ``withdrawn_by_id`` (``_name``) and ``withdraw_reason``; rows are never deleted.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import CheckConstraint, DateTime, ForeignKey, Index, Integer, String, Text
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

#: The verdicts a reviewer may decide instead of the computed one (not ``not_measured``: no
#: decision makes an unmeasured item measured).
OVERRIDE_VERDICTS = ("pass", "marginal", "fail", "inconclusive")


class VerdictOverride(Base):
    """One override of one stored verdict version."""

    __tablename__ = "verdict_overrides"
    __table_args__ = (
        CheckConstraint("verdict IN ('pass', 'marginal', 'fail', 'inconclusive')", name="verdict"),
        Index("ix_verdict_overrides_dut_item", "dut_id", "item"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    verdict_id: Mapped[int] = mapped_column(
        ForeignKey("verdicts.id", ondelete="RESTRICT"), index=True
    )
    dut_id: Mapped[int] = mapped_column(ForeignKey("duts.id", ondelete="RESTRICT"))
    item: Mapped[str] = mapped_column(String(16))
    original_verdict: Mapped[str] = mapped_column(String(16))
    verdict: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str] = mapped_column(Text)
    created_by_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="RESTRICT"))
    created_by_name: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    withdrawn_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    withdrawn_by_id: Mapped[int | None] = mapped_column(
        ForeignKey("users.id", ondelete="RESTRICT"), nullable=True
    )
    withdrawn_by_name: Mapped[str | None] = mapped_column(String(200), nullable=True)
    withdraw_reason: Mapped[str | None] = mapped_column(Text, nullable=True)
