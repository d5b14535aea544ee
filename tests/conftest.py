"""Shared fixtures: real PostgreSQL and SQLite databases built by the Alembic migrations.

Each test session creates its own PostgreSQL database (unique name, dropped at the end), so
concurrent runs never share data. API tests run once per backend (``db_backend`` param);
each test runs inside an outer transaction that is rolled back, so tests do not see each
other's rows.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any

import pytest
import redis
from sqlalchemy.engine import Connection, Engine
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.domain.auth.passwords import hash_password
from gyroqual.persistence.db import make_engine
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.scratch import scratch_database
from gyroqual.settings import Settings

PG_ADMIN_URL = os.environ.get(
    "GYROQUAL_TEST_PG_ADMIN_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/postgres"
)
REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
REDIS = "redis://127.0.0.1:6379"


@contextmanager
def claimed_redis_database() -> Iterator[str]:
    """An empty Redis database (8..15), emptied again on exit; skips the test if none is free.

    The database is claimed with a marker key so a concurrent test session picks another one.
    """
    for db in range(15, 7, -1):
        r = redis.Redis.from_url(f"{REDIS}/{db}")
        if r.dbsize() == 0 and r.set("gyroqual-test-claim", uuid.uuid4().hex, nx=True):
            try:
                yield f"{REDIS}/{db}"
            finally:
                r.flushdb()
            return
    pytest.skip("no empty Redis database in 8..15")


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
    # analyze_on_accept and the app's dispatcher off: the client's sessions share one
    # rolled-back connection that a background thread must not use; engine tests call the
    # analysis (or a Dispatcher on the test's connection) themselves.
    return Settings(
        database_url=db_url,
        data_dir=tmp_path / "data",
        mode="embedded",
        analyze_on_accept=False,
        dispatch_in_app=False,
    )


@pytest.fixture
def app(settings: Settings, session_factory: sessionmaker[Session]):  # type: ignore[no-untyped-def]
    from gyroqual.api.app import create_app

    application = create_app(settings)
    application.state.session_factory = session_factory
    return application


#: The password of every account the fixtures create (hashed once per test session).
TEST_PASSWORD = "correct horse battery staple"


@pytest.fixture(scope="session")
def test_password_hash() -> str:
    return hash_password(TEST_PASSWORD)


@pytest.fixture(scope="session")
def sign_in(test_password_hash: str) -> Callable[..., Any]:
    """``sign_in(client, role="admin", username=None)``: a user of ``role`` (created, with
    :data:`TEST_PASSWORD`, unless it exists) with a new session, its cookie and CSRF header
    set on the test client, committed through the client's app. Returns the user."""
    from gyroqual.api.access import CSRF_COOKIE, CSRF_HEADER, SESSION_COOKIE
    from gyroqual.domain.auth import service
    from gyroqual.persistence.models import User
    from gyroqual.persistence.repositories import users as users_repo

    def sign(client: Any, role: str = "admin", username: str | None = None) -> User:
        app = client.app
        name = username or f"test-{role}"
        with app.state.session_factory() as s:
            user = users_repo.by_username(s, name)
            if user is None:
                user = User(username=name, role=role, password_hash=test_password_hash)
                users_repo.add(s, user)
            signed = service.start_session(session=s, settings=app.state.settings, user=user)
            s.commit()
        client.cookies.set(SESSION_COOKIE, signed.secret)
        client.cookies.set(CSRF_COOKIE, signed.auth_session.csrf_token)
        client.headers[CSRF_HEADER] = signed.auth_session.csrf_token
        return user

    return sign


@pytest.fixture
def client(app, sign_in):  # type: ignore[no-untyped-def]
    """A test client signed in as admin (who may do everything), CSRF header set."""
    from fastapi.testclient import TestClient

    with TestClient(app) as c:
        sign_in(c, "admin")
        yield c


@pytest.fixture
def client_as(app, sign_in):  # type: ignore[no-untyped-def]
    """``client_as(role)``: another test client of the same app, signed in as ``role``
    (``None``: no credentials at all)."""
    from fastapi.testclient import TestClient

    with ExitStack() as stack:

        def make(role: str | None) -> TestClient:
            c = stack.enter_context(TestClient(app))
            if role is not None:
                sign_in(c, role)
            return c

        yield make


@pytest.fixture
def anon_client(client_as):  # type: ignore[no-untyped-def]
    """A test client without credentials."""
    return client_as(None)
