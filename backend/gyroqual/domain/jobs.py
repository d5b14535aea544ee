"""Analysis jobs: the body of the ``analyze_run`` task,
the enqueueing of accepted uploads and re-analyses, and the re-queueing of stuck runs.

:func:`run_analysis` analyses one run with
:func:`gyroqual.domain.analysis.dut.process_run` (the run's clause 5 analysis, the DUT-level
results that depend on it, the DUT's verdicts; those two are left to a run of the same DUT
still queued or being analysed, ``defer_dut``, so a DUT whose runs arrive in a batch is
judged once; a run that ends failed outside it judges its DUT with
:func:`settle_after_failure`). It logs its CPU seconds by phase (:mod:`gyroqual.domain.cpu`,
read by benchmarks/bench_engine.py). The run row records the progress:
``analyzing`` (progress 0, committed before the analysis starts), the fraction done while the
analysis reads and computes (:func:`progress_writer`, committed in steps at most every
:data:`PROGRESS_EVERY_S` from a connection of its own: the analysis reads in a read-only transaction first, then stores in one unit of
work), then ``analyzed`` (progress 1) or ``failed`` with the error message and an error id
that the log prints next to the traceback. It is idempotent (``process_run`` keeps one result
set per run and algorithm version; the storing transaction commits whole or not at all), so
at-least-once delivery is safe.

A re-analysis (:func:`request_reanalysis`, ``POST /runs/{id}/reanalyze``) is recorded on the
run (``runs.reanalysis``: reason, the result version it supersedes, who asked: the analysis's
unit of work acts as them, ``gyroqual.domain.actor``, for the audit trail) and queued after
the commit; the task forces a new version only while the current one is still that version, so
a redelivered message adds nothing, and a lost one is re-queued by :func:`requeue_runs` with
the request still on the row.

:func:`requeue_runs` re-sends the runs left ``received`` or ``queued`` (a crashed server, a
lost broker message) and those ``analyzing`` longer than a task may run (a dead worker): at
app start-up in embedded mode (everything, the process just started), by
``gyroqual requeue-runs`` and by the Celery beat task ``gyroqual.requeue_runs`` in
deployment (only runs older than :func:`stale_ages`, so a run waiting in a long queue is not
sent twice).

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
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from functools import lru_cache, partial
from typing import TYPE_CHECKING, Any

from sqlalchemy.exc import DBAPIError
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.analysis.results import Progress
from gyroqual.domain.actor import SYSTEM, Actor, act_as, actor_of
from gyroqual.domain.audit import because
from gyroqual.domain.cpu import measuring, phase, summary
from gyroqual.domain.errors import Conflict, NotFound
from gyroqual.domain.runs import on_run_accepted
from gyroqual.persistence.db import (
    make_engine,
    make_session_factory,
    read_session,
    unit_of_work,
)
from gyroqual.persistence.models import Run
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.settings import Settings

if TYPE_CHECKING:
    from gyroqual.domain.analysis.service import PreparedAnalysis

log = logging.getLogger(__name__)

TASK_NAME = "gyroqual.analyze_run"
REPORT_TASK_NAME = "gyroqual.generate_report"
REQUEUE_TASK_NAME = "gyroqual.requeue_runs"
ANALYSIS_QUEUE = "analysis"
#: statuses from which an accepted run may be (re-)queued
QUEUEABLE = ("received", "failed", "queued")
EMBEDDED_RETRIES = 3
#: Progress stored while the analysis reads and computes (storing and judging: the rest).
COMPUTED = 0.9
#: Smallest progress change worth a write (at most about 20 writes per analysis).
PROGRESS_STEP = 0.05
#: Seconds between progress writes, the first one included: an analysis shorter than this
#: (most runs: a fraction of a second) writes none, a long one about two a second. Each
#: write is a transaction of its own (a commit, a WAL flush) that a poller could not see
#: before the run is analyzed anyway.
PROGRESS_EVERY_S = 0.25
#: A run still ``received`` this long after its upload lost its enqueue (deployment).
RECEIVED_STALE_S = 60.0

Enqueue = Callable[[int], None]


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


def settle_after_failure(factory: sessionmaker[Session], run_id: int, settings: Settings) -> None:
    """Judge the DUT of a run that ended failed outside the analysis's unit of work, when no
    other run of it is pending: runs of the DUT stored earlier may have left it to this one
    (``process_run(defer_dut=True)``). Best effort: an error is logged."""
    from gyroqual.domain.analysis.dut import settle_dut_if_idle  # see run_analysis

    try:
        with unit_of_work(factory) as session:
            run = runs_repo.get(session, run_id)
            if run is not None:
                settle_dut_if_idle(session=session, dut_id=run.dut_id, rule=settings.decision_rule)
    except Exception:
        log.exception("analyze_run %s: its DUT could not be judged after the failure", run_id)


def new_error_id() -> str:
    return uuid.uuid4().hex[:16]


def progress_writer(factory: sessionmaker[Session], run_id: int) -> Progress:
    """A progress callback that stores the fraction done (scaled to 0..:data:`COMPUTED`) on
    run ``run_id`` in short transactions of its own, in steps of :data:`PROGRESS_STEP` at
    most every :data:`PROGRESS_EVERY_S`. Best effort: a failed write is logged, the analysis
    goes on."""
    last = [0.0, time.monotonic()]

    def write(fraction: float) -> None:
        value = round(COMPUTED * fraction, 4)
        now = time.monotonic()
        if value - last[0] < PROGRESS_STEP or now - last[1] < PROGRESS_EVERY_S:
            return
        last[0], last[1] = value, now
        try:
            with unit_of_work(factory) as session:
                runs_repo.set_progress(session, run_id, value)
        except DBAPIError:
            log.warning("analyze_run %s: progress %.2f not stored", run_id, value, exc_info=True)

    return write


@dataclass(frozen=True)
class _Start:
    force: bool
    reason: str | None
    reuse: bool
    actor: Actor = SYSTEM
    """Who asked for the re-analysis: the analysis's unit of work acts as them (audit)."""


