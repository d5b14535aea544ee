"""Asynchronous re-analysis, progress of a long analysis,
and the re-queueing of runs a crash or a lost message left behind; real Celery workers
against the local Redis and PostgreSQL, and the embedded mode's background thread.

Numbers: the default virtual gyro's rate sweep has an initial scale factor variation of
+1.72 % (simulator truth), inside a +/-5 % limit of 4.4.3.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import delete, update
from sqlalchemy.orm import Session, sessionmaker
from tests.worker.test_worker import _results, _run, _status, _upload

from gyroqual.cli import main as cli_main
from gyroqual.domain import jobs, queue
from gyroqual.persistence.models import JobKind, QueuedJob, Run
from gyroqual.settings import Settings, get_settings

API = "/api/v1"
LIMITS = {"4.4.3": (-5.0, 5.0, "%")}


def _leave(
    factory: sessionmaker[Session],
    run_id: int,
    status: str,
    age_s: float,
    *,
    lease_s: float | None = None,
    job: bool = False,
) -> None:
    """Put run ``run_id`` in ``status`` as if it had been left there ``age_s`` ago, with a
    lease expiring in ``lease_s`` (negative: expired), with or without a queued job."""
    now = datetime.now(UTC)
    with factory() as s:
        s.execute(
            update(Run)
            .where(Run.id == run_id)
            .values(
                status=status,
                updated_at=now - timedelta(seconds=age_s),
                lease_token="t" * 32 if lease_s is not None else None,
                lease_expires_at=now + timedelta(seconds=lease_s) if lease_s is not None else None,
            )
        )
        s.execute(delete(QueuedJob).where(QueuedJob.target_id == run_id))
        if job:
            queue.enqueue(s, JobKind.ANALYZE_RUN, run_id)
        s.commit()


def test_reanalysis_is_queued_and_supersedes(
    deploy_client: TestClient,
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """202 with the run queued; a worker analyses it again: version 2 supersedes version 1,
    the reason in its inputs, the request cleared; a second POST while nothing changed
    supersedes version 2."""
    _, serial = make_dut(LIMITS)
    run_id = _upload(deploy_client, tmp_path, "rate_sweep", serial, 21)
    workers.start()
    wait(lambda: _status(factory, run_id) == "analyzed", 120, "the first analysis")
    r = deploy_client.post(f"{API}/runs/{run_id}/reanalyze", json={"reason": "new fixture"})
    assert r.status_code == 202, r.text
    body = r.json()
    assert (body["id"], body["reason"], body["supersedes_version"]) == (run_id, "new fixture", 1)
    assert body["status"] in ("queued", "analyzing", "analyzed")  # the worker is quick
    wait(lambda: {x.version for x in _results(factory, run_id)} == {1, 2}, 120, "version 2")
    wait(lambda: _status(factory, run_id) == "analyzed", 60, "the re-analysis to end")
    rows = _results(factory, run_id)
    new = [x for x in rows if x.version == 2]
    assert new and all(x.superseded_at is None for x in new)
    assert {x.inputs["reanalysis_reason"] for x in new} == {"new fixture"}
    assert all(x.superseded_at is not None for x in rows if x.version == 1)
    run = _run(factory, run_id)
    assert (run.reanalysis, run.progress) == (None, 1.0)
    # no reason is fine too
    assert deploy_client.post(f"{API}/runs/{run_id}/reanalyze").status_code == 202
    wait(lambda: 3 in {x.version for x in _results(factory, run_id)}, 120, "version 3")


def test_reanalysis_while_analysing_conflicts(
    deploy_client: TestClient,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    tmp_path: Path,
) -> None:
    _, serial = make_dut(LIMITS)
    run_id = _upload(deploy_client, tmp_path, "rate_sweep", serial, 22)  # no worker: queued
    _leave(factory, run_id, "analyzing", 0.0, lease_s=60.0)  # being analysed
    r = deploy_client.post(f"{API}/runs/{run_id}/reanalyze", json={"reason": "again"})
    assert r.status_code == 409 and r.json()["field"] == "run_id"
    assert deploy_client.post(f"{API}/runs/{2**31 - 2}/reanalyze").status_code == 404


def test_long_static_run_reports_progress(
    deploy_client: TestClient,
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """A 1 h static record at 1 kHz: ``GET /runs/{id}`` shows a progress strictly between 0
    and 1 while a real worker analyses it, then 1 once analyzed. (Progress is written at most
    every ``jobs.PROGRESS_EVERY_S``, the first write included; 1 h at 200 Hz now computes in
    about that time on a quiet machine, so it could end with no progress written between.)"""
    _, serial = make_dut(LIMITS)
    run_id = _upload(
        deploy_client,
        tmp_path,
        "static",
        serial,
        23,
        warmup_s=60.0,
        data_length_s=3600.0,
        sample_rate_hz=1000.0,
    )
    workers.start()
    seen: list[tuple[str, float | None]] = []

    def done() -> bool:
        body = deploy_client.get(f"{API}/runs/{run_id}").json()
        seen.append((body["status"], body["progress"]))
        return body["status"] in ("analyzed", "failed")

    wait(done, 240, "the static analysis", 0.005)
    assert seen[-1] == ("analyzed", 1.0), (seen[-5:], workers.logs()[-3000:])
    inner = [p for status, p in seen if status == "analyzing" and p is not None and 0 < p < 1]
    assert inner, sorted(set(seen))
    assert inner == sorted(inner)  # never goes back


def test_requeue_picks_what_was_left(
    client_for: Callable[[Settings], Any],
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    tmp_path: Path,
) -> None:
    """docs/jobs.md "Analyses that were left behind": runs left received or queued with no
    job for over a minute, and runs whose lease expired, are queued again; a run whose job is
    still in the queue, a fresh one, and one under a live lease (however old its row) are
    not."""
    quiet = deploy_settings.model_copy(update={"dispatch_in_app": False})
    _, serial = make_dut(LIMITS)
    with client_for(quiet) as c:
        runs = [_upload(c, tmp_path, "rate_sweep", serial, 30 + i) for i in range(6)]
    _leave(factory, runs[0], "received", 120.0)  # uploaded while analyze_on_accept was off
    _leave(factory, runs[1], "received", 5.0)  # just uploaded
    _leave(factory, runs[2], "queued", 120.0)  # its job lost
    _leave(factory, runs[3], "queued", 120.0, job=True)  # waiting in the queue
    _leave(factory, runs[4], "analyzing", 400.0, lease_s=-1.0)  # a killed worker
    _leave(factory, runs[5], "analyzing", 400.0, lease_s=60.0)  # a long analysis, alive
    ids = jobs.requeue_runs(factory=factory)
    assert [i for i in ids if i in runs] == [runs[0], runs[2], runs[4]]
    assert [_status(factory, r) for r in runs] == [
        "queued",
        "received",
        "queued",
        "queued",
        "queued",
        "analyzing",
    ]
    with factory() as s:
        queued = {j.target_id for j in jobs.queued_jobs(s)}
    assert {runs[0], runs[2], runs[3], runs[4]} <= queued and runs[5] not in queued
    # --all: whatever the age, still never the live lease
    assert [i for i in jobs.requeue_runs(factory=factory, older_than_s=None) if i in runs] == [
        runs[0],
        runs[1],
        runs[2],
        runs[3],
        runs[4],
    ]
    assert _status(factory, runs[5]) == "analyzing"


def test_cli_requeue_runs_on_a_real_worker(
    client_for: Callable[[Settings], Any],
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    wait: Callable[..., Any],
    tmp_path: Path,
    monkeypatch: Any,
    capsys: Any,
) -> None:
    """A run left queued whose job was lost: ``gyroqual requeue-runs --all`` queues it again,
    the app's dispatcher sends it and a worker takes it (reusing its current results)."""
    _, serial = make_dut(LIMITS)
    # no job sent twice here (a worker slow to start), which could take the run first
    settings = deploy_settings.model_copy(update={"job_resend_s": 600.0})
    workers.settings = settings
    with client_for(settings) as client:
        run_id = _upload(client, tmp_path, "rate_sweep", serial, 40)
        workers.start()
        wait(lambda: _status(factory, run_id) == "analyzed", 120, "the first analysis")
        _leave(factory, run_id, "queued", 0.0)  # the run forgotten in queued, no job
        _requeue_by_cli(run_id, deploy_settings, monkeypatch, capsys)
        wait(lambda: _status(factory, run_id) == "analyzed", 120, "the re-queued run")
    assert {r.version for r in _results(factory, run_id)} == {1}  # idempotent: no new version
    assert _run(factory, run_id).analysis_starts == 2


