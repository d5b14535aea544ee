"""Runs: ingesting station files, reading their channels back.

``on_run_accepted`` is the hook list the engine appends to: each callable gets the id of a
newly accepted run, after the request's transaction committed.
"""

from gyroqual.domain.runs.service import on_run_accepted

__all__ = ["on_run_accepted"]