def _actor_of_request(request: dict[str, object]) -> Actor:
    who = request.get("requested_by")
    if not isinstance(who, dict) or who.get("kind") not in ("user", "token", "system"):
        return SYSTEM
    return Actor(who["kind"], who.get("id"), str(who.get("name", "")), who.get("role"))


def _start(factory: sessionmaker[Session], run_id: int) -> _Start | None:
    """Set the run ``analyzing`` (committed); None when there is no such run."""
    from gyroqual.domain.analysis.service import results_are_current  # see run_analysis

    with unit_of_work(factory) as session:
        run = runs_repo.get(session, run_id)
        if run is None:
            return None
        request = dict(run.reanalysis or {})
        force = bool(request) and results_repo.max_version(
            session, dut_id=run.dut_id, run_id=run.id
        ) <= int(request.get("after_version") or 0)
        if request and not force:  # honoured already (a redelivered message)
            run.reanalysis = None
        run.status = "analyzing"
        run.progress = 0.0
        run.error_id = None
        reuse = not force and results_are_current(session, run_id=run.id)
        actor = _actor_of_request(request) if force else SYSTEM
        return _Start(force, request.get("reason") if force else None, reuse, actor)


def warm_up() -> None:
    """Import the analysis core and load its compiled Allan kernels from numba's disk cache
    (about a second of CPU), so that a worker pays it at start-up rather than in the first
    run it analyses (the web process never calls this: see :func:`run_analysis`)."""
    import numpy as np

    from gyroqual.analysis.noise import overlapping_adev
    from gyroqual.domain.analysis import dut  # noqa: F401 - the import is the warm-up

    overlapping_adev(np.random.default_rng(0).normal(size=4096), 0.01)


def run_analysis(run_id: int, *, settings: Settings, factory: sessionmaker[Session]) -> str:
    """Analyse run ``run_id``; its final status (``analyzed``, ``failed``, or ``missing`` when
    there is no such run). See module doc.

    Raises
    ------
    sqlalchemy.exc.DBAPIError
        A database error, for the caller to retry (nothing of the analysis was committed).
    """
    with measuring() as seconds:
        status = _run_analysis(run_id, settings=settings, factory=factory)
    log.info("analyze_run %s cpu: %s", run_id, summary(seconds))
    return status


