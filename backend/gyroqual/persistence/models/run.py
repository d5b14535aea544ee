"""``runs``: one raw recording of one DUT for one measurement.

The original bytes live in the raw store under ``sha256``; the parsed channels are
``run_channels`` blocks. Uploading the same bytes for the same DUT and kind finds this row
again (unique ``dut_id, kind, sha256``), never a duplicate.
"""

from __future__ import annotations

from datetime import datetime
from enum import StrEnum
from typing import Any

from sqlalchemy import (
    BigInteger,
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Integer,
    String,
    Text,
    UniqueConstraint,
    func,
)
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._types import JSONType
from gyroqual.runfiles.kinds import RunKind


class RunStatus(StrEnum):
    """The status of a run's analysis; its transitions are owned by
    :mod:`gyroqual.domain.lifecycle` (the values are the REST/JSON ones)."""

    RECEIVED = "received"
    QUEUED = "queued"
    ANALYZING = "analyzing"
    ANALYZED = "analyzed"
    FAILED = "failed"


_STATUSES_SQL = ", ".join(f"'{s.value}'" for s in RunStatus)
RUN_FORMATS = ("csv", "csv.gz", "parquet")
_KINDS_SQL = ", ".join(f"'{k.value}'" for k in RunKind)


class Run(Base):
    """A run. ``attempt`` counts runs of the same measurement (DUT, kind, plan measurement)
    from 1; ``equipment_flags`` lists the equipment that was past its calibration due date
    when the run was recorded (accepted and flagged, Annex A)."""

    __tablename__ = "runs"
    __table_args__ = (
        UniqueConstraint("dut_id", "kind", "sha256"),
        CheckConstraint(f"kind IN ({_KINDS_SQL})", name="kind"),
        CheckConstraint(f"status IN ({_STATUSES_SQL})", name="status"),
        CheckConstraint("format IN ('csv', 'csv.gz', 'parquet')", name="format"),
        CheckConstraint("output_unit IN ('V', 'LSB', 'dps')", name="output_unit"),
        CheckConstraint("attempt >= 1", name="attempt"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    dut_id: Mapped[int] = mapped_column(ForeignKey("duts.id", ondelete="RESTRICT"), index=True)
    kind: Mapped[str] = mapped_column(String(32), index=True)
    campaign_id: Mapped[int | None] = mapped_column(
        ForeignKey("campaigns.id", ondelete="RESTRICT"), index=True, nullable=True
    )
    plan_measurement_id: Mapped[int | None] = mapped_column(
        ForeignKey("plan_measurements.id", ondelete="RESTRICT"), index=True, nullable=True
    )
    station_id: Mapped[int | None] = mapped_column(
        ForeignKey("stations.id", ondelete="SET NULL"), index=True, nullable=True
    )
    attempt: Mapped[int] = mapped_column(Integer, default=1)
    attempt_reason: Mapped[str | None] = mapped_column(Text, nullable=True)
    status: Mapped[str] = mapped_column(String(16), default=RunStatus.RECEIVED, index=True)
    error_message: Mapped[str | None] = mapped_column(Text, nullable=True)
    error_id: Mapped[str | None] = mapped_column(String(64), nullable=True)
    progress: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: the lease of the analysis running now (who holds it, until when; renewed by its
    #: heartbeat): a run ``analyzing`` whose lease expired is queued again
    lease_token: Mapped[str | None] = mapped_column(String(32), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(
        DateTime(timezone=True), nullable=True, index=True
    )
    #: analyses started on this run (each claim of the run by a task)
    analysis_starts: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    #: a pending re-analysis: {"reason", "after_version", "requested_at"}; cleared when done
    reanalysis: Mapped[dict[str, Any] | None] = mapped_column(JSONType, nullable=True)
    sha256: Mapped[str] = mapped_column(String(64), index=True)
    filename: Mapped[str] = mapped_column(String(255))
    format: Mapped[str] = mapped_column(String(8))
    size_bytes: Mapped[int] = mapped_column(BigInteger)
    n_samples: Mapped[int] = mapped_column(BigInteger)
    output_unit: Mapped[str] = mapped_column(String(3), default="dps")
    scale_factor: Mapped[float | None] = mapped_column(Float, nullable=True)
    conditions: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    meta: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    notes: Mapped[str] = mapped_column(Text, default="")
    equipment_flags: Mapped[list[dict[str, Any]]] = mapped_column(JSONType, default=list)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), server_default=func.now(), onupdate=func.now()
    )
