"""The one job queue and analysis leases (docs/jobs.md): ``job_queue``, the outbox a job
is written to in the same transaction as its run or report; ``runs.lease_token``,
``runs.lease_expires_at`` (the running analysis's lease, renewed by its heartbeat) and
``runs.analysis_starts``. Runs left ``queued`` get a job, so nothing queued before the
upgrade is lost; runs left ``analyzing`` have no lease, which the sweep takes as expired.

Revision ID: 0016_job_queue
Revises: 0015_verdict_overrides
Create Date: 2026-12-20 03:20:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0016_job_queue"
down_revision: str | None = "0015_verdict_overrides"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "job_queue",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("target_id", sa.Integer(), nullable=False),
        sa.Column(
            "created_at",
            sa.DateTime(timezone=True),
            server_default=sa.func.now(),
            nullable=False,
        ),
        sa.Column("due_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("sends", sa.Integer(), nullable=False),
        sa.Column("failed_sends", sa.Integer(), nullable=False),
        sa.Column("sent_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("last_error", sa.Text(), nullable=True),
        sa.CheckConstraint(
            "kind IN ('analyze_run', 'generate_report')", name=op.f("ck_job_queue_kind")
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_job_queue")),
    )
    op.create_index(op.f("ix_job_queue_target_id"), "job_queue", ["target_id"])
    op.create_index(op.f("ix_job_queue_due_at"), "job_queue", ["due_at"])
    op.add_column("runs", sa.Column("lease_token", sa.String(length=32), nullable=True))
    op.add_column("runs", sa.Column("lease_expires_at", sa.DateTime(timezone=True), nullable=True))
    op.add_column(
        "runs",
        sa.Column("analysis_starts", sa.Integer(), server_default="0", nullable=False),
    )
    op.create_index(op.f("ix_runs_lease_expires_at"), "runs", ["lease_expires_at"])
    op.execute(
        "INSERT INTO job_queue (kind, target_id, due_at, sends, failed_sends) "
        "SELECT 'analyze_run', id, CURRENT_TIMESTAMP, 0, 0 FROM runs WHERE status = 'queued'"
    )


def downgrade() -> None:
    op.drop_index(op.f("ix_runs_lease_expires_at"), table_name="runs")
    with op.batch_alter_table("runs") as batch:
        batch.drop_column("analysis_starts")
        batch.drop_column("lease_expires_at")
        batch.drop_column("lease_token")
    op.drop_index(op.f("ix_job_queue_due_at"), table_name="job_queue")
    op.drop_index(op.f("ix_job_queue_target_id"), table_name="job_queue")
    op.drop_table("job_queue")