def _run_analysis(run_id: int, *, settings: Settings, factory: sessionmaker[Session]) -> str:
    """:func:`run_analysis` (its CPU time measured by phase)."""
    # Imported here: the analysis core (scipy, numba) costs the web process some 200 MB of
    # memory it does not need until a run is analysed.
    from gyroqual.domain.analysis.dut import process_run
    from gyroqual.domain.analysis.service import prepare_analysis

    with phase("start"):
        start = _start(factory, run_id)
    if start is None:
        log.warning("analyze_run: run %s not found", run_id)
        return "missing"
    try:
        prepared: PreparedAnalysis | None = None
        if not start.reuse:  # read and compute in a read-only transaction, reporting progress
            reader = read_session(factory)
            try:
                prepared = prepare_analysis(
                    session=reader, run_id=run_id, progress=progress_writer(factory, run_id)
                )
            finally:
                reader.rollback()
                reader.close()
        with phase("commit"), unit_of_work(factory) as session:
            act_as(session, start.actor)
            with phase("process"), because(session, start.reason):
                outcome = process_run(
                    session=session,
                    run_id=run_id,
                    rule=settings.decision_rule,
                    force=start.force,
                    reason=start.reason,
                    prepared=prepared,
                    defer_dut=True,
                )
                run = runs_repo.get(session, run_id)
                if run is not None and start.force:
                    run.reanalysis = None
        if outcome.reanalysed:
            log.info(
                "analyze_run %s re-analysed runs %s (a new measured scale factor)",
                run_id,
                ",".join(map(str, outcome.reanalysed)),
            )
        if outcome.run.status == "failed":  # the analysis rejected the data: message on the row
            log.info("analyze_run %s failed: %s", run_id, outcome.run.error)
        return outcome.run.status
    except DBAPIError:
        raise
    except Exception as exc:  # any other error ends the run failed, with a traceback id
        error_id = new_error_id()
        log.exception("analyze_run %s failed [error id %s]", run_id, error_id)
        mark_failed(factory, run_id, f"{type(exc).__name__}: {exc}", error_id)
        settle_after_failure(factory, run_id, settings)
        return "failed"


def request_reanalysis(
    *,
    session: Session,
    run_id: int,
    reason: str | None,
    enqueue: Enqueue,
    now: datetime | None = None,
) -> tuple[Run, int]:
    """Record a re-analysis of run ``run_id`` (a new result version supersedes the
    current one) and queue it once ``session`` commits (``session.info["after_commit"]``).
    The run and the result version the re-analysis supersedes (0: none yet).

    Raises
    ------
    NotFound
        No run ``run_id``.
    Conflict
        The run is being analysed now.
    """
    run = runs_repo.get(session, run_id)
    if run is None:
        raise NotFound(f"run {run_id} not found", field="run_id")
    if run.status == "analyzing":
        raise Conflict(
            f"run {run_id} is being analysed; ask again once it is analyzed or failed",
            field="run_id",
        )
    current = results_repo.max_version(session, dut_id=run.dut_id, run_id=run.id)
    who = actor_of(session)
    run.reanalysis = {
        "reason": reason,
        "after_version": current,
        "requested_at": (now or datetime.now(UTC)).isoformat(),
        "requested_by": {"kind": who.kind, "id": who.id, "name": who.name, "role": who.role},
    }
    run.status = "queued"
    run.progress = None
    session.flush()
    session.info.setdefault("after_commit", []).append(partial(enqueue, run.id))
    return run, current


def stale_ages(settings: Settings) -> tuple[float, float, float]:
    """Seconds after which a ``received``, ``queued`` and ``analyzing`` run is taken as lost
    in deployment: a minute; the broker's redelivery (visibility) timeout; the task's hard
    time limit (the worker would have killed it)."""
    visibility = settings.task_visibility_timeout_s or settings.task_time_limit_s * 2
    return RECEIVED_STALE_S, float(visibility), float(settings.task_time_limit_s)


