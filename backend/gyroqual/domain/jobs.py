"""Analysis jobs (issue 4 "Work flow" and "Workers"): the body of the ``analyze_run`` task and
the enqueueing of accepted uploads.

:func:`run_analysis` analyses one accepted run with
:func:`gyroqual.domain.analysis.dut.process_run` (the run's clause 5 analysis, the DUT-level
results that depend on it, the DUT's verdicts) in its own unit of work. The run row records
the progress: ``analyzing`` (progress 0, committed before the analysis starts), then
``analyzed`` (progress 1) or ``failed`` with the error message and an error id that the log
prints next to the traceback. It is idempotent (``process_run`` keeps one result set per run
and algorithm version; the analysis transaction commits whole or not at all), so at-least-once
delivery is safe.

:func:`install_enqueue` (called by ``create_app`` and the worker entry point) appends ONE hook
to :data:`gyroqual.domain.runs.on_run_accepted` for the life of the process; each call only
replaces the dispatcher it forwards to, so building several apps never analyses a run twice,
and the last app built decides (tests build many). The hook runs after the upload's commit.

- Deployment: the run is set ``queued`` and the task ``gyroqual.analyze_run`` sent to the
  broker by name (the worker package defines it; the web process needs only a client).
- Embedded: the same :func:`run_analysis` runs in-process on one background thread, so the
  upload answers at once instead of after the analysis (a long static run takes seconds),
  and analyses run one at a time (SQLite has one writer; the embedded demo is one small
  machine). Database errors are retried with backoff, as the Celery task does.
"""

from __future__ import annotations

import logging
import time
import uuid
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from functools import lru_cache

from sqlalchemy.exc import DBAPIError
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.domain.runs import on_run_accepted
from gyroqual.persistence.db import make_engine, make_session_factory, unit_of_work
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.settings import Settings

log = logging.getLogger(__name__)

TASK_NAME = "gyroqual.analyze_run"
ANALYSIS_QUEUE = "analysis"
#: statuses from which an accepted run may be (re-)queued
QUEUEABLE = ("received", "failed", "queued")
EMBEDDED_RETRIES = 3


@lru_cache(maxsize=8)
def session_factory_for(database_url: str) -> sessionmaker[Session]:
    """One engine per database URL and process (created lazily, so after a worker's fork)."""
    return make_session_factory(make_engine(database_url))


def mark_queued(factory: sessionmaker[Session], run_id: int) -> bool:
    """Set run ``run_id`` ``queued`` (from received or failed); False when it is missing or
    already being analysed or analysed."""
    with unit_of_work(factory) as session:
        run = runs_repo.get(session, run_id)
        if run is None or run.status not in QUEUEABLE:
            return False
        run.status = "queued"
        run.progress = None
        return True


def mark_failed(factory: sessionmaker[Session], run_id: int, message: str, error_id: str) -> None:
    """Record a failed analysis on the run row (shown by ``GET /runs/{id}``)."""
    with unit_of_work(factory) as session:
        run = runs_repo.get(session, run_id)
        if run is not None:
            run.status = "failed"
            run.error_message = message
            run.error_id = error_id
            run.progress = None


def new_error_id() -> str:
    return uuid.uuid4().hex[:16]


def run_analysis(run_id: int, *, settings: Settings, factory: sessionmaker[Session]) -> str:
    """Analyse run ``run_id``; its final status (``analyzed``, ``failed``, or ``missing`` when
    there is no such run). See module doc.

    Raises
    ------
    sqlalchemy.exc.DBAPIError
        A database error, for the caller to retry (nothing of the analysis was committed).
    """
    with unit_of_work(factory) as session:
        run = runs_repo.get(session, run_id)
        if run is None:
            log.warning("analyze_run: run %s not found", run_id)
            return "missing"
        run.status = "analyzing"
        run.progress = 0.0
        run.error_id = None
    # Imported here: the analysis core (scipy, numba) costs the web process some 200 MB of
    # memory it does not need until a run is analysed (issue 2 memory goal).
    from gyroqual.domain.analysis.dut import process_run

    try:
        with unit_of_work(factory) as session:
            outcome = process_run(session=session, run_id=run_id, rule=settings.decision_rule)
        if outcome.run.status == "failed":  # the analysis rejected the data: message on the row
            log.info("analyze_run %s failed: %s", run_id, outcome.run.error)
        return outcome.run.status
    except DBAPIError:
        raise
    except Exception as exc:  # any other error ends the run failed, with a traceback id
        error_id = new_error_id()
        log.exception("analyze_run %s failed [error id %s]", run_id, error_id)
        mark_failed(factory, run_id, f"{type(exc).__name__}: {exc}", error_id)
        return "failed"


def run_analysis_retrying(
    run_id: int, *, settings: Settings, factory: sessionmaker[Session]
) -> str:
    """:func:`run_analysis` with the task's retries on database errors (embedded mode)."""
    for attempt in range(EMBEDDED_RETRIES + 1):
        try:
            return run_analysis(run_id, settings=settings, factory=factory)
        except DBAPIError as exc:
            if attempt == EMBEDDED_RETRIES:
                error_id = new_error_id()
                log.exception("analyze_run %s: database error [error id %s]", run_id, error_id)
                mark_failed(factory, run_id, f"database error: {exc.orig or exc}", error_id)
                return "failed"
            time.sleep(2.0**attempt)
    raise AssertionError("unreachable")


_dispatch: list[Callable[[int], None]] = []
_executor: list[ThreadPoolExecutor] = []
#: futures of the embedded analyses not finished yet, for callers that must wait
pending: list[Future[str]] = []


def _on_run_accepted(run_id: int) -> None:
    for dispatch in _dispatch:
        dispatch(run_id)


def _embedded_executor() -> ThreadPoolExecutor:
    if not _executor:
        _executor.append(ThreadPoolExecutor(max_workers=1, thread_name_prefix="gyroqual-analysis"))
    return _executor[0]


def make_dispatcher(settings: Settings) -> Callable[[int], None]:
    """The callable that queues run ``run_id`` for analysis under ``settings``."""
    factory = session_factory_for(settings.database_url)
    if settings.tasks_in_process:

        def embedded(run_id: int) -> None:
            if not mark_queued(factory, run_id):
                return
            fut = _embedded_executor().submit(
                run_analysis_retrying, run_id, settings=settings, factory=factory
            )
            pending.append(fut)
            fut.add_done_callback(lambda f: pending.remove(f) if f in pending else None)

        return embedded

    from celery import Celery

    client = Celery("gyroqual-client", broker=settings.broker_url)
    client.conf.update(task_serializer="json", accept_content=["json"])

    def deployment(run_id: int) -> None:
        if mark_queued(factory, run_id):
            client.send_task(TASK_NAME, args=[run_id], queue=ANALYSIS_QUEUE)

    return deployment


def install_enqueue(settings: Settings) -> None:
    """Analyse every accepted run under ``settings`` from now on (nothing when
    ``settings.analyze_on_accept`` is false); idempotent, see module doc."""
    if _on_run_accepted not in on_run_accepted:
        on_run_accepted.append(_on_run_accepted)
    _dispatch.clear()
    if settings.analyze_on_accept:
        _dispatch.append(make_dispatcher(settings))
