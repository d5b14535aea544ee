"""``gyroqual requeue-runs``: queue again the runs a crash or a lost broker message left behind.

Runs ``received`` or ``queued`` (and ``analyzing`` past the task's time limit: a dead worker)
are sent to the analysis queue again (:func:`gyroqual.domain.jobs.requeue_runs`). In
deployment only runs older than the deployment's ages are sent (a run waiting in a long
queue is not sent twice), unless ``--all``; the Celery beat task ``gyroqual.requeue_runs``
does the same every few minutes. In embedded mode every such run is analysed in this
process, and the command waits for the analyses to end.
"""

from __future__ import annotations

import argparse
from concurrent.futures import wait

from gyroqual.domain import jobs
from gyroqual.settings import get_settings


def _requeue(args: argparse.Namespace) -> int:
    settings = get_settings()
    if args.database_url:
        settings = settings.model_copy(update={"database_url": args.database_url})
    everything = args.all or settings.tasks_in_process
    ids = jobs.requeue_runs(
        factory=jobs.session_factory_for(settings.database_url),
        enqueue=jobs.make_dispatcher(settings),
        ages_s=None if everything else jobs.stale_ages(settings),
    )
    print(f"requeued {len(ids)} run(s)" + (f": {', '.join(map(str, ids))}" if ids else ""))
    if settings.tasks_in_process:
        wait(list(jobs.pending))
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "requeue-runs",
        help="queue again the runs left received, queued or analyzing (a crash, a lost message)",
    )
    p.add_argument(
        "--all",
        action="store_true",
        help="every such run now, not only those older than the deployment's ages",
    )
    p.add_argument("--database-url", default=None)
    p.set_defaults(func=_requeue)