def requeue_runs(
    *,
    factory: sessionmaker[Session],
    enqueue: Enqueue,
    ages_s: tuple[float, float, float] | None = None,
    now: datetime | None = None,
) -> list[int]:
    """Queue again the runs left ``received``, ``queued`` or ``analyzing`` (see module doc)
    whose row changed more than ``ages_s`` (received, queued, analyzing) seconds ago; None:
    every such run (embedded start-up). The ids sent, oldest first."""
    at = now or datetime.now(UTC)
    received_s, queued_s, analyzing_s = ages_s or (0.0, 0.0, 0.0)

    def before(age_s: float) -> datetime | None:
        return at - timedelta(seconds=age_s) if ages_s is not None else None

    with unit_of_work(factory) as session:
        ids = runs_repo.ids_in_status(
            session, statuses=["received"], updated_before=before(received_s)
        )
        ids += runs_repo.ids_in_status(
            session, statuses=["queued"], updated_before=before(queued_s)
        )
        stuck = runs_repo.ids_in_status(
            session, statuses=["analyzing"], updated_before=before(analyzing_s)
        )
        for run_id in stuck:  # a dead worker's run: queueable again
            run = runs_repo.get(session, run_id)
            if run is not None:
                run.status = "queued"
                run.progress = None
    ids = sorted(ids + stuck)
    for run_id in ids:
        log.info("requeue: run %s", run_id)
        enqueue(run_id)
    return ids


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
                settle_after_failure(factory, run_id, settings)
                return "failed"
            time.sleep(2.0**attempt)
    raise AssertionError("unreachable")


_dispatch: list[Enqueue] = []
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


def _submit_embedded(fn: Callable[..., str], *args: object, **kwargs: object) -> None:
    """Run ``fn`` on the embedded background thread, tracked in :data:`pending`."""
    fut = _embedded_executor().submit(fn, *args, **kwargs)
    pending.append(fut)
    fut.add_done_callback(lambda f: pending.remove(f) if f in pending else None)


def _celery_client(settings: Settings) -> Any:
    from celery import Celery

    client = Celery("gyroqual-client", broker=settings.broker_url)
    client.conf.update(task_serializer="json", accept_content=["json"])
    return client


def make_dispatcher(settings: Settings) -> Enqueue:
    """The callable that queues run ``run_id`` for analysis under ``settings``."""
    factory = session_factory_for(settings.database_url)
    if settings.tasks_in_process:

        def embedded(run_id: int) -> None:
            if mark_queued(factory, run_id):
                _submit_embedded(run_analysis_retrying, run_id, settings=settings, factory=factory)

        return embedded

    client = _celery_client(settings)

    def deployment(run_id: int) -> None:
        if mark_queued(factory, run_id):
            client.send_task(TASK_NAME, args=[run_id], queue=ANALYSIS_QUEUE)

    return deployment


def make_report_dispatcher(settings: Settings) -> Enqueue:
    """The callable that queues the generation of stored report ``report_id``:
    the Celery task ``gyroqual.generate_report`` in deployment, else the embedded background
    thread the analyses run on (one writer at a time)."""
    from gyroqual.domain.reports.stored import generate_report

    factory = session_factory_for(settings.database_url)
    if settings.tasks_in_process:

        def embedded(report_id: int) -> None:
            _submit_embedded(generate_report, report_id, settings=settings, factory=factory)

        return embedded

    client = _celery_client(settings)

    def deployment(report_id: int) -> None:
        client.send_task(REPORT_TASK_NAME, args=[report_id], queue=ANALYSIS_QUEUE)

    return deployment


def install_enqueue(settings: Settings) -> Enqueue:
    """Analyse every accepted run under ``settings`` from now on (nothing when
    ``settings.analyze_on_accept`` is false); idempotent, see module doc. Returns the
    dispatcher, for re-analyses and re-queued runs (queued whatever ``analyze_on_accept``)."""
    if _on_run_accepted not in on_run_accepted:
        on_run_accepted.append(_on_run_accepted)
    _dispatch.clear()
    dispatcher = make_dispatcher(settings)
    if settings.analyze_on_accept:
        _dispatch.append(dispatcher)
    return dispatcher
