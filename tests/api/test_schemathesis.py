"""A schema fuzzer over every operation of the API: no server error, no answer outside the
OpenAPI document (status, content type, body schema).

schemathesis (pinned in the dev extra) generates requests from the app's own OpenAPI
document, valid ones and invalid ones, and sends them to the real app in-process (ASGI)
on a scratch PostgreSQL database migrated to head and seeded with one of each record, so
ids such as 1 name something. Every request is signed in: an admin session (cookie +
``X-CSRF-Token``), and a station token (``Authorization: Bearer``) for the upload route;
both are made afresh after a request that may end them (a logout, a role change, a token
revocation), so no generated request locks the following ones out. The run is bounded (a few examples per operation and generation
mode) and deterministic (``derandomize``), so CI repeats it exactly.
"""

from __future__ import annotations

import gzip
import json
import os
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from fastapi import FastAPI
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis.checks import not_a_server_error
from schemathesis.generation import GenerationMode
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)
from sqlalchemy import update
from tests.conftest import PG_ADMIN_URL

from gyroqual.api.access import CSRF_HEADER, SESSION_COOKIE
from gyroqual.api.app import create_app
from gyroqual.domain.auth import service as auth_service
from gyroqual.domain.auth.passwords import hash_password
from gyroqual.domain.auth.schemas import TokenCreate
from gyroqual.persistence.migrate import upgrade_head
from gyroqual.persistence.models import User
from gyroqual.persistence.repositories import users as users_repo
from gyroqual.persistence.scratch import scratch_database
from gyroqual.settings import Settings

#: Examples per operation and generation mode; the whole run stays well under 2 minutes.
MAX_EXAMPLES = int(os.environ.get("GYROQUAL_FUZZ_EXAMPLES", "4"))
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
]
FUZZ_ADMIN = "fuzz-admin"
#: Operations after which the session or the token may no longer hold (a logout, a role
#: change, a revocation): the next case gets fresh ones.
MAY_LOCK_OUT = (
    "POST /api/v1/auth/logout",
    "PATCH /api/v1/users",
    "POST /api/v1/users",
    "POST /api/v1/tokens",
    "DELETE /api/v1/tokens",
)


def _app_on(url: str, data_dir: Path) -> Iterator[FastAPI]:
    """The app on the migrated database ``url``, with the fuzzing admin and one of each
    record."""
    upgrade_head(url)
    settings_ = Settings(
        database_url=url, data_dir=data_dir, mode="embedded", analyze_on_accept=False
    )
    app = create_app(settings_, frontend_dist=None)
    with app.state.session_factory() as s:
        users_repo.add(
            s,
            User(
                username=FUZZ_ADMIN,
                role="admin",
                password_hash=hash_password("fuzz admin password 1"),
            ),
        )
        s.commit()
    with TestClient(app) as client:
        _seed(app, client)
        yield app
    app.state.engine.dispose()


@pytest.fixture(scope="module")
def pg_fuzz_app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[FastAPI]:
    with scratch_database(PG_ADMIN_URL, "gyroqual_fuzz") as url:
        yield from _app_on(url, tmp_path_factory.mktemp("fuzz-pg") / "data")


@pytest.fixture(scope="module")
def sqlite_fuzz_app(tmp_path_factory: pytest.TempPathFactory) -> Iterator[FastAPI]:
    root = tmp_path_factory.mktemp("fuzz-sqlite")
    yield from _app_on(f"sqlite:///{root / 'fuzz.db'}", root / "data")


def _credentials(app: FastAPI) -> tuple[dict[str, str], str]:
    """(headers of a fresh admin session, a fresh station token) for one request.

    The admin is made active and admin again first: a generated PATCH /users may have
    disabled it or changed its role.
    """
    with app.state.session_factory() as s:
        s.execute(
            update(User).where(User.username == FUZZ_ADMIN).values(role="admin", disabled_at=None)
        )
        user = users_repo.by_username(s, FUZZ_ADMIN)
        assert user is not None
        signed = auth_service.start_session(session=s, settings=app.state.settings, user=user)
        _token, secret = auth_service.create_token(
            session=s, data=TokenCreate(name="fuzz station"), created_by=user
        )
        s.commit()
    cookie = f"{SESSION_COOKIE}={signed.secret}"
    return {"Cookie": cookie, CSRF_HEADER: signed.auth_session.csrf_token}, secret


def _seed(app: FastAPI, client: TestClient) -> None:
    """One of each record through the API, so generated ids such as 1 find something."""
    headers, _secret = _credentials(app)
    client.headers.update(headers)

    def post(url: str, body: Any) -> dict[str, Any]:
        r = client.post(url, json=body)
        assert r.status_code == 201, (url, r.text)
        return r.json()  # type: ignore[no-any-return]

    model = post(
        "/api/v1/models",
        {"part_number": "FZ-1", "manufacturer": "Fuzz", "iec_category": 3, "output_kind": "dps"},
    )
    post(
        f"/api/v1/models/{model['id']}/limits",
        {"item_code": "4.4.20", "max": 1, "unit": "deg/h", "definition": "allan_tau1"},
    )
    lot = post("/api/v1/lots", {"model_id": model["id"], "lot_code": "FZ-L1", "size": 2})
    post(f"/api/v1/lots/{lot['id']}/duts", [{"serial_number": "FZ-SN1", "input_axis": "z"}])
    station = post("/api/v1/stations", {"name": "fz-bench"})
    post(
        "/api/v1/equipment",
        {"station_id": station["id"], "kind": "rate_table", "serial_number": "FZ-RT"},
    )
    post(f"/api/v1/stations/{station['id']}/profiles", {"name": "fz-profile"})
    plan = post(
        "/api/v1/plans",
        {"name": "fz-plan", "model_id": model["id"], "measurements": [{"kind": "static"}]},
    )
    post("/api/v1/campaigns", {"code": "FZ-C1", "plan_id": plan["id"], "lot_id": lot["id"]})
    csv = b"t,out\n" + b"".join(f"{i * 0.01:.2f},0.01\n".encode() for i in range(100))
    r = client.post(
        "/api/v1/runs",
        files={"file": ("run.csv.gz", gzip.compress(csv), "application/gzip")},
        data={"meta": json.dumps({"dut": "FZ-SN1", "kind": "static"})},
    )
    assert r.status_code == 201, r.text


