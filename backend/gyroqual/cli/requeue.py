"""``gyroqual requeue-runs`` and ``gyroqual dispatch``: the job queue from the command line
(docs/jobs.md).

``requeue-runs`` queues again the runs whose analysis lease expired (a killed worker) and the
runs left ``received`` or ``queued`` with no job in the queue for more than a minute
(``--all``: whatever their age, and every queued job is made due now)
(:func:`gyroqual.domain.jobs.requeue_runs`); a run under a live lease is never touched, so
it never starts a second analysis. In embedded mode the command then runs the due jobs
itself and waits for them.

``dispatch`` runs the deployment's dispatcher until stopped (SIGTERM, Ctrl-C): it sends the
queued jobs to the broker, retrying until the broker takes them, and re-queues the runs whose
lease expired (``make serve`` and docker-compose run it beside the workers).
"""

from __future__ import annotations

import argparse
import signal
import threading
from types import FrameType

from gyroqual.domain import jobs
from gyroqual.domain.queue import Dispatcher
from gyroqual.settings import Settings, get_settings


def _settings(args: argparse.Namespace) -> Settings:
    settings = get_settings()
    if args.database_url:
        settings = settings.model_copy(update={"database_url": args.database_url})
    return settings


def _requeue(args: argparse.Namespace) -> int:
    settings = _settings(args)
    factory = jobs.session_factory_for(settings.database_url)
    ids = jobs.requeue_runs(
        factory=factory,
        older_than_s=None if args.all or settings.tasks_in_process else jobs.RECEIVED_STALE_S,
    )
    print(f"requeued {len(ids)} run(s)" + (f": {', '.join(map(str, ids))}" if ids else ""))
    if settings.tasks_in_process:
        Dispatcher(settings, factory).drain()
    return 0


def _dispatch(args: argparse.Namespace) -> int:
    settings = _settings(args)
    dispatcher = Dispatcher(settings, jobs.session_factory_for(settings.database_url))
    stopped = threading.Event()

    def stop(_signum: int, _frame: FrameType | None) -> None:
        stopped.set()
        dispatcher.stop(timeout_s=0)

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)
    print(f"dispatching jobs ({settings.mode})", flush=True)
    dispatcher.start()
    while not stopped.wait(1.0):
        pass
    dispatcher.stop()
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "requeue-runs",
        help="queue again the runs whose lease expired or that were left without a job",
    )
    p.add_argument(
        "--all",
        action="store_true",
        help="whatever their age, and make every queued job due now",
    )
    p.add_argument("--database-url", default=None)
    p.set_defaults(func=_requeue)
    d = sub.add_parser(
        "dispatch",
        help="send queued jobs to the broker until stopped (beside the workers in deployment)",
    )
    d.add_argument("--database-url", default=None)
    d.set_defaults(func=_dispatch)
