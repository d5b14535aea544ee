"""Engine tables: results (versioned characteristics of runs and DUTs), result_series, verdicts.

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-16 16:14:02.127869
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "results",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("dut_id", sa.Integer(), nullable=False),
        sa.Column("run_id", sa.Integer(), nullable=True),
        sa.Column("key", sa.String(length=64), nullable=False),
        sa.Column("item", sa.String(length=16), nullable=False),
        sa.Column("clause", sa.String(length=32), nullable=False),
        sa.Column("qualifier", sa.String(length=100), nullable=False),
        sa.Column("value", sa.Float(), nullable=True),
        sa.Column("unit", sa.String(length=32), nullable=False),
        sa.Column("uncertainty", sa.Float(), nullable=True),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=True),
        sa.Column(
            "inputs",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("algorithm_version", sa.String(length=32), nullable=False),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("superseded_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint(
            "status = 'inconclusive' OR value IS NOT NULL", name=op.f("ck_results_ok_has_value")
        ),
        sa.CheckConstraint("status IN ('ok', 'inconclusive')", name=op.f("ck_results_status")),
        sa.CheckConstraint("version >= 1", name=op.f("ck_results_version")),
        sa.ForeignKeyConstraint(
            ["dut_id"], ["duts.id"], name=op.f("fk_results_dut_id_duts"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["run_id"], ["runs.id"], name=op.f("fk_results_run_id_runs"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_results")),
        sa.UniqueConstraint(
            "run_id",
            "key",
            "qualifier",
            "version",
            name=op.f("uq_results_run_id_key_qualifier_version"),
        ),
    )
    with op.batch_alter_table("results", schema=None) as batch_op:
        batch_op.create_index(
            "ix_results_current", ["dut_id", "item", "superseded_at"], unique=False
        )
        batch_op.create_index(batch_op.f("ix_results_dut_id"), ["dut_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_results_run_id"), ["run_id"], unique=False)
        batch_op.create_index(
            "uq_results_dut_level",
            ["dut_id", "key", "qualifier", "version"],
            unique=True,
            postgresql_where=sa.text("run_id IS NULL"),
            sqlite_where=sa.text("run_id IS NULL"),
        )

    op.create_table(
        "result_series",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=64), nullable=False),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("algorithm_version", sa.String(length=32), nullable=False),
        sa.Column(
            "data",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("superseded_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.ForeignKeyConstraint(
            ["run_id"],
            ["runs.id"],
            name=op.f("fk_result_series_run_id_runs"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_result_series")),
        sa.UniqueConstraint(
            "run_id", "name", "version", name=op.f("uq_result_series_run_id_name_version")
        ),
    )
    with op.batch_alter_table("result_series", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_result_series_run_id"), ["run_id"], unique=False)

    op.create_table(
        "verdicts",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("dut_id", sa.Integer(), nullable=False),
        sa.Column("item", sa.String(length=16), nullable=False),
        sa.Column("result_id", sa.Integer(), nullable=True),
        sa.Column("limit_id", sa.Integer(), nullable=False),
        sa.Column("limit_version", sa.Integer(), nullable=False),
        sa.Column("verdict", sa.String(length=16), nullable=False),
        sa.Column("reason", sa.Text(), nullable=False),
        sa.Column("decision_rule", sa.String(length=16), nullable=False),
        sa.Column("value", sa.Float(), nullable=True),
        sa.Column("unit", sa.String(length=32), nullable=True),
        sa.Column("expanded_uncertainty", sa.Float(), nullable=True),
        sa.Column("superseded_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint(
            "decision_rule IN ('simple', 'guarded')", name=op.f("ck_verdicts_decision_rule")
        ),
        sa.CheckConstraint(
            "verdict IN ('pass', 'marginal', 'fail', 'inconclusive', 'not_measured')",
            name=op.f("ck_verdicts_verdict"),
        ),
        sa.ForeignKeyConstraint(
            ["dut_id"], ["duts.id"], name=op.f("fk_verdicts_dut_id_duts"), ondelete="CASCADE"
        ),
        sa.ForeignKeyConstraint(
            ["limit_id"],
            ["datasheet_limits.id"],
            name=op.f("fk_verdicts_limit_id_datasheet_limits"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["result_id"],
            ["results.id"],
            name=op.f("fk_verdicts_result_id_results"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_verdicts")),
    )
    with op.batch_alter_table("verdicts", schema=None) as batch_op:
        batch_op.create_index(
            "ix_verdicts_current", ["dut_id", "item", "superseded_at"], unique=False
        )
        batch_op.create_index(batch_op.f("ix_verdicts_dut_id"), ["dut_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_verdicts_limit_id"), ["limit_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_verdicts_result_id"), ["result_id"], unique=False)


def downgrade() -> None:
    with op.batch_alter_table("verdicts", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_verdicts_result_id"))
        batch_op.drop_index(batch_op.f("ix_verdicts_limit_id"))
        batch_op.drop_index(batch_op.f("ix_verdicts_dut_id"))
        batch_op.drop_index("ix_verdicts_current")

    op.drop_table("verdicts")
    with op.batch_alter_table("result_series", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_result_series_run_id"))

    op.drop_table("result_series")
    with op.batch_alter_table("results", schema=None) as batch_op:
        batch_op.drop_index(
            "uq_results_dut_level",
            postgresql_where=sa.text("run_id IS NULL"),
            sqlite_where=sa.text("run_id IS NULL"),
        )
        batch_op.drop_index(batch_op.f("ix_results_run_id"))
        batch_op.drop_index(batch_op.f("ix_results_dut_id"))
        batch_op.drop_index("ix_results_current")

    op.drop_table("results")