def _label(case_or_operation: Any) -> str:
    operation = getattr(case_or_operation, "operation", case_or_operation)
    return f"{operation.method.upper()} {operation.path}"


def _operations(app: FastAPI) -> list[Any]:
    schema = schemathesis.openapi.from_asgi("/api/v1/openapi.json", app)
    operations = [result.ok() for result in schema.get_all_operations()]
    assert len(operations) >= 90, "the document lost operations"
    return operations


def _fuzz(
    fuzz_app: FastAPI,
    operations: list[Any],
    modes: tuple[GenerationMode, ...],
    max_examples: int,
) -> tuple[Counter[str], list[str]]:
    """Run schemathesis over ``operations``; (cases per operation, failures)."""
    cases: Counter[str] = Counter()
    failures: list[str] = []
    summary: set[str] = set()
    credentials: list[tuple[dict[str, str], str]] = []
    start = time.monotonic()

    def fuzz(operation: Any, mode: GenerationMode) -> None:
        @given(case=operation.as_strategy(generation_mode=mode))
        @settings(
            max_examples=max_examples,
            derandomize=True,
            deadline=None,
            database=None,
            phases=[Phase.explicit, Phase.generate],
            suppress_health_check=list(HealthCheck),
        )
        def run(case: Any) -> None:
            if not credentials:
                credentials.append(_credentials(fuzz_app))
            headers, secret = credentials[0]
            if _label(case) == "POST /api/v1/runs":
                headers = {"Authorization": f"Bearer {secret}"}
            if _label(case).startswith(MAY_LOCK_OUT):
                credentials.clear()  # the next case signs in afresh
            cases[_label(case)] += 1
            try:
                response = case.call(headers=headers)
            except Exception as exc:  # the app raised: answered 500 (the ASGI client re-raises)
                summary.add(f"{_label(case)} -> 500 {type(exc).__name__}: {str(exc)[:120]}")
                failures.append(
                    f"{_label(case)} [{mode.value}] -> 500 {type(exc).__name__}: {exc}"
                    f"\n  reproduce: {case.as_curl_command()}"
                )
                return
            try:
                case.validate_response(response, checks=CHECKS)
            except (Exception, BaseExceptionGroup) as exc:  # collected: none stops the run
                kinds = sorted({type(e).__name__ for e in getattr(exc, "exceptions", [exc])})
                summary.add(f"{_label(case)} -> {response.status_code} {' '.join(kinds)}")
                failures.append(
                    f"{_label(case)} [{mode.value}] -> {response.status_code}: "
                    f"{str(exc).strip()[:600]}\n  reproduce: {case.as_curl_command()}"
                )

        try:
            run()
        except Unsatisfiable:  # nothing to make invalid (no parameters, no body)
            assert mode is GenerationMode.NEGATIVE, _label(operation)

    cpu_start = time.process_time()
    for operation in operations:
        for mode in modes:
            fuzz(operation, mode)
    print(
        f"\nschemathesis: {len(operations)} operations, {sum(cases.values())} cases, "
        f"{len(failures)} failures, {time.monotonic() - start:.0f} s "
        f"({time.process_time() - cpu_start:.0f} s CPU)"
    )
    print("\n".join(sorted(summary)))
    return cases, failures


def _report(failures: list[str]) -> str:
    return (
        f"schemathesis found {len(failures)} failing cases. A server error is a bug to fix; "
        "an undocumented status or content type is documented in the route's responses= "
        "(or api/openapi.py for what every route answers); a body off its schema is fixed "
        "where it is serialised. The first ones:\n" + "\n".join(failures[:20])
    )


@pytest.mark.postgres
def test_schemathesis_every_operation_finds_no_server_error_and_no_schema_violation(
    pg_fuzz_app: FastAPI,
) -> None:
    """Every operation, valid and invalid requests, on PostgreSQL (its integer and text
    limits are the strict ones)."""
    operations = _operations(pg_fuzz_app)
    cases, failures = _fuzz(
        pg_fuzz_app, operations, (GenerationMode.POSITIVE, GenerationMode.NEGATIVE), MAX_EXAMPLES
    )
    assert set(cases) == {_label(o) for o in operations}
    assert failures == [], _report(failures)


def test_schemathesis_reads_on_sqlite_conform(sqlite_fuzz_app: FastAPI) -> None:
    """Every read on SQLite, whose timestamps come back without an offset: the answers
    still say UTC where the schema says date-time."""
    operations = [o for o in _operations(sqlite_fuzz_app) if o.method.upper() == "GET"]
    cases, failures = _fuzz(sqlite_fuzz_app, operations, (GenerationMode.POSITIVE,), 2)
    assert set(cases) == {_label(o) for o in operations}
    assert failures == [], _report(failures)
