"""The run lifecycle and the job queue (docs/jobs.md): the one module that changes a run's
status refuses illegal transitions; a lease is claimed once while it is live; the
dispatcher sends due jobs, backs off while the broker refuses them and sends a job again
when no task started it. The broker here is a sender the test controls (the real broker:
tests/worker/test_faults.py); the database is the real one of the test."""

from __future__ import annotations

import re
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker
from tests.conftest import REPO
from tests.ingest.conftest import make_bench, post_run
from tests.ingest.test_upload import STATIC_CSV, meta_for

from gyroqual.domain import jobs, lifecycle, queue
from gyroqual.domain.lifecycle import IllegalTransition, RunStatus
from gyroqual.persistence.models import JobKind, QueuedJob, Run
from gyroqual.settings import Settings

S = RunStatus


def test_every_status_change_goes_through_the_lifecycle_module() -> None:
    """No module but gyroqual/domain/lifecycle.py assigns a run's status."""
    pattern = re.compile(r"\brun\.status\s*=[^=]|\bstatus\s*=\s*\"(received|analyzing|analyzed)\"")
    offenders = [
        f"{p.relative_to(REPO)}:{n}"
        for p in (REPO / "backend" / "gyroqual").rglob("*.py")
        if p.name != "lifecycle.py"
        for n, line in enumerate(p.read_text().splitlines(), 1)
        if pattern.search(line)
    ]
    assert offenders == []


def test_transitions_refuse_what_the_table_does_not_list() -> None:
    run = Run(id=1, status=S.RECEIVED)
    for to in (S.ANALYZED, S.FAILED, S.RECEIVED):  # an upload is never analysed unstarted
        with pytest.raises(IllegalTransition, match="received -> "):
            lifecycle.transition(run, to)
    lifecycle.transition(run, S.QUEUED)
    with pytest.raises(IllegalTransition):
        lifecycle.transition(run, S.ANALYZED)
    lifecycle.transition(run, S.ANALYZING)
    lifecycle.transition(run, S.ANALYZED)
    with pytest.raises(IllegalTransition):
        lifecycle.transition(run, S.FAILED)  # a result set is never marked failed afterwards
    assert all(S.RECEIVED not in targets for targets in lifecycle.TRANSITIONS.values())
    # the REST/JSON values are the enum's
    assert [s.value for s in S] == ["received", "queued", "analyzing", "analyzed", "failed"]


def _stored_run(session: Session, client: Any) -> Run:
    bench = make_bench(session)
    body = post_run(client, STATIC_CSV, meta_for(bench)).json()
    run = session.get(Run, body["id"])
    assert run is not None
    return run


def test_a_live_lease_is_claimed_once(session: Session, client: Any) -> None:
    run = _stored_run(session, client)
    at = datetime(2026, 12, 20, 3, 0, tzinfo=UTC)
    assert lifecycle.claim(session, run, token="a" * 32, lease_s=60, now=at)
    assert (run.status, run.analysis_starts) == ("analyzing", 1)
    # a second message 59 s later: the lease is live, nothing changes
    assert not lifecycle.claim(
        session, run, token="b" * 32, lease_s=60, now=at + timedelta(seconds=59)
    )
    assert (run.lease_token, run.analysis_starts) == ("a" * 32, 1)
    assert queue.requeue_expired(session, now=at + timedelta(seconds=59)) == []
    # the heartbeat renews it; past its end another task may take over
    assert lifecycle.heartbeat(session, run.id, token="a" * 32, lease_s=60, now=at)
    assert not lifecycle.heartbeat(session, run.id, token="b" * 32, lease_s=60, now=at)
    later = at + timedelta(seconds=61)
    assert queue.requeue_expired(session, now=later) == [run.id]
    assert run.status == "queued" and run.lease_token is None
    assert [(j.kind, j.target_id) for j in jobs.queued_jobs(session)] == [("analyze_run", run.id)]
    assert lifecycle.claim(session, run, token="b" * 32, lease_s=60, now=later)
    assert run.analysis_starts == 2
    lifecycle.transition(run, S.ANALYZED)
    assert not lifecycle.claim(session, run, token="c" * 32, lease_s=60, now=later)


class _Broker:
    """A sender that refuses while ``down`` and records what it took."""

    def __init__(self) -> None:
        self.down = False
        self.took: list[tuple[str, int]] = []

    def __call__(self, kind: JobKind, target_id: int) -> None:
        if self.down:
            raise ConnectionRefusedError("broker down")
        self.took.append((kind.value, target_id))


def test_dispatcher_retries_until_the_broker_takes_it_then_resends(
    session: Session, session_factory: sessionmaker[Session], tmp_path: Path
) -> None:
    settings = Settings(
        mode="deployment",
        database_url="sqlite://",
        data_dir=tmp_path,
        secret_key="x",
        job_resend_s=10.0,
        dispatch_retry_max_s=4.0,
    )
    broker = _Broker()
    dispatcher = queue.Dispatcher(settings, session_factory, send=broker)
    at = datetime(2026, 12, 20, 3, 0, tzinfo=UTC)
    queue.enqueue(session, JobKind.GENERATE_REPORT, 7, now=at)
    session.commit()
    broker.down = True
    assert dispatcher.run_once(now=at) == 0
    job = session.scalars(select(QueuedJob)).one()
    session.refresh(job)
    assert (job.failed_sends, job.sends) == (1, 0) and "broker down" in (job.last_error or "")
    # retried with backoff: 0.5 s after the first failure (then 1, 2, 4, 4 s ...)
    assert [queue.retry_after_s(settings, n) for n in range(1, 6)] == [0.5, 1.0, 2.0, 4.0, 4.0]
    assert dispatcher.run_once(now=at + timedelta(seconds=0.2)) == 0  # not due yet
    broker.down = False
    assert dispatcher.run_once(now=at + timedelta(seconds=1)) == 1
    assert broker.took == [("generate_report", 7)]
    session.refresh(job)
    assert (job.sends, job.failed_sends, job.last_error) == (1, 0, None)
    # not started by a task: sent again after 10 s, then 20 s later
    assert dispatcher.run_once(now=at + timedelta(seconds=10)) == 0
    assert dispatcher.run_once(now=at + timedelta(seconds=11.5)) == 1
    assert [queue.resend_after_s(settings, n) for n in (1, 2, 3)] == [10.0, 20.0, 40.0]
    # the task takes it: nothing left to send
    assert queue.take(session, JobKind.GENERATE_REPORT, 7) == 1
    session.commit()
    assert dispatcher.run_once(now=at + timedelta(hours=2)) == 0
    assert len(broker.took) == 2
