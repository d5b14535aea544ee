"""``job_queue``: the outbox of the one job queue (docs/jobs.md).

A job (analyse a run, generate a stored report) is a row written in the same transaction as
the run or report it is for; a dispatcher sends it to the broker (or runs it in-process in
the embedded mode) and retries until the broker took it. The task deletes the row (an
analysis when it starts, a report once done); a row sent but never done (a broker that lost
its queue) is sent again at ``due_at``.
"""

from __future__ import annotations

from datetime import datetime
from enum import StrEnum

from sqlalchemy import CheckConstraint, DateTime, Integer, String, Text, func
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base


class JobKind(StrEnum):
    """What a job does; the target is a run id or a stored report id."""

    ANALYZE_RUN = "analyze_run"
    GENERATE_REPORT = "generate_report"


_KINDS_SQL = ", ".join(f"'{k.value}'" for k in JobKind)


class QueuedJob(Base):
    __tablename__ = "job_queue"
    __table_args__ = (CheckConstraint(f"kind IN ({_KINDS_SQL})", name="kind"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    target_id: Mapped[int] = mapped_column(Integer, index=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    #: when the dispatcher (next) sends it: now for a new job, later after a failed send
    #: (backoff) or a send the task did not start yet (sent again then)
    due_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), index=True)
    #: sends the broker accepted, and failed sends in a row since the last accepted one
    sends: Mapped[int] = mapped_column(Integer, default=0)
    failed_sends: Mapped[int] = mapped_column(Integer, default=0)
    sent_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    last_error: Mapped[str | None] = mapped_column(Text, nullable=True)
