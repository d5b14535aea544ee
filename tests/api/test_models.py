"""``/models`` and ``/models/{id}/limits`` on PostgreSQL and SQLite (``client`` fixture)."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.persistence.models import DatasheetLimit, GyroModel

ADIS = {
    "part_number": "ADIS16470",
    "manufacturer": "Analog Devices",
    "iec_category": 2,
    "output_kind": "LSB",
}


def _count(factory: sessionmaker[Session], table: type) -> int:
    with factory() as s:
        return int(s.scalar(select(func.count()).select_from(table)) or 0)


def _model(client: Any, **over: Any) -> dict[str, Any]:
    r = client.post("/api/v1/models", json={**ADIS, **over})
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


def test_create_get_list_model(client: Any) -> None:
    m = _model(client)
    assert m["iec_category"] == 2 and m["output_kind"] == "LSB" and m["ratiometric"] is False
    assert client.get(f"/api/v1/models/{m['id']}").json()["part_number"] == "ADIS16470"
    page = client.get("/api/v1/models?category=2").json()
    assert [x["id"] for x in page["items"]] == [m["id"]]
    assert (page["total"], page["limit"], page["offset"]) == (1, 50, 0)
    assert client.get("/api/v1/models?category=3").json()["items"] == []
    r = client.get("/api/v1/models?category=4")
    assert r.status_code == 422 and "query.category" in r.json()["detail"]
    _model(client, part_number="ADIS16475")
    page = client.get("/api/v1/models?limit=1&offset=1").json()
    assert page["total"] == 2 and [x["part_number"] for x in page["items"]] == ["ADIS16475"]


def test_bad_model_input_is_named_and_nothing_stored(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    r = client.post("/api/v1/models", json={**ADIS, "iec_category": 4})
    assert r.status_code == 422
    assert r.headers["content-type"].startswith("application/problem+json")
    assert "body.iec_category" in r.json()["detail"]
    r = client.post("/api/v1/models", json={**ADIS, "output_kind": "mA"})
    assert r.status_code == 422 and "body.output_kind" in r.json()["detail"]
    assert _count(session_factory, GyroModel) == 0
    _model(client)
    r = client.post("/api/v1/models", json=ADIS)
    assert r.status_code == 409
    assert r.json()["detail"] == "model Analog Devices ADIS16470 exists already"
    assert r.json()["field"] == "part_number"
    assert _count(session_factory, GyroModel) == 1
    assert client.get("/api/v1/models/999999").status_code == 404


def test_limits_add_version_and_missing_mandatory(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m = _model(client)
    url = f"/api/v1/models/{m['id']}/limits"
    # Category 2 mandatory Table 4 items (guide): 4.4.1 4.4.2 4.4.3 4.4.4 4.4.10 4.4.23, plus
    # the Table 2 and 3 items marked M; none have a limit yet.
    first = client.get(url).json()
    missing = {i["code"] for i in first["missing_mandatory"]}
    assert {"4.4.1", "4.4.2", "4.4.3", "4.4.4", "4.4.10", "4.4.23"} <= missing
    assert "4.4.20" not in missing  # ARW is optional for category 2

    # ADIS16470 datasheet: ARW 0.34 deg/sqrt(h) (1 sigma), read from the Allan curve.
    r = client.post(
        url,
        json={
            "item_code": "4.4.20",
            "typ": 0.34,
            "unit": "deg/sqrt(h)",
            "definition": "allan_tau1",
        },
    )
    assert r.status_code == 201, r.text
    lim = r.json()
    assert lim["version"] == 1 and lim["superseded_at"] is None
    assert lim["item_name"] == "angular random walk"
    assert lim["unused_columns"] == ["typ"]  # the catalogue says 4.4.20 uses max

    r = client.post(url, json={"item_code": "4.4.2", "typ": 10.0, "unit": "LSB/(deg/s)"})
    assert r.status_code == 201
    assert "4.4.2" not in {i["code"] for i in client.get(url).json()["missing_mandatory"]}

    # Changing a limit adds a version; the old row is kept, stamped superseded.
    r = client.put(
        f"{url}/4.4.20",
        json={
            "max": 0.4,
            "unit": "deg/sqrt(h)",
            "definition": "allan_tau1",
            "warning_band_pct": 10,
            "reason": "datasheet rev. C tightens ARW",
        },
    )
    assert r.status_code == 201, r.text
    assert r.json()["version"] == 2 and r.json()["unused_columns"] == []
    current = [x for x in client.get(url).json()["limits"] if x["item_code"] == "4.4.20"]
    assert [(x["version"], x["max"]) for x in current] == [(2, 0.4)]
    hist = [
        x for x in client.get(f"{url}?history=true").json()["limits"] if x["item_code"] == "4.4.20"
    ]
    assert [x["version"] for x in hist] == [1, 2]
    assert hist[0]["superseded_at"] is not None and hist[1]["superseded_at"] is None
    assert _count(session_factory, DatasheetLimit) == 3


def test_bad_limits_are_named_and_nothing_stored(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m = _model(client)
    url = f"/api/v1/models/{m['id']}/limits"
    cases = [
        (
            {"item_code": "4.9.9", "max": 1.0, "unit": "deg/s"},
            422,
            "item_code '4.9.9' is not an IEC 62047-20 item",
        ),
        (
            {"item_code": "4.4.11", "unit": "deg/s"},
            422,
            "limit for 4.4.11: give at least one of min, typ, max",
        ),
        (
            {"item_code": "4.4.11", "min": 1.0, "max": -1.0, "unit": "deg/s"},
            422,
            "limit for 4.4.11: min 1.0 is greater than max -1.0",
        ),
        (
            {"item_code": "4.4.21", "max": 0.5, "unit": "deg/h"},
            422,
            "definition for 4.4.21 must be one of allan_min_over_0664, allan_min_raw, got None",
        ),
        (
            {"item_code": "4.4.11", "max": 0.5, "unit": "deg/s", "definition": "allan_tau1"},
            422,
            "item 4.4.11 has no definition vocabulary; leave definition empty",
        ),
    ]
    for body, code, detail in cases:
        r = client.post(url, json=body)
        assert r.status_code == code, body
        assert r.json()["detail"] == detail
    r = client.post(url, json={"item_code": "4.4.11", "max": 0.5, "unit": "furlong"})
    assert r.status_code == 422 and r.json()["field"] == "unit"
    assert r.json()["detail"].startswith("unit 'furlong' is not a known limit unit")
    r = client.post(
        url, json={"item_code": "4.4.11", "max": 0.5, "unit": "deg/s", "warning_band_pct": 150}
    )
    assert r.status_code == 422 and "body.warning_band_pct" in r.json()["detail"]
    assert _count(session_factory, DatasheetLimit) == 0

    ok = {"item_code": "4.4.11", "min": -0.6, "max": 0.6, "unit": "deg/s"}
    assert client.post(url, json=ok).status_code == 201
    r = client.post(url, json=ok)
    assert r.status_code == 409
    assert r.json()["detail"] == (
        f"model {m['id']} has a limit for 4.4.11 already (version 1); add a new version instead"
    )
    r = client.put(f"{url}/4.4.14", json={"max": 1.0, "unit": "deg/s"})
    assert r.status_code == 404
    assert (
        r.json()["detail"] == f"model {m['id']} has no limit for 4.4.14 to version; add one first"
    )
    r = client.put(f"{url}/4.4.11", json={"min": 1.0, "max": 0.0, "unit": "deg/s"})
    assert r.status_code == 422
    # The failed version left the current limit untouched.
    rows = client.get(f"{url}?history=true").json()["limits"]
    assert [(x["version"], x["superseded_at"]) for x in rows] == [(1, None)]
    assert _count(session_factory, DatasheetLimit) == 1
    assert client.post("/api/v1/models/999999/limits", json=ok).status_code == 404


def test_limit_version_effective_dates(client: Any) -> None:
    m = _model(client)
    url = f"/api/v1/models/{m['id']}/limits"
    body = {
        "item_code": "4.4.2",
        "typ": 10.0,
        "unit": "LSB/(deg/s)",
        "effective_from": "2025-01-01",
    }
    assert client.post(url, json=body).status_code == 201
    r = client.put(
        f"{url}/4.4.2", json={"typ": 10.1, "unit": "LSB/(deg/s)", "effective_from": "2024-12-31"}
    )
    assert r.status_code == 422 and r.json()["field"] == "effective_from"
    assert r.json()["detail"] == (
        "effective_from 2024-12-31 is before version 1's effective_from 2025-01-01"
    )
    r = client.put(
        f"{url}/4.4.2",
        json={
            "typ": 10.1,
            "unit": "LSB/(deg/s)",
            "effective_from": "2026-03-01",
            "reason": "new datasheet revision",
        },
    )
    assert r.status_code == 201 and r.json()["effective_from"] == "2026-03-01"
    # a version dated after today is refused: it would apply at once, not from that date
    tomorrow = (datetime.now(UTC).date() + timedelta(days=1)).isoformat()
    r = client.put(
        f"{url}/4.4.2",
        json={"typ": 10.2, "unit": "LSB/(deg/s)", "effective_from": tomorrow, "reason": "rev. C"},
    )
    assert r.status_code == 422 and r.json()["field"] == "effective_from"
    assert r.json()["detail"].startswith(f"effective_from {tomorrow} is in the future")
    hist = client.get(f"{url}/4.4.2").json()
    assert [(x["version"], x["typ"], x["effective_from"]) for x in hist] == [
        (1, 10.0, "2025-01-01"),
        (2, 10.1, "2026-03-01"),
    ]
    r = client.get(f"{url}/4.4.20")
    assert r.status_code == 404 and r.json()["field"] == "item_code"
    r = client.get(f"{url}/4.9.9")
    assert r.status_code == 422 and r.json()["field"] == "item_code"


def test_catalogue_routes(client: Any) -> None:
    # Guide section 2: the Table 4 items mandatory for category 1 are 4.4.1, 4.4.2, 4.4.10, 4.4.23.
    r = client.get("/api/v1/catalogue/items?category=1&table=4")
    assert [i["code"] for i in r.json()] == ["4.4.1", "4.4.2", "4.4.10", "4.4.23"]
    assert len(client.get("/api/v1/catalogue/items").json()) == 11 + 8 + 25
    r = client.get("/api/v1/catalogue/items?category=4")
    assert r.status_code == 422 and "query.category" in r.json()["detail"]
    defs = client.get("/api/v1/catalogue/definitions?item_code=4.4.21").json()
    assert {d["definition"] for d in defs} == {"allan_min_over_0664", "allan_min_raw"}
