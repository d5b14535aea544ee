"""``verdicts``: one judgement of one DUT item against one datasheet limit version.

``result_id`` is the result version judged (NULL when the item was not measured);
``limit_id`` and ``limit_version`` the datasheet limit row and its version; ``decision_rule``
the ISO 14253-1 rule used (simple or guarded). ``value``, ``unit`` and
``expanded_uncertainty`` are the judged value in the limit's unit. A re-judgement (new
result version, new limit version) adds rows and stamps ``superseded_at`` on the old ones;
the current verdict of (DUT, item) has ``superseded_at`` NULL.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import (
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    func,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

VERDICT_VALUES = ("pass", "marginal", "fail", "inconclusive", "not_measured")
DECISION_RULES = ("simple", "guarded")


class VerdictRow(Base):
    """One verdict version of one item of one DUT."""

    __tablename__ = "verdicts"
    __table_args__ = (
        CheckConstraint(
            "verdict IN ('pass', 'marginal', 'fail', 'inconclusive', 'not_measured')",
            name="verdict",
        ),
        CheckConstraint("decision_rule IN ('simple', 'guarded')", name="decision_rule"),
        Index("ix_verdicts_current", "dut_id", "item", "superseded_at"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    dut_id: Mapped[int] = mapped_column(ForeignKey("duts.id", ondelete="CASCADE"), index=True)
    item: Mapped[str] = mapped_column(String(16))
    result_id: Mapped[int | None] = mapped_column(
        ForeignKey("results.id", ondelete="SET NULL"), index=True, nullable=True
    )
    limit_id: Mapped[int] = mapped_column(
        ForeignKey("datasheet_limits.id", ondelete="RESTRICT"), index=True
    )
    limit_version: Mapped[int] = mapped_column(Integer)
    verdict: Mapped[str] = mapped_column(String(16))
    reason: Mapped[str] = mapped_column(Text, default="")
    decision_rule: Mapped[str] = mapped_column(String(16), default="simple")
    value: Mapped[float | None] = mapped_column(Float, nullable=True)
    unit: Mapped[str | None] = mapped_column(String(32), nullable=True)
    expanded_uncertainty: Mapped[float | None] = mapped_column(Float, nullable=True)
    superseded_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
