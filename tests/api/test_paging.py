"""Every platform list route is paged (limit/offset in, items/total/limit/offset out)."""

from __future__ import annotations

from typing import Any

LISTS = [
    "/api/v1/models",
    "/api/v1/lots",
    "/api/v1/lots/{lot_id}/duts",
    "/api/v1/duts",
    "/api/v1/stations",
    "/api/v1/equipment",
    "/api/v1/plans",
    "/api/v1/campaigns",
]


def test_list_routes_take_limit_offset_and_answer_a_page(app: Any) -> None:
    spec = app.openapi()
    for path in LISTS:
        op = spec["paths"][path]["get"]
        params = {p["name"]: p for p in op["parameters"]}
        assert {"limit", "offset"} <= set(params), path
        assert params["limit"]["schema"]["maximum"] == 500, path
        ref = op["responses"]["200"]["content"]["application/json"]["schema"]["$ref"]
        page = spec["components"]["schemas"][ref.rsplit("/", 1)[1]]
        assert set(page["required"]) >= {"items", "total", "limit", "offset"}, path


def test_offset_past_the_end_is_an_empty_page(client: Any) -> None:
    for path in ("/api/v1/models", "/api/v1/stations", "/api/v1/plans", "/api/v1/campaigns"):
        page = client.get(f"{path}?offset=1000").json()
        assert page["items"] == [] and page["offset"] == 1000, path
    r = client.get("/api/v1/equipment?limit=501")
    assert r.status_code == 422 and r.json()["field"] == "query.limit"


def test_ids_beyond_32_bits_are_bad_input_not_server_errors(client: Any) -> None:
    # 2**40 does not fit PostgreSQL's integer keys: refused before any query, on both backends.
    big = 2**40
    r = client.get(f"/api/v1/lots/{big}")
    assert r.status_code == 422 and r.json()["field"] == "path.lot_id"
    r = client.get(f"/api/v1/duts?model_id={big}")
    assert r.status_code == 422 and r.json()["field"] == "query.model_id"
    r = client.post("/api/v1/lots", json={"model_id": big, "lot_code": "X"})
    assert r.status_code == 422 and r.json()["field"] == "body.model_id"
    r = client.post("/api/v1/campaigns", json={"code": "C", "plan_id": 1, "lot_id": big})
    assert r.status_code == 422 and r.json()["field"] == "body.lot_id"
    assert client.get("/api/v1/lots?offset=99999999999").status_code == 422


def test_nul_in_a_text_filter_is_bad_input(client: Any) -> None:
    r = client.get("/api/v1/lots?lot_code=a%00b")
    assert r.status_code == 422 and r.json()["field"] == "query.lot_code"
    r = client.get("/api/v1/duts?serial=%00")
    assert r.status_code == 422 and r.json()["field"] == "query.serial"
