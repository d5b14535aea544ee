"""Platform tables: gyro models, datasheet limits, lots, DUTs, stations, equipment, plans, campaigns.

Revision ID: 0001
Revises:
Create Date: 2026-12-13 02:51:29.707746
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision: str = "0001"
down_revision: str | None = None
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "gyro_models",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("part_number", sa.String(length=100), nullable=False),
        sa.Column("manufacturer", sa.String(length=100), nullable=False),
        sa.Column("iec_category", sa.Integer(), nullable=False),
        sa.Column("output_kind", sa.String(length=3), nullable=False),
        sa.Column("ratiometric", sa.Boolean(), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint(
            "output_kind IN ('V', 'LSB', 'dps')", name=op.f("ck_gyro_models_output_kind")
        ),
        sa.CheckConstraint("iec_category IN (1, 2, 3)", name=op.f("ck_gyro_models_iec_category")),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_gyro_models")),
        sa.UniqueConstraint(
            "manufacturer", "part_number", name=op.f("uq_gyro_models_manufacturer_part_number")
        ),
    )
    op.create_table(
        "stations",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=100), nullable=False),
        sa.Column("location", sa.String(length=200), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_stations")),
        sa.UniqueConstraint("name", name=op.f("uq_stations_name")),
    )
    op.create_table(
        "datasheet_limits",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("model_id", sa.Integer(), nullable=False),
        sa.Column("item_code", sa.String(length=16), nullable=False),
        sa.Column("min", sa.Float(), nullable=True),
        sa.Column("typ", sa.Float(), nullable=True),
        sa.Column("max", sa.Float(), nullable=True),
        sa.Column("unit", sa.String(length=32), nullable=False),
        sa.Column("note", sa.Text(), nullable=False),
        sa.Column("definition", sa.String(length=64), nullable=True),
        sa.Column("warning_band_pct", sa.Float(), nullable=True),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("effective_from", sa.Date(), nullable=False),
        sa.Column("superseded_at", sa.DateTime(timezone=True), nullable=True),
        sa.ForeignKeyConstraint(
            ["model_id"],
            ["gyro_models.id"],
            name=op.f("fk_datasheet_limits_model_id_gyro_models"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_datasheet_limits")),
        sa.UniqueConstraint(
            "model_id",
            "item_code",
            "version",
            name=op.f("uq_datasheet_limits_model_id_item_code_version"),
        ),
    )
    with op.batch_alter_table("datasheet_limits", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_datasheet_limits_model_id"), ["model_id"], unique=False
        )

    op.create_table(
        "equipment",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("station_id", sa.Integer(), nullable=True),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("manufacturer", sa.String(length=100), nullable=False),
        sa.Column("model", sa.String(length=100), nullable=False),
        sa.Column("serial_number", sa.String(length=100), nullable=False),
        sa.Column("calibration_certificate", sa.String(length=100), nullable=True),
        sa.Column("calibrated_on", sa.Date(), nullable=True),
        sa.Column("calibration_due_on", sa.Date(), nullable=True),
        sa.CheckConstraint(
            "kind IN ('rate_table', 'thermal_chamber', 'data_logger', 'power_supply', 'reference_rate_sensor', 'other')",
            name=op.f("ck_equipment_kind"),
        ),
        sa.ForeignKeyConstraint(
            ["station_id"],
            ["stations.id"],
            name=op.f("fk_equipment_station_id_stations"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_equipment")),
    )
    with op.batch_alter_table("equipment", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_equipment_station_id"), ["station_id"], unique=False)

    op.create_table(
        "lots",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("model_id", sa.Integer(), nullable=False),
        sa.Column("lot_code", sa.String(length=100), nullable=False),
        sa.Column("size", sa.Integer(), nullable=True),
        sa.Column("manufactured_on", sa.Date(), nullable=True),
        sa.Column("received_on", sa.Date(), nullable=True),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.ForeignKeyConstraint(
            ["model_id"],
            ["gyro_models.id"],
            name=op.f("fk_lots_model_id_gyro_models"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_lots")),
        sa.UniqueConstraint("model_id", "lot_code", name=op.f("uq_lots_model_id_lot_code")),
    )
    with op.batch_alter_table("lots", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_lots_model_id"), ["model_id"], unique=False)

    op.create_table(
        "test_plans",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=100), nullable=False),
        sa.Column("model_id", sa.Integer(), nullable=False),
        sa.Column("version", sa.Integer(), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.ForeignKeyConstraint(
            ["model_id"],
            ["gyro_models.id"],
            name=op.f("fk_test_plans_model_id_gyro_models"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_test_plans")),
        sa.UniqueConstraint(
            "model_id", "name", "version", name=op.f("uq_test_plans_model_id_name_version")
        ),
    )
    with op.batch_alter_table("test_plans", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_test_plans_model_id"), ["model_id"], unique=False)

    op.create_table(
        "campaigns",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("code", sa.String(length=100), nullable=False),
        sa.Column("plan_id", sa.Integer(), nullable=False),
        sa.Column("lot_id", sa.Integer(), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("notes", sa.Text(), nullable=False),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint(
            "status IN ('planned', 'active', 'complete', 'closed')",
            name=op.f("ck_campaigns_status"),
        ),
        sa.ForeignKeyConstraint(
            ["lot_id"], ["lots.id"], name=op.f("fk_campaigns_lot_id_lots"), ondelete="RESTRICT"
        ),
        sa.ForeignKeyConstraint(
            ["plan_id"],
            ["test_plans.id"],
            name=op.f("fk_campaigns_plan_id_test_plans"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_campaigns")),
        sa.UniqueConstraint("code", name=op.f("uq_campaigns_code")),
    )
    with op.batch_alter_table("campaigns", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_campaigns_lot_id"), ["lot_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_campaigns_plan_id"), ["plan_id"], unique=False)

    op.create_table(
        "duts",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("model_id", sa.Integer(), nullable=False),
        sa.Column("lot_id", sa.Integer(), nullable=True),
        sa.Column("serial_number", sa.String(length=100), nullable=False),
        sa.Column("input_axis", sa.String(length=1), nullable=False),
        sa.Column("input_axis_definition", sa.String(length=200), nullable=False),
        sa.Column("golden", sa.Boolean(), nullable=False),
        sa.Column(
            "created_at", sa.DateTime(timezone=True), server_default=sa.func.now(), nullable=False
        ),
        sa.CheckConstraint("input_axis IN ('x', 'y', 'z')", name=op.f("ck_duts_input_axis")),
        sa.ForeignKeyConstraint(
            ["lot_id"], ["lots.id"], name=op.f("fk_duts_lot_id_lots"), ondelete="RESTRICT"
        ),
        sa.ForeignKeyConstraint(
            ["model_id"],
            ["gyro_models.id"],
            name=op.f("fk_duts_model_id_gyro_models"),
            ondelete="RESTRICT",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_duts")),
        sa.UniqueConstraint(
            "model_id", "serial_number", name=op.f("uq_duts_model_id_serial_number")
        ),
    )
    with op.batch_alter_table("duts", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_duts_lot_id"), ["lot_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_duts_model_id"), ["model_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_duts_serial_number"), ["serial_number"], unique=False)

    op.create_table(
        "plan_measurements",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("plan_id", sa.Integer(), nullable=False),
        sa.Column("ordinal", sa.Integer(), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("label", sa.String(length=200), nullable=False),
        sa.Column(
            "conditions",
            sa.JSON().with_variant(postgresql.JSONB(astext_type=sa.Text()), "postgresql"),
            nullable=False,
        ),
        sa.Column("repeats", sa.Integer(), nullable=False),
        sa.CheckConstraint(
            "kind IN ('rate_sweep', 'rate_hold', 'cross_axis', 'static', 'power_cycles', 'power_on', 'thermal', 'supply_steps', 'tilt', 'frequency_response', 'resolution')",
            name=op.f("ck_plan_measurements_kind"),
        ),
        sa.CheckConstraint("repeats >= 1", name=op.f("ck_plan_measurements_repeats")),
        sa.ForeignKeyConstraint(
            ["plan_id"],
            ["test_plans.id"],
            name=op.f("fk_plan_measurements_plan_id_test_plans"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_plan_measurements")),
        sa.UniqueConstraint(
            "plan_id", "ordinal", name=op.f("uq_plan_measurements_plan_id_ordinal")
        ),
    )
    with op.batch_alter_table("plan_measurements", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_plan_measurements_plan_id"), ["plan_id"], unique=False)


def downgrade() -> None:
    with op.batch_alter_table("plan_measurements", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_plan_measurements_plan_id"))

    op.drop_table("plan_measurements")
    with op.batch_alter_table("duts", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_duts_serial_number"))
        batch_op.drop_index(batch_op.f("ix_duts_model_id"))
        batch_op.drop_index(batch_op.f("ix_duts_lot_id"))

    op.drop_table("duts")
    with op.batch_alter_table("campaigns", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_campaigns_plan_id"))
        batch_op.drop_index(batch_op.f("ix_campaigns_lot_id"))

    op.drop_table("campaigns")
    with op.batch_alter_table("test_plans", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_test_plans_model_id"))

    op.drop_table("test_plans")
    with op.batch_alter_table("lots", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_lots_model_id"))

    op.drop_table("lots")
    with op.batch_alter_table("equipment", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_equipment_station_id"))

    op.drop_table("equipment")
    with op.batch_alter_table("datasheet_limits", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_datasheet_limits_model_id"))

    op.drop_table("datasheet_limits")
    op.drop_table("stations")
    op.drop_table("gyro_models")
