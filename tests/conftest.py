"""Shared fixtures: real PostgreSQL and SQLite databases built by the Alembic migrations.

Each test session creates its own PostgreSQL database (unique name, dropped at the end), so
concurrent runs never share data. API tests run once per backend (``db_backend`` param);
each test runs inside an outer transaction that is rolled back, so tests do not see each
other's rows.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy.engine import Connection, Engine
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.persistence.db import make_engine
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.scratch import scratch_database
from gyroqual.settings import Settings

PG_ADMIN_URL = os.environ.get(
    "GYROQUAL_TEST_PG_ADMIN_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/postgres"
)
REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


@pytest.fixture(scope="session")
def empty_pg_url() -> Iterator[str]:
    """A fresh, empty PostgreSQL database (no schema)."""
    with scratch_database(PG_ADMIN_URL, "gyroqual_test_empty") as url:
        yield url


@pytest.fixture(scope="session")
def pg_url() -> Iterator[str]:
    """A fresh PostgreSQL database migrated to head."""
    with scratch_database(PG_ADMIN_URL, "gyroqual_test") as url:
        upgrade_head(url)
        yield url


@pytest.fixture(scope="session")
def sqlite_url(tmp_path_factory: pytest.TempPathFactory) -> str:
    url = f"sqlite:///{tmp_path_factory.mktemp('sqlite') / 'gyroqual.db'}"
    upgrade_head(url)
    return url


@pytest.fixture(scope="session", params=["postgres", "sqlite"])
def db_backend(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(scope="session")
def db_url(db_backend: str, request: pytest.FixtureRequest) -> str:
    return str(request.getfixturevalue("pg_url" if db_backend == "postgres" else "sqlite_url"))


@pytest.fixture(scope="session")
def engine(db_url: str) -> Iterator[Engine]:
    eng = make_engine(db_url)
    yield eng
    eng.dispose()


@pytest.fixture
def connection(engine: Engine) -> Iterator[Connection]:
    """A connection inside an outer transaction that is rolled back after the test."""
    with engine.connect() as conn:
        outer = conn.begin()
        try:
            yield conn
        finally:
            outer.rollback()


@pytest.fixture
def session_factory(connection: Connection) -> sessionmaker[Session]:
    # Sessions join the outer transaction through savepoints: their commits are undone
    # when the test's outer transaction rolls back.
    return sessionmaker(
        bind=connection,
        expire_on_commit=False,
        autoflush=False,
        join_transaction_mode="create_savepoint",
    )


@pytest.fixture
def session(session_factory: sessionmaker[Session]) -> Iterator[Session]:
    s = session_factory()
    yield s
    s.close()


@pytest.fixture
def settings(db_url: str, tmp_path: Path) -> Settings:
    # analyze_on_accept off: the client's sessions share one rolled-back connection that a
    # background analysis thread must not use; engine tests call the analysis themselves.
    return Settings(
        database_url=db_url, data_dir=tmp_path / "data", mode="embedded", analyze_on_accept=False
    )


@pytest.fixture
def app(settings: Settings, session_factory: sessionmaker[Session]):  # type: ignore[no-untyped-def]
    from gyroqual.api.app import create_app

    application = create_app(settings)
    application.state.session_factory = session_factory
    return application


@pytest.fixture
def client(app):  # type: ignore[no-untyped-def]
    from fastapi.testclient import TestClient

    with TestClient(app) as c:
        yield c