def _requeue_by_cli(run_id: int, deploy_settings: Settings, monkeypatch: Any, capsys: Any) -> None:
    for name, value in {
        "GYROQUAL_MODE": "deployment",
        "GYROQUAL_DATABASE_URL": deploy_settings.database_url,
        "GYROQUAL_BROKER_URL": deploy_settings.broker_url,
        "GYROQUAL_SECRET_KEY": deploy_settings.secret_key,
        "GYROQUAL_AUDIT_KEY": deploy_settings.audit_key or "",
    }.items():
        monkeypatch.setenv(name, value)
    get_settings.cache_clear()
    try:
        assert cli_main(["requeue-runs", "--all"]) == 0
    finally:
        get_settings.cache_clear()
    assert str(run_id) in capsys.readouterr().out


def test_embedded_startup_analyses_runs_left_behind(
    client_for: Callable[[Settings], Any],
    pg_url: str,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """Embedded mode: a run the last process left received (uploaded with analyze-on-accept
    off, so with no job) is analysed when the app starts again with it on."""
    quiet = Settings(
        mode="embedded", database_url=pg_url, data_dir=tmp_path / "data", analyze_on_accept=False
    )
    _, serial = make_dut(LIMITS)
    with client_for(quiet) as c:
        run_id = _upload(c, tmp_path, "rate_sweep", serial, 50)
    assert _status(factory, run_id) == "received"
    with client_for(quiet.model_copy(update={"analyze_on_accept": True})):
        wait(lambda: _status(factory, run_id) == "analyzed", 120, "the start-up re-queue")
    assert _results(factory, run_id)
    assert _run(factory, run_id).analysis_starts == 1
