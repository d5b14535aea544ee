"""Stored reports of a campaign: ``reports.campaign_id``, null for a lot's report.

Revision ID: 0014_report_campaign
Revises: 0013_reports
Create Date: 2026-12-18 12:45:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0014_report_campaign"
down_revision: str | None = "0013_reports"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    # batch mode: SQLite adds a foreign key only by rebuilding the table
    with op.batch_alter_table("reports") as batch:
        batch.add_column(sa.Column("campaign_id", sa.Integer(), nullable=True))
        batch.create_foreign_key(
            op.f("fk_reports_campaign_id_campaigns"),
            "campaigns",
            ["campaign_id"],
            ["id"],
            ondelete="RESTRICT",
        )
        batch.create_index(op.f("ix_reports_campaign_id"), ["campaign_id"])


def downgrade() -> None:
    with op.batch_alter_table("reports") as batch:
        batch.drop_index(op.f("ix_reports_campaign_id"))
        batch.drop_constraint(op.f("fk_reports_campaign_id_campaigns"), type_="foreignkey")
        batch.drop_column("campaign_id")
