"""Fixtures of the worker tests: a real Redis broker database, committed PostgreSQL rows, and
Celery worker subprocesses (``celery -A gyroqual.worker.main:celery_app worker``).

The ``client`` fixture of tests/conftest.py wraps everything in a rolled-back transaction that
a worker process cannot see, so these tests commit, to a PostgreSQL database of their own
(``pg_url`` is overridden here: created and migrated for these tests, dropped after them, so
no other test sees their rows), and tell their rows apart by unique serial numbers.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import date
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker
from tests.conftest import claimed_redis_database

from gyroqual.api.app import create_app
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel, Lot
from gyroqual.persistence.scratch import scratch_database
from gyroqual.settings import Settings

CELERY = Path(sys.executable).with_name("celery")


#: The job queue's timings in these tests (docs/jobs.md; the defaults are minutes): a killed
#: worker's lease lapses in 3 s, the sweep looks every second, a job sent but never started
#: is sent again after 3 s, a failed send is retried within a second, a task retries
#: database errors every 0.5 .. 4 s for up to 5 minutes.
FAST_QUEUE: dict[str, Any] = {
    "lease_s": 3.0,
    "heartbeat_s": 0.5,
    "sweep_every_s": 1.0,
    "dispatch_poll_s": 0.2,
    "dispatch_retry_max_s": 1.0,
    "job_resend_s": 3.0,
    "task_retry_base_s": 0.5,
    "task_retry_max_delay_s": 4.0,
    "task_retry_total_s": 300.0,
}


PG_ADMIN_URL = os.environ.get(
    "GYROQUAL_TEST_PG_ADMIN_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/postgres"
)


@pytest.fixture(scope="session")
def pg_url() -> Iterator[str]:
    """A fresh PostgreSQL database migrated to head, for the committed rows of these tests."""
    with scratch_database(PG_ADMIN_URL, "gyroqual_worker") as url:
        upgrade_head(url)
        yield url


@pytest.fixture(scope="session")
def broker_url() -> Iterator[str]:
    """An empty Redis database (8..15) for this test session, emptied again at the end."""
    with claimed_redis_database() as url:
        yield url


@pytest.fixture
def deploy_settings(pg_url: str, broker_url: str, tmp_path: Path) -> Settings:
    return Settings(
        mode="deployment",
        database_url=pg_url,
        broker_url=broker_url,
        data_dir=tmp_path / "data",
        secret_key="worker-test-secret",
        audit_key="worker-test-audit-key",
        analyze_on_accept=True,
        task_time_limit_s=300,
        task_visibility_timeout_s=4,
        **FAST_QUEUE,
    )


@contextmanager
def _client(settings: Settings, sign_in: Callable[..., Any]) -> Iterator[TestClient]:
    """An API client on committed data, signed in as admin (its app's dispatcher runs while
    the client is open)."""
    with TestClient(create_app(settings)) as c:
        sign_in(c, "admin")
        yield c


@pytest.fixture
def client_for(sign_in: Callable[..., Any]) -> Callable[[Settings], Any]:
    """``with client_for(settings) as c:`` an API client of an app built for ``settings``."""
    return lambda settings: _client(settings, sign_in)


@pytest.fixture
def deploy_client(deploy_settings: Settings, sign_in: Callable[..., Any]) -> Iterator[TestClient]:
    with _client(deploy_settings, sign_in) as c:
        yield c


@pytest.fixture
def factory(pg_url: str) -> Iterator[sessionmaker[Session]]:
    engine = make_engine(pg_url)
    yield make_session_factory(engine)
    engine.dispose()


@pytest.fixture
def make_dut(factory: sessionmaker[Session]) -> Callable[..., tuple[int, str]]:
    """``make_dut(limits, in_factory=None)`` -> (DUT id, unique serial) of a new category 2
    V-output model with the given 4.4.x limits ``{code: (min, max, unit)}``, committed (to
    ``pg_url``, or through ``in_factory``)."""

    def make(
        limits: dict[str, tuple[float | None, float | None, str]],
        in_factory: sessionmaker[Session] | None = None,
    ) -> tuple[int, str]:
        tag = uuid.uuid4().hex[:8]
        with (in_factory or factory)() as s:
            model = GyroModel(
                part_number=f"W-{tag}", manufacturer="Virtual", iec_category=2, output_kind="V"
            )
            s.add(model)
            s.flush()
            lot = Lot(model_id=model.id, lot_code=f"L-{tag}", size=1)
            s.add(lot)
            s.flush()
            dut = Dut(model_id=model.id, lot_id=lot.id, serial_number=f"SN-{tag}")
            s.add(dut)
            for code, (lo, hi, unit) in limits.items():
                s.add(
                    DatasheetLimit(
                        model_id=model.id,
                        item_code=code,
                        min=lo,
                        max=hi,
                        unit=unit,
                        effective_from=date(2025, 1, 1),
                    )
                )
            s.commit()
            return dut.id, dut.serial_number

    return make


class Workers:
    """Celery worker subprocesses; the solo pool (the default here) runs the task in the worker
    process itself, so SIGKILL kills the task; prefork is the deployment's pool."""

    def __init__(self, settings: Settings, log_dir: Path) -> None:
        self.settings = settings
        self.log_dir = log_dir
        self.procs: list[subprocess.Popen[bytes]] = []

    def start(self, pool: str = "solo") -> subprocess.Popen[bytes]:
        env = dict(
            os.environ,
            GYROQUAL_MODE="deployment",
            GYROQUAL_DATABASE_URL=self.settings.database_url,
            GYROQUAL_BROKER_URL=self.settings.broker_url,
            GYROQUAL_DATA_DIR=str(self.settings.data_dir),
            GYROQUAL_SECRET_KEY=self.settings.secret_key,
            GYROQUAL_AUDIT_KEY=self.settings.audit_key or "",
            GYROQUAL_TASK_TIME_LIMIT_S=str(self.settings.task_time_limit_s),
            GYROQUAL_TASK_VISIBILITY_TIMEOUT_S=str(self.settings.task_visibility_timeout_s),
            **{f"GYROQUAL_{k.upper()}": str(getattr(self.settings, k)) for k in FAST_QUEUE},
        )
        n = len(self.procs)
        log = open(self.log_dir / f"worker{n}.log", "wb")  # noqa: SIM115 - closed with the process
        proc = subprocess.Popen(
            [
                str(CELERY),
                "-A",
                "gyroqual.worker.main:celery_app",
                "worker",
                f"--pool={pool}",
                "--concurrency=1",
                "-Q",
                "analysis",
                "-n",
                f"test{n}-{uuid.uuid4().hex[:6]}@%h",
                "--without-gossip",
                "--without-mingle",
                "--without-heartbeat",
                "--loglevel=info",
            ],
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        self.procs.append(proc)
        return proc

    def logs(self) -> str:
        return "\n".join(p.read_text(errors="replace") for p in sorted(self.log_dir.glob("*.log")))

    def stop_all(self) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


@pytest.fixture
def workers(deploy_settings: Settings, tmp_path: Path) -> Iterator[Workers]:
    w = Workers(deploy_settings, tmp_path)
    yield w
    w.stop_all()


def wait_until(
    predicate: Callable[[], Any], timeout_s: float, what: str, step_s: float = 0.1
) -> Any:
    """Poll ``predicate`` until it returns something truthy; fail after ``timeout_s``."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        got = predicate()
        if got:
            return got
        time.sleep(step_s)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


@pytest.fixture
def wait() -> Callable[..., Any]:
    return wait_until
