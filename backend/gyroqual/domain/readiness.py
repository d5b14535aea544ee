"""Whether this process can serve requests now (``GET /api/v1/ready``).

``GET /api/v1/health`` says only that the process is alive; readiness checks what a request
needs: the database answers, the broker answers (deployment: uploads and re-analyses are
queued there), and the data directory has room for an upload (``ready_min_free_bytes``).
Each check says what is wrong in words an operator can act on.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import text
from sqlalchemy.engine import Engine

from gyroqual.persistence.db import READ_ONLY
from gyroqual.settings import Settings

#: Seconds a check may take before it counts as failed.
CHECK_TIMEOUT_S = 2.0


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str
    elapsed_ms: float


def _timed(name: str, fn: object) -> Check:
    start = time.perf_counter()
    try:
        ok, detail = fn()  # type: ignore[operator]
    except Exception as exc:  # the check's failure is the answer, not an error
        ok, detail = False, f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    return Check(name, ok, detail, round((time.perf_counter() - start) * 1000, 1))


def check_database(engine: Engine) -> Check:
    def run() -> tuple[bool, str]:
        with engine.connect() as conn:
            conn.execution_options(**{READ_ONLY: True})  # SQLite: no write lock to wait for
            conn.execute(text("SELECT 1"))
        return True, f"{engine.dialect.name} answers"

    return _timed("database", run)


def check_broker(broker_url: str) -> Check:
    def run() -> tuple[bool, str]:
        import redis

        client = redis.Redis.from_url(
            broker_url, socket_connect_timeout=CHECK_TIMEOUT_S, socket_timeout=CHECK_TIMEOUT_S
        )
        try:
            client.ping()
        finally:
            client.close()
        return True, "the broker answers"

    return _timed("broker", run)


def check_disk(data_dir: Path, min_free_bytes: int) -> Check:
    def run() -> tuple[bool, str]:
        probe = Path(data_dir)
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent  # not created yet: the file system it will be made on
        free = shutil.disk_usage(probe).free
        if free < min_free_bytes:
            return False, (
                f"the data directory {data_dir} has {free} bytes free, less than "
                f"ready_min_free_bytes ({min_free_bytes})"
            )
        return True, f"{free} bytes free in the data directory"

    return _timed("disk", run)


def readiness(*, settings: Settings, engine: Engine) -> list[Check]:
    """Every check of this process's readiness (the broker only in deployment)."""
    checks = [check_database(engine)]
    if not settings.tasks_in_process:
        checks.append(check_broker(settings.broker_url))
    checks.append(check_disk(settings.data_dir, settings.ready_min_free_bytes))
    return checks
