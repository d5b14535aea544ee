"""Real Celery workers (subprocesses) against the local Redis and
PostgreSQL; the embedded mode's in-process analysis; the task's idempotency.

Numbers: the default virtual gyro's rate sweep has an initial scale factor variation of
+1.72 % (simulator truth, see tests/engine/test_matrix.py), so it fails a +/-1 % limit of
4.4.3 and passes +/-5 %.
"""

from __future__ import annotations

import json
import signal
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain import jobs
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import ResultRow, Run
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate
from gyroqual.worker.app import create_celery

API = "/api/v1"


def _upload(client: TestClient, tmp: Path, kind: str, serial: str, seed: int, **kw: Any) -> int:
    sim = simulate(kind, seed=seed, dut=serial, **kw)
    path = tmp / f"{serial}_{kind}_{seed}.csv"
    write_run_csv(sim, path)
    r = client.post(
        f"{API}/runs",
        files={"file": (path.name, path.read_bytes(), "text/csv")},
        data={"meta": json.dumps(sim.meta)},
    )
    assert r.status_code == 201, r.text
    return int(r.json()["id"])


def _queued(factory: sessionmaker[Session]) -> list[Any]:
    with factory() as s:
        return jobs.queued_jobs(s)


def _run(factory: sessionmaker[Session], run_id: int) -> Run:
    with factory() as s:
        run = s.get(Run, run_id)
        assert run is not None
        return run


def _results(factory: sessionmaker[Session], run_id: int) -> list[ResultRow]:
    with factory() as s:
        return list(s.scalars(select(ResultRow).where(ResultRow.run_id == run_id)).all())


def _status(factory: sessionmaker[Session], run_id: int) -> str:
    return _run(factory, run_id).status


def test_worker_analyses_uploads_and_judges(
    deploy_client: TestClient,
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    dut_id, serial = make_dut({"4.4.3": (-1.0, 1.0, "%")})
    runs = [
        _upload(deploy_client, tmp_path, "rate_sweep", serial, 1),
        _upload(deploy_client, tmp_path, "power_on", serial, 10),
    ]
    # queued at once: no worker yet, the task waits in Redis
    assert [_status(factory, r) for r in runs] == ["queued", "queued"]
    workers.start(pool="prefork")  # the deployment's pool (time limits need it)
    for r in runs:
        wait(lambda r=r: _status(factory, r) in ("analyzed", "failed"), 180, f"run {r}")
        body = deploy_client.get(f"{API}/runs/{r}").json()
        assert body["status"] == "analyzed", (body, workers.logs()[-3000:])
    v = deploy_client.get(f"{API}/duts/{dut_id}/verdicts").json()
    item = {i["item"]: i for i in v["dut"]["items"]}["4.4.3"]
    assert item["verdict"] == "fail" and 1.0 < item["value"] < 2.5, item
    assert v["dut"]["verdict"] == "fail"
    assert "4.4.3" in {x["item"] for x in v["verdicts"]}
    assert deploy_client.get(f"{API}/runs/{runs[0]}/figures").json()["figures"]


def test_killed_worker_task_runs_again_once(
    deploy_client: TestClient,
    workers: Any,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """SIGKILL the whole worker while it analyses: Redis redelivers the unacknowledged task
    after the visibility timeout (4 s here), or the sweep queues the run again once its lease
    lapsed (3 s here, docs/jobs.md); a second worker analyses it and the run ends analyzed
    with one result set."""
    _, serial = make_dut({"4.4.3": (-5.0, 5.0, "%")})
    # a long static record (1 h at 100 Hz): its analysis lasts long enough to be caught
    run_id = _upload(
        deploy_client, tmp_path, "static", serial, 8, warmup_s=60.0, data_length_s=3600.0
    )
    first = workers.start()
    wait(lambda: _status(factory, run_id) == "analyzing", 120, "the analysis to start", 0.01)
    first.send_signal(signal.SIGKILL)
    first.wait(timeout=10)
    assert _status(factory, run_id) == "analyzing", "the analysis ended before the kill"
    assert _results(factory, run_id) == []  # nothing half-stored
    workers.start()
    wait(lambda: _status(factory, run_id) in ("analyzed", "failed"), 240, "the redelivered task")
    run = _run(factory, run_id)
    assert run.status == "analyzed", (run.error_message, workers.logs()[-3000:])
    rows = _results(factory, run_id)
    assert rows and {r.version for r in rows} == {1} and all(r.superseded_at is None for r in rows)
    assert len({(r.key, r.qualifier) for r in rows}) == len(rows)
    assert run.analysis_starts == 2 and run.lease_token is None  # the killed one, then one more


def test_task_twice_leaves_one_result_set(
    client_for: Callable[[Settings], Any],
    pg_url: str,
    deploy_settings: Settings,
    make_dut: Callable[..., tuple[int, str]],
    factory: sessionmaker[Session],
    tmp_path: Path,
) -> None:
    """The Celery task itself (eager app, the embedded mode's code path) run twice."""
    quiet = deploy_settings.model_copy(update={"analyze_on_accept": False})
    _, serial = make_dut({"4.4.3": (-5.0, 5.0, "%")})
    with client_for(quiet) as c:
        run_id = _upload(c, tmp_path, "rate_sweep", serial, 3)
    eager = create_celery(Settings(mode="embedded", database_url=pg_url))
    task = eager.tasks["gyroqual.analyze_run"]
    assert task.apply(args=(run_id,)).get() == "analyzed"
    once = sorted(r.id for r in _results(factory, run_id))
    assert task.apply(args=(run_id,)).get() == "analyzed"
    assert sorted(r.id for r in _results(factory, run_id)) == once and once
    assert _run(factory, run_id).progress == 1.0
    assert task.apply(args=(2**31 - 2,)).get() == "missing"


@pytest.mark.parametrize("backend", ["postgres", "sqlite"])
def test_embedded_upload_is_analysed_in_the_background(
    backend: str,
    client_for: Callable[[Settings], Any],
    pg_url: str,
    make_dut: Callable[..., tuple[int, str]],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    """Embedded mode (the default): the upload answers before the analysis is done, which
    runs on the web process's background thread; on SQLite (the embedded default database)
    and PostgreSQL."""
    url = pg_url
    if backend == "sqlite":
        url = f"sqlite:///{tmp_path / 'embedded.db'}"
        upgrade_head(url)
    engine = make_engine(url)
    factory = make_session_factory(engine)
    settings = Settings(
        mode="embedded", database_url=url, data_dir=tmp_path / "data", analyze_on_accept=True
    )
    dut_id, serial = make_dut({"4.4.3": (-5.0, 5.0, "%")}, factory)
    try:
        with client_for(settings) as c:
            run_id = _upload(c, tmp_path, "rate_sweep", serial, 4)
            wait(lambda: _status(factory, run_id) == "analyzed", 120, "the in-process analysis")
            wait(lambda: not _queued(factory), 10, "the job to leave the queue")
            v = c.get(f"{API}/duts/{dut_id}/verdicts").json()
            assert {i["item"]: i["verdict"] for i in v["dut"]["items"]}["4.4.3"] == "pass"
            assert c.get(f"{API}/runs/{run_id}/results").json()["results"]
            assert _run(factory, run_id).analysis_starts == 1  # analysed once
    finally:
        engine.dispose()
