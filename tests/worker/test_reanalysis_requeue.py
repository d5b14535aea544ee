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
from sqlalchemy import update
from sqlalchemy.orm import Session, sessionmaker
from tests.worker.test_worker import _results, _run, _status, _upload

from gyroqual.cli import main as cli_main
from gyroqual.domain import jobs
from gyroqual.persistence.models import Run
from gyroqual.settings import Settings, get_settings

API = "/api/v1"
LIMITS = {"4.4.3": (-5.0, 5.0, "%")}


def _age(factory: sessionmaker[Session], run_id: int, status: str, seconds: float) -> None:
    """Put run ``run_id`` in ``status`` as if it had been left there ``seconds`` ago."""
    with factory() as s:
        s.execute(
            update(Run)
            .where(Run.id == run_id)
            .values(status=status, updated_at=datetime.now(UTC) - timedelta(seconds=seconds))
        )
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
    _age(factory, run_id, "analyzing", 0)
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
    """A 1 h static record at 200 Hz (the benchmark's): ``GET /runs/{id}`` shows a progress
    strictly between 0 and 1 while a real worker analyses it, then 1 once analyzed."""
    _, serial = make_dut(LIMITS)
    run_id = _upload(
        deploy_client,
        tmp_path,
        "static",
        serial,
        23,
        warmup_s=60.0,
        data_length_s=3600.0,
        sample_rate_hz=200.0,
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


def test_requeue_picks_what_was_left_by_age(
    deploy_client: TestClient,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    tmp_path: Path,
) -> None:
    """Deployment ages (received 60 s, queued: the visibility timeout, 4 s here; analyzing:
    the time limit, 300 s here): only runs older than them are sent again."""
    _, serial = make_dut(LIMITS)
    runs = [_upload(deploy_client, tmp_path, "rate_sweep", serial, 30 + i) for i in range(6)]
    left = {
        runs[0]: ("received", 120.0),  # an upload whose enqueue was lost
        runs[1]: ("received", 5.0),  # just uploaded
        runs[2]: ("queued", 10.0),  # its message lost (or redelivered by Redis soon)
        runs[3]: ("queued", 1.0),
        runs[4]: ("analyzing", 400.0),  # a dead worker
        runs[5]: ("analyzing", 100.0),  # still within its time limit
    }
    for run_id, (status, age) in left.items():
        _age(factory, run_id, status, age)
    sent: list[int] = []
    ids = jobs.requeue_runs(
        factory=factory, enqueue=sent.append, ages_s=jobs.stale_ages(deploy_settings)
    )
    mine = [i for i in ids if i in left]
    assert mine == sorted([runs[0], runs[2], runs[4]]) and set(mine) <= set(sent)
    assert _status(factory, runs[4]) == "queued"  # queueable again
    assert _status(factory, runs[5]) == "analyzing"


def test_cli_requeue_runs_on_a_real_worker(
    deploy_client: TestClient,
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    deploy_settings: Settings,
    wait: Callable[..., Any],
    tmp_path: Path,
    monkeypatch: Any,
    capsys: Any,
) -> None:
    """A run left queued whose message the broker lost: ``gyroqual requeue-runs --all``
    sends it again and a worker analyses it."""
    _, serial = make_dut(LIMITS)
    run_id = _upload(deploy_client, tmp_path, "rate_sweep", serial, 40)
    workers.start()
    wait(lambda: _status(factory, run_id) == "analyzed", 120, "the first analysis")
    with factory() as s:  # the run forgotten in queued, its results never stored
        s.execute(update(Run).where(Run.id == run_id).values(status="queued"))
        s.commit()
    for name, value in {
        "GYROQUAL_MODE": "deployment",
        "GYROQUAL_DATABASE_URL": deploy_settings.database_url,
        "GYROQUAL_BROKER_URL": deploy_settings.broker_url,
        "GYROQUAL_SECRET_KEY": deploy_settings.secret_key,
    }.items():
        monkeypatch.setenv(name, value)
    get_settings.cache_clear()
    try:
        assert cli_main(["requeue-runs", "--all"]) == 0
    finally:
        get_settings.cache_clear()
    assert str(run_id) in capsys.readouterr().out
    wait(lambda: _status(factory, run_id) == "analyzed", 120, "the re-queued run")
    assert {r.version for r in _results(factory, run_id)} == {1}  # idempotent: no new version


def test_embedded_startup_analyses_runs_left_behind(
    client_for: Callable[[Settings], Any],
    pg_url: str,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """Embedded mode: a run the last process left received (it crashed before analysing)
    is analysed when the app starts again."""
    quiet = Settings(
        mode="embedded", database_url=pg_url, data_dir=tmp_path / "data", analyze_on_accept=False
    )
    _, serial = make_dut(LIMITS)
    with client_for(quiet) as c:
        run_id = _upload(c, tmp_path, "rate_sweep", serial, 50)
    assert _status(factory, run_id) == "received"
    with client_for(quiet.model_copy(update={"analyze_on_accept": True})):
        wait(lambda: _status(factory, run_id) == "analyzed", 120, "the start-up re-queue")
        wait(lambda: not jobs.pending, 60, "the background analyses")
    assert _results(factory, run_id)
