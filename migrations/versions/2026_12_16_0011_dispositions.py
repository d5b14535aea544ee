"""Lot and DUT dispositions with electronic signatures.

Revision ID: 0011_dispositions
Revises: 0004
Create Date: 2026-12-16 20:00:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0011_dispositions"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "dispositions",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("lot_id", sa.Integer(), nullable=False),
        sa.Column("dut_id", sa.Integer(), nullable=True),
        sa.Column("decision", sa.String(length=16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.Column("results_sha256", sa.String(length=64), nullable=False),
        sa.Column("required_signatures", sa.Integer(), nullable=False),
        sa.Column("created_by_id", sa.Integer(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.CheckConstraint(
            "decision IN ('accept', 'reject')", name=op.f("ck_dispositions_decision")
        ),
        sa.CheckConstraint(
            "required_signatures IN (1, 2)", name=op.f("ck_dispositions_required_signatures")
        ),
        sa.ForeignKeyConstraint(
            ["lot_id"], ["lots.id"], name=op.f("fk_dispositions_lot_id_lots"), ondelete="RESTRICT"
        ),
        sa.ForeignKeyConstraint(
            ["dut_id"], ["duts.id"], name=op.f("fk_dispositions_dut_id_duts"), ondelete="RESTRICT"
        ),
        sa.ForeignKeyConstraint(
            ["created_by_id"],
            ["users.id"],
            name=op.f("fk_dispositions_created_by_id_users"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_dispositions")),
    )
    op.create_index(op.f("ix_dispositions_lot_id"), "dispositions", ["lot_id"])
    op.create_index(op.f("ix_dispositions_dut_id"), "dispositions", ["dut_id"])
    op.create_table(
        "disposition_signatures",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("disposition_id", sa.Integer(), nullable=False),
        sa.Column("user_id", sa.Integer(), nullable=False),
        sa.Column("signer_name", sa.String(length=200), nullable=False),
        sa.Column("meaning", sa.String(length=16), nullable=False),
        sa.Column("results_sha256", sa.String(length=64), nullable=False),
        sa.Column("signed_at", sa.DateTime(timezone=True), nullable=False),
        sa.CheckConstraint(
            "meaning IN ('reviewed', 'approved')", name=op.f("ck_disposition_signatures_meaning")
        ),
        sa.ForeignKeyConstraint(
            ["disposition_id"],
            ["dispositions.id"],
            name=op.f("fk_disposition_signatures_disposition_id_dispositions"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["user_id"],
            ["users.id"],
            name=op.f("fk_disposition_signatures_user_id_users"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_disposition_signatures")),
        sa.UniqueConstraint(
            "disposition_id",
            "user_id",
            name=op.f("uq_disposition_signatures_disposition_id_user_id"),
        ),
    )
    op.create_index(
        op.f("ix_disposition_signatures_disposition_id"),
        "disposition_signatures",
        ["disposition_id"],
    )


def downgrade() -> None:
    op.drop_index(
        op.f("ix_disposition_signatures_disposition_id"), table_name="disposition_signatures"
    )
    op.drop_table("disposition_signatures")
    op.drop_index(op.f("ix_dispositions_dut_id"), table_name="dispositions")
    op.drop_index(op.f("ix_dispositions_lot_id"), table_name="dispositions")
    op.drop_table("dispositions")
