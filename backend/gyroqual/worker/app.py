"""The Celery application factory; every setting is argued in a comment."""

from __future__ import annotations

from celery import Celery

from gyroqual.settings import Settings

ANALYSIS_QUEUE = "analysis"


def create_celery(settings: Settings) -> Celery:
    """A Celery app for ``settings``; results live in the database, not in Celery."""
    app = Celery("gyroqual", broker=settings.broker_url, include=[])
    app.conf.update(
        # The database row is the record of a task; Celery's result backend is not used.
        task_ignore_result=True,
        result_backend=None,
        # A task is acknowledged only once done, so a killed worker's task is redelivered.
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        # One message at a time per process: analyses are long and uneven.
        worker_prefetch_multiplier=1,
        task_default_queue=ANALYSIS_QUEUE,
        task_serializer="json",
        accept_content=["json"],
        # Redelivery after the visibility timeout must not race a running analysis:
        # keep it longer than the hard time limit of the longest task.
        broker_transport_options={"visibility_timeout": settings.task_time_limit_s * 2},
        task_time_limit=settings.task_time_limit_s,
        task_soft_time_limit=max(settings.task_time_limit_s - 60, 30),
        broker_connection_retry_on_startup=True,
        # In the embedded mode tasks run in-process with the same code paths.
        task_always_eager=settings.tasks_in_process,
    )
    return app
