"""Celery tasks: each translates a message into one domain call.

``analyze_run`` (task name ``gyroqual.analyze_run``) calls
:func:`gyroqual.domain.jobs.run_analysis`, the same function the embedded mode runs
in-process. Delivery is at least once (``acks_late``, a killed worker's message redelivered),
which the idempotent analysis makes safe. Database errors (a restarted PostgreSQL, a locked
SQLite file) are retried with exponential backoff; after the last retry the run ends
``failed`` with the message and an error id. The hard time limit is the app's
``task_time_limit`` (settings ``task_time_limit_s``); the soft one ends the run ``failed``.

``requeue_runs`` (task name ``gyroqual.requeue_runs``, run by Celery beat every
``REQUEUE_EVERY_S``) calls :func:`gyroqual.domain.jobs.requeue_runs` with the deployment's
ages (:func:`gyroqual.domain.jobs.stale_ages`): runs a lost message or a dead worker left
received, queued or analyzing are sent again.
"""

from __future__ import annotations

import logging
from typing import Any

from celery import Celery, Task, shared_task
from celery.signals import worker_init, worker_process_init
from sqlalchemy.exc import DBAPIError, OperationalError

from gyroqual.domain import jobs
from gyroqual.settings import Settings, get_settings

log = logging.getLogger(__name__)

TASK_NAME = jobs.TASK_NAME
MAX_RETRIES = 5
#: How often Celery beat sends ``gyroqual.requeue_runs``.
REQUEUE_EVERY_S = 300.0


def settings_of(app: Celery) -> Settings:
    """The settings the Celery app was built with (``create_celery``), else the environment's."""
    found = app.conf.get("gyroqual_settings")
    return found if isinstance(found, Settings) else get_settings()


@worker_init.connect
def _warm_up(**_: Any) -> None:
    """Load the analysis core before the first message, not in its task (see jobs.warm_up)."""
    jobs.warm_up()


@worker_process_init.connect
def _engines_per_process(**_: Any) -> None:
    """A forked pool process opens its own database connections (none shared with the parent)."""
    jobs.session_factory_for.cache_clear()


@shared_task(
    bind=True,
    name=TASK_NAME,
    autoretry_for=(OperationalError, DBAPIError),
    retry_backoff=2,
    retry_backoff_max=120,
    retry_jitter=True,
    max_retries=MAX_RETRIES,
    acks_late=True,
)
def analyze_run(self: Task[Any, Any], run_id: int) -> str:
    """Analyse run ``run_id``; its final status (see :func:`gyroqual.domain.jobs.run_analysis`)."""
    settings = settings_of(self.app)
    factory = jobs.session_factory_for(settings.database_url)
    try:
        return jobs.run_analysis(run_id, settings=settings, factory=factory)
    except DBAPIError as exc:
        if self.request.retries >= MAX_RETRIES:
            error_id = jobs.new_error_id()
            log.exception(
                "analyze_run %s: database error, giving up [error id %s]", run_id, error_id
            )
            try:
                jobs.mark_failed(factory, run_id, f"database error: {exc.orig or exc}", error_id)
            except DBAPIError:
                log.exception("analyze_run %s: could not record the failure", run_id)
            else:
                jobs.settle_after_failure(factory, run_id, settings)
        raise


@shared_task(bind=True, name=jobs.REQUEUE_TASK_NAME, ignore_result=True)
def requeue_runs(self: Task[Any, Any]) -> list[int]:
    """Send again the runs left received, queued or analyzing too long; their ids."""
    settings = settings_of(self.app)
    return jobs.requeue_runs(
        factory=jobs.session_factory_for(settings.database_url),
        enqueue=jobs.make_dispatcher(settings),
        ages_s=jobs.stale_ages(settings),
    )


@shared_task(
    bind=True,
    name=jobs.REPORT_TASK_NAME,
    autoretry_for=(OperationalError, DBAPIError),
    retry_backoff=2,
    retry_backoff_max=120,
    max_retries=MAX_RETRIES,
    acks_late=True,
)
def generate_report(self: Task[Any, Any], report_id: int) -> str:
    """Generate and store report ``report_id``; its final status (see
    :func:`gyroqual.domain.reports.stored.generate_report`)."""
    from gyroqual.domain.reports.stored import generate_report as generate

    settings = settings_of(self.app)
    return generate(
        report_id, settings=settings, factory=jobs.session_factory_for(settings.database_url)
    )
