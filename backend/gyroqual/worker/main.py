"""Entry point for the ``celery`` command: ``celery -A gyroqual.worker.main:celery_app worker``.

The only module that builds an app at import time, because the Celery CLI needs an attribute.
Jobs queued in the worker process are rows of the job queue like the web process's
(:mod:`gyroqual.domain.queue`); a dispatcher sends them.

Each worker process analyses one run at a time, and a deployment runs one process per core:
the BLAS / OpenMP thread pools of numpy and scipy would only make the processes compete for
the same cores (measured by benchmarks/bench_engine.py). So before numpy is imported, their
thread counts default to ``GYROQUAL_WORKER_THREADS`` (default 1; ``0`` leaves the libraries'
own defaults); a variable already set (``OMP_NUM_THREADS=4``) wins.
"""

import os

_THREADS = os.environ.get("GYROQUAL_WORKER_THREADS", "1").strip() or "1"
if _THREADS != "0":
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_name, _THREADS)

from gyroqual.settings import get_settings  # noqa: E402 - after the thread settings
from gyroqual.worker.app import create_celery  # noqa: E402

celery_app = create_celery(get_settings())
