"""Migration 0002 creates the run tables on PostgreSQL and SQLite and removes them again."""

from __future__ import annotations

from pathlib import Path

import pytest
from alembic import command
from sqlalchemy import inspect

from gyroqual.persistence.db import make_engine
from gyroqual.persistence.migrate import alembic_config, upgrade_head

RUN_TABLES = {"runs", "run_equipment", "run_channels", "import_profiles"}


def _tables(url: str) -> set[str]:
    engine = make_engine(url)
    try:
        return set(inspect(engine).get_table_names())
    finally:
        engine.dispose()


def _check(url: str) -> None:
    upgrade_head(url)
    assert _tables(url) >= RUN_TABLES
    command.downgrade(alembic_config(url), "0001")
    tables = _tables(url)
    assert not tables & RUN_TABLES
    assert "duts" in tables  # 0001 is left in place
    command.upgrade(alembic_config(url), "0002")
    assert _tables(url) >= RUN_TABLES


def test_runs_migration_sqlite(tmp_path: Path) -> None:
    _check(f"sqlite:///{tmp_path / 'r.db'}")


@pytest.mark.postgres
def test_runs_migration_postgres(empty_pg_url: str) -> None:
    _check(empty_pg_url)
