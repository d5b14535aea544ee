"""Failures of ``gyroqual.analyze_run``: a failure stores the error message and the
traceback id; database errors are retried with backoff (docs/jobs.md).

The task runs on an eager Celery app (the embedded mode's code path) against committed
PostgreSQL rows.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.exc import OperationalError
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain import jobs
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import Run
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate
from gyroqual.worker.app import create_celery


def _stored_sweep(
    factory: sessionmaker[Session], settings: Settings, tmp: Path, serial: str
) -> int:
    sim = simulate("rate_sweep", seed=5, dut=serial)
    path = tmp / f"{serial}.csv"
    write_run_csv(sim, path)
    with factory() as s:
        run, created = ingest_run(
            session=s, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        s.commit()
        assert created
        return run.id


def _edit(factory: sessionmaker[Session], run_id: int, **changes: object) -> None:
    with factory() as s:
        run = s.get(Run, run_id)
        assert run is not None
        for k, v in changes.items():
            setattr(run, k, v)
        s.commit()


def _get(factory: sessionmaker[Session], run_id: int) -> Run:
    with factory() as s:
        run = s.get(Run, run_id)
        assert run is not None
        return run


@pytest.fixture
def task(pg_url: str) -> Any:
    return create_celery(Settings(mode="embedded", database_url=pg_url)).tasks[
        "gyroqual.analyze_run"
    ]


def test_rejected_data_ends_failed_with_the_message(
    task: Any,
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    make_dut: Callable[..., tuple[int, str]],
    tmp_path: Path,
) -> None:
    _, serial = make_dut({})
    run_id = _stored_sweep(factory, deploy_settings, tmp_path, serial)
    run = _get(factory, run_id)
    _edit(factory, run_id, conditions={**run.conditions, "settle_time_s": -1.0})
    assert task.apply(args=(run_id,)).get() == "failed"
    run = _get(factory, run_id)
    assert run.status == "failed" and "settle_time_s" in (run.error_message or "")
    assert run.error_id is None  # bad input: nothing for the log to explain


def test_unexpected_error_records_an_error_id(
    task: Any,
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    make_dut: Callable[..., tuple[int, str]],
    tmp_path: Path,
    caplog: pytest.LogCaptureFixture,
) -> None:
    _, serial = make_dut({})
    run_id = _stored_sweep(factory, deploy_settings, tmp_path, serial)
    # a row edited by hand: a device fact that is not a number (the analysis cannot compare it)
    _edit(factory, run_id, meta={"device": {"frequency_band_hz": "wide"}})
    with caplog.at_level(logging.ERROR, logger="gyroqual.domain.jobs"):
        assert task.apply(args=(run_id,)).get() == "failed"
    run = _get(factory, run_id)
    assert run.status == "failed" and (run.error_message or "").startswith("TypeError")
    assert run.error_id and len(run.error_id) == 16
    logged = [r for r in caplog.records if run.error_id in r.getMessage()]
    assert logged and logged[0].exc_info is not None  # the traceback under that id


def test_database_errors_are_retried_then_reported(
    caplog: pytest.LogCaptureFixture,
) -> None:
    """The default backoff (2 s doubling to 120 s) retries for 15 minutes in all: delays
    2 + 4 + 8 + 16 + 32 + 64 = 126 s, then 120 s each: 126 + 7 x 120 = 966 s >= 900 s after
    13 retries, so a 10-minute outage is outlasted; then the task gives up."""
    settings = Settings(mode="embedded", database_url="postgresql+psycopg://postgres@127.0.0.1:1/x")
    assert (settings.task_retry_base_s, settings.task_retry_max_delay_s) == (2.0, 120.0)
    assert settings.task_retry_total_s == 900.0
    delays = []
    while (d := jobs.retry_delay_s(settings, len(delays))) is not None:
        delays.append(d)
    assert delays == [2.0, 4.0, 8.0, 16.0, 32.0, 64.0] + [120.0] * 7 and sum(delays) == 966.0
    # nothing listens on port 1: every connection fails with OperationalError (an eager
    # app runs its retries at once)
    t = create_celery(settings).tasks["gyroqual.analyze_run"]
    with caplog.at_level(logging.WARNING, logger="gyroqual.worker.tasks"):
        res = t.apply(args=(1,))
    assert res.state == "FAILURE" and isinstance(res.result, OperationalError)
    retried = [r for r in caplog.records if "database error, retry" in r.getMessage()]
    assert len(retried) == len(delays)
    assert any("giving up" in r.getMessage() for r in caplog.records)
