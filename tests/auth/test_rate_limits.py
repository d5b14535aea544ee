"""Rate limits keyed by what is verified, shared between API processes (README "Settings",
``GYROQUAL_RATE_LIMIT_URL``): the login limit holds whatever ``Authorization`` header a client
adds; in deployment mode two API processes count in one Redis window."""

from __future__ import annotations

import secrets
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
import redis
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker
from tests.conftest import PG_ADMIN_URL, claimed_redis_database

from gyroqual.api.ratelimit import REDIS_PREFIX, MemoryRateLimiter, RedisRateLimiter
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.scratch import scratch_database
from gyroqual.settings import Settings


def _login(c: TestClient, **headers: str) -> int:
    body = {"username": f"nobody-{uuid.uuid4().hex[:8]}", "password": "not the password"}
    return c.post("/api/v1/auth/login", json=body, headers=headers).status_code


def test_login_limit_holds_with_random_bearer_headers(
    app: FastAPI, session_factory: sessionmaker[Session]
) -> None:
    """Each attempt with a new random ``Authorization: Bearer`` header (and one with none):
    one bucket, the client address; the 4th attempt of 3 allowed is refused."""
    app.state.settings = app.state.settings.model_copy(update={"login_rate_per_min": 3})
    with TestClient(app) as c:
        answers = [
            _login(c, Authorization=f"Bearer gqs_{secrets.token_urlsafe(32)}") for _ in range(3)
        ]
        answers += [_login(c, Authorization=f"Bearer {secrets.token_hex(4)}"), _login(c)]
    assert answers == [401, 401, 401, 429, 429]


@pytest.fixture
def redis_url() -> Iterator[str]:
    """An empty Redis database (8..15) of this test's own, claimed as the worker tests' are."""
    with claimed_redis_database() as url:
        yield url


def test_redis_windows_are_shared_by_two_processes_limiters(redis_url: str) -> None:
    """Two limiters on one Redis (two API processes): 5 allowed a minute in all, not 5 each;
    the window's key expires with it (61 s at most)."""
    t = 1_000_000 * 60.0 + 10.0  # 10 s into a window: 51 s left
    one = RedisRateLimiter(redis_url, clock=lambda: t)
    two = RedisRateLimiter(redis_url, clock=lambda: t)
    got = [(one if i % 2 else two).hit("login", "addr:10.0.0.1", 5) for i in range(7)]
    assert got == [None] * 5 + [51, 51]
    assert one.hit("login", "addr:10.0.0.2", 5) is None  # another address: its own window
    key = f"{REDIS_PREFIX}login:addr:10.0.0.1:1000000"
    ttl = redis.Redis.from_url(redis_url).ttl(key)
    assert 0 < ttl <= 61
    later = RedisRateLimiter(redis_url, clock=lambda: t + 60.0)  # the next window
    assert later.hit("login", "addr:10.0.0.1", 5) is None


@pytest.fixture
def deploy_db_url() -> Iterator[str]:
    """A PostgreSQL database of its own: the apps below commit (failed-login counts)."""
    with scratch_database(PG_ADMIN_URL, "gyroqual_test_ratelimit") as url:
        upgrade_head(url)
        yield url


def test_login_limit_is_shared_by_two_deployment_apps(
    redis_url: str, deploy_db_url: str, tmp_path: Path
) -> None:
    """Two deployment-mode apps (as two API processes) on one Redis: 3 logins a minute from
    one address in all, random Bearer headers or not."""
    from gyroqual.api.app import create_app

    settings = Settings(
        mode="deployment",
        database_url=deploy_db_url,
        broker_url=redis_url,
        data_dir=tmp_path / "data",
        secret_key="rate-limit-test-secret",
        audit_key="rate-limit-test-audit-key",
        analyze_on_accept=False,
        login_rate_per_min=3,
    )
    apps = [create_app(settings), create_app(settings)]
    try:
        clients = [TestClient(a) for a in apps]
        answers = [
            _login(clients[i % 2], Authorization=f"Bearer gqs_{secrets.token_urlsafe(32)}")
            for i in range(5)
        ]
        assert answers == [401, 401, 401, 429, 429]
    finally:
        for a in apps:
            a.state.engine.dispose()


def test_memory_limiter_window_restarts() -> None:
    """Embedded mode's counts: 2 a minute; the third waits for the window's end."""
    now = [0.0]
    limiter = MemoryRateLimiter(clock=lambda: now[0])
    assert [limiter.hit("upload", "addr:x", 2) for _ in range(3)] == [None, None, 61]
    now[0] = 60.0
    assert limiter.hit("upload", "addr:x", 2) is None


def test_redis_down_falls_back_to_process_counts_without_waiting() -> None:
    """Redis unreachable (a closed loopback port): the limit still holds, on this process's
    counts, and after the first failure no hit tries Redis again for REDIS_RETRY_S."""
    import socket
    import time

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again when the block ends: nothing listens there
    limiter = RedisRateLimiter(f"redis://127.0.0.1:{port}/0")
    t0 = time.monotonic()
    got = [limiter.hit("login", "addr:10.0.0.9", 3) for _ in range(5)]
    assert got[:3] == [None] * 3 and all(isinstance(w, int) and w > 0 for w in got[3:])
    assert time.monotonic() - t0 < 2.0  # one refused connection, not five
