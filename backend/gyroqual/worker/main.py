"""Entry point for the ``celery`` command: ``celery -A gyroqual.worker.main:celery_app worker``.

The only module that builds an app at import time, because the Celery CLI needs an attribute.
Runs accepted in the worker process are enqueued like the web process's (``install_enqueue``).
"""

from gyroqual.domain.jobs import install_enqueue
from gyroqual.settings import get_settings
from gyroqual.worker.app import create_celery

celery_app = create_celery(get_settings())
install_enqueue(get_settings())
