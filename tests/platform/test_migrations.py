"""The migrations build the schema on PostgreSQL and SQLite, undo it, and match the models."""

from __future__ import annotations

from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import inspect

import gyroqual.persistence.models  # noqa: F401  (registers every table)
from gyroqual.persistence.db import Base, make_engine
from gyroqual.persistence.migrate import downgrade_base, upgrade_head

PLATFORM_TABLES = {
    "gyro_models",
    "datasheet_limits",
    "lots",
    "duts",
    "stations",
    "equipment",
    "test_plans",
    "plan_measurements",
    "campaigns",
}


def _tables(url: str) -> set[str]:
    engine = make_engine(url)
    try:
        return set(inspect(engine).get_table_names()) - {"alembic_version"}
    finally:
        engine.dispose()


def _diff(url: str) -> list[object]:
    engine = make_engine(url)
    try:
        with engine.connect() as conn:
            ctx = MigrationContext.configure(
                conn, opts={"compare_type": True, "render_as_batch": True}
            )
            return list(compare_metadata(ctx, Base.metadata))
    finally:
        engine.dispose()


def _up_down_up(url: str) -> None:
    upgrade_head(url)
    assert _tables(url) >= PLATFORM_TABLES
    downgrade_base(url)
    assert _tables(url) == set()
    upgrade_head(url)
    assert _tables(url) >= PLATFORM_TABLES


@pytest.mark.postgres
def test_upgrade_downgrade_upgrade_postgres(empty_pg_url: str) -> None:
    _up_down_up(empty_pg_url)
    # Autogenerate compare between the migrated schema and the models finds nothing.
    assert _diff(empty_pg_url) == []


def test_upgrade_downgrade_upgrade_sqlite(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'm.db'}"
    _up_down_up(url)
    assert _diff(url) == []
