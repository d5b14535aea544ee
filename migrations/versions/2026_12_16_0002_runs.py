"""Run tables: runs, run_equipment, run_channels (compressed float64 blocks), import_profiles.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-16 16:05:58.891581
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:

    op.create_table(
        "import_profiles",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("station_id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=100), nullable=False),
        sa.Column(
            "profile",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.Column(
            "updated_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.ForeignKeyConstraint(
            ["station_id"],
            ["stations.id"],
            name=op.f("fk_import_profiles_station_id_stations"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_import_profiles")),
        sa.UniqueConstraint("station_id", "name", name=op.f("uq_import_profiles_station_id_name")),
    )
    with op.batch_alter_table("import_profiles", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_import_profiles_station_id"), ["station_id"], unique=False
        )

    op.create_table(
        "runs",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("dut_id", sa.Integer(), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("campaign_id", sa.Integer(), nullable=True),
        sa.Column("plan_measurement_id", sa.Integer(), nullable=True),
        sa.Column("station_id", sa.Integer(), nullable=True),
        sa.Column("attempt", sa.Integer(), nullable=False),
        sa.Column("attempt_reason", sa.Text(), nullable=True),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("error_message", sa.Text(), nullable=True),
        sa.Column("error_id", sa.String(length=64), nullable=True),
        sa.Column("progress", sa.Float(), nullable=True),
        sa.Column("sha256", sa.String(length=64), nullable=False),
        sa.Column("filename", sa.String(length=255), nullable=False),
        sa.Column("format", sa.String(length=8), nullable=False),
        sa.Column("size_bytes", sa.BigInteger(), nullable=False),
        sa.Column("n_samples", sa.BigInteger(), nullable=False),
        sa.Column("output_unit", sa.String(length=3), nullable=False),
        sa.Column("scale_factor", sa.Float(), nullable=True),
        sa.Column(
            "conditions",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column(
            "meta",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column(
            "equipment_flags",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.Column(
            "updated_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint("format IN ('csv', 'csv.gz', 'parquet')", name=op.f("ck_runs_format")),
        sa.CheckConstraint(
            "kind IN ('rate_sweep', 'rate_hold', 'cross_axis', 'static', 'power_cycles', 'power_on', 'thermal', 'supply_steps', 'tilt', 'frequency_response', 'resolution')",
            name=op.f("ck_runs_kind"),
        ),
        sa.CheckConstraint("output_unit IN ('V', 'LSB', 'dps')", name=op.f("ck_runs_output_unit")),
        sa.CheckConstraint(
            "status IN ('received', 'queued', 'analyzing', 'analyzed', 'failed')",
            name=op.f("ck_runs_status"),
        ),
        sa.CheckConstraint("attempt >= 1", name=op.f("ck_runs_attempt")),
        sa.ForeignKeyConstraint(
            ["campaign_id"],
            ["campaigns.id"],
            name=op.f("fk_runs_campaign_id_campaigns"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["dut_id"], ["duts.id"], name=op.f("fk_runs_dut_id_duts"), ondelete="RESTRICT"
        ),
        sa.ForeignKeyConstraint(
            ["plan_measurement_id"],
            ["plan_measurements.id"],
            name=op.f("fk_runs_plan_measurement_id_plan_measurements"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["station_id"],
            ["stations.id"],
            name=op.f("fk_runs_station_id_stations"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_runs")),
        sa.UniqueConstraint("dut_id", "kind", "sha256", name=op.f("uq_runs_dut_id_kind_sha256")),
    )
    with op.batch_alter_table("runs", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_runs_campaign_id"), ["campaign_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_runs_dut_id"), ["dut_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_runs_kind"), ["kind"], unique=False)
        batch_op.create_index(
            batch_op.f("ix_runs_plan_measurement_id"), ["plan_measurement_id"], unique=False
        )
        batch_op.create_index(batch_op.f("ix_runs_sha256"), ["sha256"], unique=False)
        batch_op.create_index(batch_op.f("ix_runs_station_id"), ["station_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_runs_status"), ["status"], unique=False)

    op.create_table(
        "run_channels",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=16), nullable=False),
        sa.Column("unit", sa.String(length=16), nullable=False),
        sa.Column("block_index", sa.Integer(), nullable=False),
        sa.Column("start", sa.BigInteger(), nullable=False),
        sa.Column("n", sa.Integer(), nullable=False),
        sa.Column("codec", sa.String(length=32), nullable=False),
        sa.Column("vmin", sa.Float(), nullable=False),
        sa.Column("vmax", sa.Float(), nullable=False),
        sa.Column("data", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(
            ["run_id"], ["runs.id"], name=op.f("fk_run_channels_run_id_runs"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_run_channels")),
        sa.UniqueConstraint(
            "run_id", "name", "block_index", name=op.f("uq_run_channels_run_id_name_block_index")
        ),
    )
    with op.batch_alter_table("run_channels", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_run_channels_run_id"), ["run_id"], unique=False)

    op.create_table(
        "run_equipment",
        sa.Column("run_id", sa.Integer(), nullable=False),
        sa.Column("equipment_id", sa.Integer(), nullable=False),
        sa.Column("past_due", sa.Boolean(), nullable=False),
        sa.ForeignKeyConstraint(
            ["equipment_id"],
            ["equipment.id"],
            name=op.f("fk_run_equipment_equipment_id_equipment"),
            ondelete="RESTRICT",
        ),
        sa.ForeignKeyConstraint(
            ["run_id"], ["runs.id"], name=op.f("fk_run_equipment_run_id_runs"), ondelete="CASCADE"
        ),
        sa.PrimaryKeyConstraint("run_id", "equipment_id", name=op.f("pk_run_equipment")),
    )
    with op.batch_alter_table("run_equipment", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_run_equipment_equipment_id"), ["equipment_id"], unique=False
        )


def downgrade() -> None:

    with op.batch_alter_table("run_equipment", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_run_equipment_equipment_id"))

    op.drop_table("run_equipment")
    with op.batch_alter_table("run_channels", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_run_channels_run_id"))

    op.drop_table("run_channels")
    with op.batch_alter_table("runs", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_runs_status"))
        batch_op.drop_index(batch_op.f("ix_runs_station_id"))
        batch_op.drop_index(batch_op.f("ix_runs_sha256"))
        batch_op.drop_index(batch_op.f("ix_runs_plan_measurement_id"))
        batch_op.drop_index(batch_op.f("ix_runs_kind"))
        batch_op.drop_index(batch_op.f("ix_runs_dut_id"))
        batch_op.drop_index(batch_op.f("ix_runs_campaign_id"))

    op.drop_table("runs")
    with op.batch_alter_table("import_profiles", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_import_profiles_station_id"))

    op.drop_table("import_profiles")
