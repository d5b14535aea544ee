"""Alembic environment: runs online against the URL in the config (set by gyroqual.persistence.migrate)."""

from __future__ import annotations

from alembic import context
from sqlalchemy import pool

import gyroqual.persistence.models  # noqa: F401  (registers every table)
from gyroqual.persistence.db import Base, make_engine

config = context.config
target_metadata = Base.metadata


def run_migrations_online() -> None:
    url = config.get_main_option("sqlalchemy.url")
    assert url
    engine = make_engine(url, poolclass=pool.NullPool)
    with engine.connect() as connection:
        context.configure(
            connection=connection,
            target_metadata=target_metadata,
            render_as_batch=connection.dialect.name == "sqlite",
            compare_type=True,
        )
        with context.begin_transaction():
            context.run_migrations()
    engine.dispose()


run_migrations_online()
