"""Background work: Celery tasks translate messages to domain calls, nothing else."""
