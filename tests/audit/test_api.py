"""``/audit`` and ``/audit.csv``, and the reasons the API asks for."""

from __future__ import annotations

import csv
import io
import json
from typing import Any

from tests.api._helpers import BMI088, post, problem

API = "/api/v1"


def _page(client: Any, **params: Any) -> dict[str, Any]:
    r = client.get(f"{API}/audit", params=params)
    assert r.status_code == 200, r.text
    return r.json()  # type: ignore[no-any-return]


def test_limit_change_needs_a_reason_and_keeps_it(client: Any) -> None:
    model = post(client, f"{API}/models", BMI088)
    url = f"{API}/models/{model['id']}/limits"
    v1 = post(
        client,
        url,
        {"item_code": "4.4.21", "max": 3.0, "unit": "deg/h", "definition": "allan_min_raw"},
    )

    body = problem(
        client.put(
            f"{url}/4.4.21", json={"max": 2.5, "unit": "deg/h", "definition": "allan_min_raw"}
        ),
        422,
    )
    assert body["field"] == "reason" and "reason is required" in body["detail"]
    body = problem(
        client.put(
            f"{url}/4.4.21",
            json={"max": 2.5, "unit": "deg/h", "definition": "allan_min_raw", "reason": " "},
        ),
        422,
    )
    assert body["field"] == "reason"
    assert [x["version"] for x in client.get(f"{url}/4.4.21").json()] == [1]

    r = client.put(
        f"{url}/4.4.21",
        json={
            "max": 2.5,
            "unit": "deg/h",
            "definition": "allan_min_raw",
            "reason": "datasheet rev. C: BI 2.5",
        },
    )
    assert r.status_code == 201, r.text
    v2 = r.json()

    old = _page(client, record_type="datasheet_limits", record_id=str(v1["id"]))
    assert [e["action"] for e in old["items"]] == ["update", "create"]  # newest first
    stamped = old["items"][0]
    assert stamped["reason"] == "datasheet rev. C: BI 2.5"
    assert stamped["before"] == {"superseded_at": None}
    assert stamped["after"]["superseded_at"] is not None
    new = _page(client, record_type="datasheet_limits", record_id=str(v2["id"]))["items"]
    assert len(new) == 1 and new[0]["action"] == "create"
    assert new[0]["reason"] == "datasheet rev. C: BI 2.5"
    assert new[0]["before"] is None
    assert (new[0]["after"]["max"], new[0]["after"]["version"]) == (2.5, 2)
    # who: the signed-in user of the request (the client fixture's admin)
    assert (new[0]["actor_kind"], new[0]["actor_name"]) == ("user", "test-admin")
    assert new[0]["actor_id"] is not None
    # the user's own creation is on the trail, its password hash redacted
    users = _page(client, record_type="users", record_id=str(new[0]["actor_id"]))["items"]
    assert users[-1]["action"] == "create"
    assert users[-1]["after"]["password_hash"] == "[redacted]"
    assert users[-1]["after"]["username"] == "test-admin"


def test_audit_filters_paging_and_csv(client: Any) -> None:
    model = post(client, f"{API}/models", BMI088)
    for n in range(3):
        post(client, f"{API}/lots", {"model_id": model["id"], "lot_code": f"AUD-{n}"})
    lots = _page(client, record_type="lots", limit=2)
    assert lots["total"] >= 3 and len(lots["items"]) == 2 and lots["limit"] == 2
    assert [e["after"]["lot_code"] for e in lots["items"]] == ["AUD-2", "AUD-1"]
    rest = _page(client, record_type="lots", limit=2, offset=2)
    assert rest["items"][0]["after"]["lot_code"] == "AUD-0"
    assert rest["items"][0]["hash"] == lots["items"][1]["prev_hash"]

    first = lots["items"][-1]
    since = _page(client, record_type="lots", since=first["at"])
    assert {e["after"]["lot_code"] for e in since["items"]} >= {"AUD-2", "AUD-1"}
    assert _page(client, record_type="lots", until="2000-01-01T00:00:00Z")["total"] == 0
    assert _page(client, actor="nobody-at-all")["total"] == 0
    assert _page(client, action="delete", record_type="lots")["total"] == 0
    bad = problem(client.get(f"{API}/audit", params={"action": "erase"}), 422)
    assert bad["field"] == "query.action"

    facets = client.get(f"{API}/audit/facets").json()
    assert "datasheet_limits" in facets["record_types"] and "lots" in facets["record_types"]
    assert "test-admin" in facets["actors"]

    r = client.get(f"{API}/audit.csv", params={"record_type": "lots"})
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(r.text)))
    assert [json.loads(x["after"])["lot_code"] for x in rows[-3:]] == ["AUD-0", "AUD-1", "AUD-2"]
    assert rows[-1]["prev_hash"] == rows[-2]["hash"] and rows[-1]["action"] == "create"
    assert rows[-1]["at"].endswith("Z") and rows[-1]["before"] == ""


def test_audit_csv_neutralises_formula_cells(client: Any) -> None:
    """OWASP CSV injection: a text cell beginning with = + - @ tab CR (or the escape ')
    gets one ' in front (docs/exports.md); the id column stays a number. (A reason is
    stripped of surrounding white space, so a leading tab or CR is tested on text_cell.)"""
    model = post(client, f"{API}/models", BMI088)
    url = f"{API}/models/{model['id']}/limits"
    limit = {"max": 3.0, "unit": "deg/h", "definition": "allan_min_raw"}
    post(client, url, {"item_code": "4.4.21", **limit})
    reasons = ['=HYPERLINK("http://x.invalid","y")', "+1+1", "-2+3", "@SUM(A1)", "'q"]
    for n, reason in enumerate(reasons):
        r = client.put(f"{url}/4.4.21", json={**limit, "max": 2.0 - n / 10, "reason": reason})
        assert r.status_code == 201, r.text
    r = client.get(f"{API}/audit.csv", params={"record_type": "datasheet_limits"})
    assert r.status_code == 200
    rows = list(csv.DictReader(io.StringIO(r.text)))
    got = [row["reason"] for row in rows if row["reason"]]
    # each PUT supersedes the old version and creates the new one: two entries per reason
    assert got == [f"'{reason}" for reason in reasons for _ in range(2)], got
    assert all(row["id"].isdigit() for row in rows)
    assert all(row["after"][:1] in ("{", "") for row in rows)


def test_text_cell_escapes_every_formula_start_and_nothing_else() -> None:
    from gyroqual.domain.csv_cells import number_cell, text_cell

    for start in ("=", "+", "-", "@", "\t", "\r", "'"):
        assert text_cell(f"{start}1") == f"'{start}1"
    for plain in ("SN-0001", "4.4.6", "deg/h", " =1", "", None):
        assert text_cell(plain) == (plain or "")
    assert (number_cell(-0.25), number_cell(-3), number_cell(None)) == ("-0.25", "-3", "")
