"""``results``: one computed characteristic (an ``analysis.results.Result``), versioned.

A row belongs to a DUT and, when one run produced it, to that run (``run_id``); DUT-level
characteristics computed from several runs (``compute_dut``) have ``run_id`` NULL.
Results are never overwritten: a re-analysis adds rows with ``version + 1`` and stamps
``superseded_at`` on the rows it replaces, so a verdict's ``result_id`` always shows the
version it used. The current result of (run or DUT, key, qualifier) has ``superseded_at`` NULL.
``qualifier`` is ``""`` when the result has none (so it takes part in unique constraints).
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Index,
    Integer,
    String,
    Text,
    UniqueConstraint,
    func,
    text,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._types import JSONType

RESULT_STATUSES = ("ok", "inconclusive")


class ResultRow(Base):
    """One version of one result of a run (or of a DUT, ``run_id`` NULL)."""

    __tablename__ = "results"
    __table_args__ = (
        UniqueConstraint("run_id", "key", "qualifier", "version"),
        CheckConstraint("status IN ('ok', 'inconclusive')", name="status"),
        CheckConstraint("version >= 1", name="version"),
        CheckConstraint("status = 'inconclusive' OR value IS NOT NULL", name="ok_has_value"),
        Index(
            "uq_results_dut_level",
            "dut_id",
            "key",
            "qualifier",
            "version",
            unique=True,
            postgresql_where=text("run_id IS NULL"),
            sqlite_where=text("run_id IS NULL"),
        ),
        Index("ix_results_current", "dut_id", "item", "superseded_at"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    dut_id: Mapped[int] = mapped_column(ForeignKey("duts.id", ondelete="CASCADE"), index=True)
    run_id: Mapped[int | None] = mapped_column(
        ForeignKey("runs.id", ondelete="CASCADE"), index=True, nullable=True
    )
    key: Mapped[str] = mapped_column(String(64))
    item: Mapped[str] = mapped_column(String(16))
    clause: Mapped[str] = mapped_column(String(32))
    qualifier: Mapped[str] = mapped_column(String(100), default="")
    value: Mapped[float | None] = mapped_column(Float, nullable=True)
    unit: Mapped[str] = mapped_column(String(32))
    uncertainty: Mapped[float | None] = mapped_column(Float, nullable=True)
    status: Mapped[str] = mapped_column(String(16), default="ok")
    reason: Mapped[str | None] = mapped_column(Text, nullable=True)
    inputs: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    algorithm_version: Mapped[str] = mapped_column(String(32))
    version: Mapped[int] = mapped_column(Integer, default=1)
    superseded_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
