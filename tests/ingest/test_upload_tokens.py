"""Station tokens: created by an admin and shown once, stored hashed, accepted as
``Authorization: Bearer`` on the upload route only, scoped to a station when it names one,
revocable, with their last-used time."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Run, StationToken

CSV = b"t,out\n0.00,0.01\n0.01,0.02\n0.02,0.01\n0.03,0.02\n"


def _upload(c: TestClient, meta: dict[str, Any], content: bytes = CSV) -> Any:
    return c.post(
        "/api/v1/runs",
        files={"file": ("run.csv", content, "text/csv")},
        data={"meta": json.dumps(meta)},
    )


def _bearer(c: TestClient, token: str) -> TestClient:
    c.headers["Authorization"] = f"Bearer {token}"
    return c


def test_token_is_shown_once_and_stored_hashed(client: TestClient, session: Session) -> None:
    r = client.post("/api/v1/tokens", json={"name": "bench-4 logger"})
    assert r.status_code == 201, r.text
    created = r.json()
    secret = created["token"]
    assert secret.startswith("gqs_") and len(secret) > 40
    listed = client.get("/api/v1/tokens").json()["items"]
    assert [t["name"] for t in listed] == ["bench-4 logger"]
    assert "token" not in listed[0] and listed[0]["prefix"] == secret[:12]
    row = session.get(StationToken, created["id"])
    assert row is not None and row.secret_sha256 == hashlib.sha256(secret.encode()).hexdigest()
    assert secret not in (row.prefix + row.secret_sha256 + row.name)[12:]


def test_token_uploads_runs_and_does_nothing_else(
    client: TestClient, anon_client: TestClient, bench: Any
) -> None:
    secret = client.post("/api/v1/tokens", json={"name": "st"}).json()["token"]
    station = _bearer(anon_client, secret)
    meta = {"dut": bench.dut.serial_number, "kind": "static", "station": bench.station.name}
    r = _upload(station, meta)
    assert r.status_code == 201, r.text
    # no CSRF header needed: a bearer token is no ambient credential a browser would send
    for method, path in (("GET", "/api/v1/runs"), ("GET", f"/api/v1/runs/{r.json()['id']}")):
        denied = station.request(method, path)
        assert denied.status_code == 403 and "only upload runs" in denied.json()["detail"]
    denied = station.post(f"/api/v1/runs/{r.json()['id']}/reanalyze", json={})
    assert denied.status_code == 403
    used = client.get("/api/v1/tokens").json()["items"][0]
    assert used["last_used_at"] is not None


def test_station_scoped_token_uploads_only_its_stations_runs(
    client: TestClient, anon_client: TestClient, bench: Any
) -> None:
    other = client.post("/api/v1/stations", json={"name": "bench-9"}).json()
    secret = client.post(
        "/api/v1/tokens", json={"name": "bench-9 only", "station_id": other["id"]}
    ).json()["token"]
    station = _bearer(anon_client, secret)
    meta = {"dut": bench.dut.serial_number, "kind": "static", "station": bench.station.name}
    r = _upload(station, meta)
    assert r.status_code == 403 and r.json()["field"] == "meta.station"
    r = _upload(station, {**meta, "station": "bench-9"})
    assert r.status_code == 201, r.text


def test_station_scoped_token_names_only_its_stations_equipment(
    client: TestClient, anon_client: TestClient, bench: Any, session: Session
) -> None:
    """Another station's instrument (bench-4's rate table RT-7) or one of no station is
    refused with 403 naming meta.equipment[i], nothing stored; its own instrument is taken."""
    other = client.post("/api/v1/stations", json={"name": "bench-9"}).json()
    own = client.post(
        "/api/v1/equipment",
        json={
            "station_id": other["id"],
            "kind": "data_logger",
            "serial_number": "DL-9",
            "calibration_due_on": "2999-01-01",
        },
    )
    assert own.status_code == 201, own.text
    secret = client.post(
        "/api/v1/tokens", json={"name": "bench-9 only", "station_id": other["id"]}
    ).json()["token"]
    station = _bearer(anon_client, secret)
    meta = {"dut": bench.dut.serial_number, "kind": "static", "station": "bench-9"}
    before = session.scalar(select(func.count(Run.id)))
    for equipment in (["DL-9", bench.table.id], ["DL-9", "RT-7"]):
        r = _upload(station, {**meta, "equipment": equipment})
        assert r.status_code == 403, r.text
        assert r.json()["field"] == "meta.equipment[1]"
        assert "RT-7" in r.json()["detail"] and f"station {bench.station.id}" in r.json()["detail"]
    session.expire_all()
    assert session.scalar(select(func.count(Run.id))) == before
    r = _upload(station, {**meta, "equipment": ["DL-9"]})
    assert r.status_code == 201, r.text
    assert r.json()["station_id"] == other["id"]
    detail = client.get(f"/api/v1/runs/{r.json()['id']}").json()
    assert detail["equipment_ids"] == [own.json()["id"]]
    # a signed-in operator is not scoped: the same meta with bench-4's table is taken
    r = _upload(client, {**meta, "equipment": [bench.table.id]}, CSV + b"0.04,0.01\n")
    assert r.status_code == 201, r.text


def test_revoked_or_unknown_token_is_refused(
    client: TestClient, anon_client: TestClient, bench: Any
) -> None:
    created = client.post("/api/v1/tokens", json={"name": "st"}).json()
    r = client.delete(f"/api/v1/tokens/{created['id']}")
    assert r.status_code == 200 and r.json()["revoked_at"] is not None
    meta = {"dut": bench.dut.serial_number, "kind": "static"}
    r = _upload(_bearer(anon_client, created["token"]), meta)
    assert r.status_code == 401 and "revoked" in r.json()["detail"]
    r = _upload(_bearer(anon_client, "gqs_not-a-token"), meta)
    assert r.status_code == 401


def test_only_an_admin_creates_tokens(client_as: Any) -> None:
    for role in ("engineer", "operator", "reviewer", "auditor"):
        r = client_as(role).post("/api/v1/tokens", json={"name": "x"})
        assert r.status_code == 403, role


def test_upload_is_rate_limited(client: TestClient, bench: Any) -> None:
    client.app.state.settings = client.app.state.settings.model_copy(  # type: ignore[attr-defined]
        update={"upload_rate_per_min": 2}
    )
    meta = {"dut": bench.dut.serial_number, "kind": "static"}
    answers = [
        _upload(client, meta, CSV + f"0.0{4 + i},0.0\n".encode()).status_code for i in range(3)
    ]
    assert answers == [201, 201, 429]


def test_upload_limit_keys_on_the_validated_token(
    client: TestClient, anon_client: TestClient, bench: Any
) -> None:
    """A validated station token counts under its own id: past its limit it gets 429 while
    the signed-in operator at the same address still uploads; a random Bearer token is
    refused (401) before anything is counted."""
    client.app.state.settings = client.app.state.settings.model_copy(  # type: ignore[attr-defined]
        update={"upload_rate_per_min": 2}
    )
    secret = client.post("/api/v1/tokens", json={"name": "limited"}).json()["token"]
    meta = {"dut": bench.dut.serial_number, "kind": "static", "station": bench.station.name}
    with TestClient(client.app) as raw:
        raw.headers["Authorization"] = "Bearer gqs_" + "x" * 43
        assert [_upload(raw, meta).status_code for _ in range(3)] == [401, 401, 401]
    station = _bearer(anon_client, secret)
    answers = [
        _upload(station, meta, CSV + f"0.0{4 + i},0.0\n".encode()).status_code for i in range(3)
    ]
    assert answers == [201, 201, 429]
    r = _upload(client, meta, CSV + b"0.09,0.0\n")
    assert r.status_code == 201, r.text
