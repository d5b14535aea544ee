"""Verdict overrides:
``verdict_overrides``, one row per reviewer's override of one stored verdict version.

Revision ID: 0015_verdict_overrides
Revises: 0014_report_campaign
Create Date: 2026-12-18 12:50:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0015_verdict_overrides"
down_revision: str | None = "0014_report_campaign"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "verdict_overrides",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("verdict_id", sa.Integer(), nullable=False),
        sa.Column("dut_id", sa.Integer(), nullable=False),
        sa.Column("item", sa.String(length=16), nullable=False),
        sa.Column("original_verdict", sa.String(length=16), nullable=False),
        sa.Column("verdict", sa.String(length=16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.Column("created_by_id", sa.Integer(), nullable=False),
        sa.Column("created_by_name", sa.String(length=200), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("withdrawn_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("withdrawn_by_id", sa.Integer(), nullable=True),
        sa.Column("withdrawn_by_name", sa.String(length=200), nullable=True),
        sa.Column("withdraw_reason", sa.Text(), nullable=True),
        sa.CheckConstraint(
            "verdict IN ('pass', 'marginal', 'fail', 'inconclusive')",
            name=op.f("ck_verdict_overrides_verdict"),
        ),
        sa.ForeignKeyConstraint(
            ["verdict_id"],
            ["verdicts.id"],
            name=op.f("fk_verdict_overrides_verdict_id_verdicts"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["dut_id"],
            ["duts.id"],
            name=op.f("fk_verdict_overrides_dut_id_duts"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["created_by_id"],
            ["users.id"],
            name=op.f("fk_verdict_overrides_created_by_id_users"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["withdrawn_by_id"],
            ["users.id"],
            name=op.f("fk_verdict_overrides_withdrawn_by_id_users"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_verdict_overrides")),
    )
    op.create_index(op.f("ix_verdict_overrides_verdict_id"), "verdict_overrides", ["verdict_id"])
    op.create_index("ix_verdict_overrides_dut_item", "verdict_overrides", ["dut_id", "item"])


def downgrade() -> None:
    op.drop_index("ix_verdict_overrides_dut_item", table_name="verdict_overrides")
    op.drop_index(op.f("ix_verdict_overrides_verdict_id"), table_name="verdict_overrides")
    op.drop_table("verdict_overrides")
