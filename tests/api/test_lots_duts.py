"""``/lots`` and ``/duts`` on PostgreSQL and SQLite: paging, filters, uniqueness, bad input."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session, sessionmaker

from gyroqual.persistence.models import Dut, Lot

from ._helpers import BMI088, count, post, problem


def _lot(client: Any, model_id: int, code: str, **over: Any) -> dict[str, Any]:
    return post(client, "/api/v1/lots", {"model_id": model_id, "lot_code": code, **over})


def test_lot_create_list_filter_sort_and_page(client: Any) -> None:
    m = post(client, "/api/v1/models", BMI088)
    other = post(client, "/api/v1/models", {**BMI088, "part_number": "BMI085"})
    a = _lot(
        client, m["id"], "L-A", size=12, manufactured_on="2026-10-01", received_on="2026-11-02"
    )
    b = _lot(client, m["id"], "L-B", received_on="2026-12-01")
    c = _lot(client, other["id"], "L-C")
    assert a["part_number"] == "BMI088" and a["iec_category"] == 1
    assert a["state"] == "none" and a["dut_count"] == 0 and a["size"] == 12

    page = client.get("/api/v1/lots").json()
    assert page["total"] == 3 and [x["id"] for x in page["items"]] == [c["id"], b["id"], a["id"]]
    page = client.get("/api/v1/lots?limit=2&offset=2").json()
    assert page["total"] == 3 and [x["id"] for x in page["items"]] == [a["id"]]
    assert (page["limit"], page["offset"]) == (2, 2)
    page = client.get(f"/api/v1/lots?model_id={m['id']}&sort=lot_code").json()
    assert [x["lot_code"] for x in page["items"]] == ["L-A", "L-B"]
    page = client.get("/api/v1/lots?received_from=2026-11-15").json()
    assert [x["lot_code"] for x in page["items"]] == ["L-B"]
    assert client.get("/api/v1/lots?lot_code=-C").json()["items"][0]["id"] == c["id"]
    assert client.get(f"/api/v1/lots/{a['id']}").json()["lot_code"] == "L-A"

    r = client.get("/api/v1/lots?sort=colour")
    assert problem(r, 422)["field"] == "sort"
    r = client.get("/api/v1/lots?limit=0")
    assert "query.limit" in problem(r, 422)["detail"]
    r = client.get("/api/v1/lots?state=shipped")
    assert "query.state" in problem(r, 422)["detail"]
    r = client.get("/api/v1/lots?received_from=2026-12-01&received_to=2026-11-01")
    assert problem(r, 422)["field"] == "received_to"


def test_bad_lot_input_is_named_and_nothing_stored(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m = post(client, "/api/v1/models", BMI088)
    r = client.post("/api/v1/lots", json={"model_id": 999999, "lot_code": "X"})
    body = problem(r, 404)
    assert body["field"] == "model_id" and body["detail"] == "gyro model 999999 not found"
    r = client.post(
        "/api/v1/lots",
        json={
            "model_id": m["id"],
            "lot_code": "X",
            "manufactured_on": "2026-10-02",
            "received_on": "2026-10-01",
        },
    )
    assert problem(r, 422)["field"] == "received_on"
    r = client.post("/api/v1/lots", json={"model_id": m["id"], "lot_code": "", "size": 0})
    detail = problem(r, 422)["detail"]
    assert "body.lot_code" in detail and "body.size" in detail
    r = client.post("/api/v1/lots", json={"model_id": m["id"], "lot_code": "X", "size": 2**40})
    assert problem(r, 422)["field"] == "body.size"
    assert count(session_factory, Lot) == 0
    _lot(client, m["id"], "X")
    r = client.post("/api/v1/lots", json={"model_id": m["id"], "lot_code": "X"})
    body = problem(r, 409)
    assert body["field"] == "lot_code"
    assert body["detail"] == f"lot 'X' exists already for model {m['id']}"
    assert count(session_factory, Lot) == 1
    assert problem(client.get("/api/v1/lots/999999"), 404)["field"] == "lot_id"


def test_duts_unique_per_model_and_bulk_add_all_or_none(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m = post(client, "/api/v1/models", BMI088)
    other = post(client, "/api/v1/models", {**BMI088, "part_number": "BMI085"})
    lot = _lot(client, m["id"], "L1", size=3)
    url = f"/api/v1/lots/{lot['id']}/duts"
    created = post(client, url, [{"serial_number": "S1"}, {"serial_number": "S2", "golden": True}])
    assert [d["model_id"] for d in created] == [m["id"], m["id"]]  # taken from the lot
    assert created[1]["golden"] is True and created[0]["input_axis"] == "z"

    # The same serial under another model is a different DUT; under the same model a conflict.
    post(client, "/api/v1/duts", {"serial_number": "S1", "model_id": other["id"]})
    r = client.post("/api/v1/duts", json={"serial_number": "S1", "model_id": m["id"]})
    body = problem(r, 409)
    assert body["field"] == "serial_number"
    assert body["detail"] == f"DUT 'S1' exists already for model {m['id']}"

    # Bulk: a repeated serial, or more DUTs than the lot's size, stores none of them.
    r = client.post(url, json=[{"serial_number": "S3"}, {"serial_number": "S3"}])
    assert problem(r, 422)["field"] == "duts[1].serial_number"
    r = client.post(url, json=[{"serial_number": "S3"}, {"serial_number": "S4"}])
    body = problem(r, 409)
    assert (
        body["field"] == "lot_id" and body["detail"] == "lot 'L1' holds 3 DUTs already (its size)"
    )
    r = client.post(url, json=[{"serial_number": "S5", "input_axis": "w"}])
    assert "body.0.input_axis" in problem(r, 422)["detail"]
    r = client.post(
        "/api/v1/duts", json={"serial_number": "S6", "lot_id": lot["id"], "model_id": other["id"]}
    )
    assert problem(r, 422)["field"] == "model_id"
    r = client.post("/api/v1/duts", json={"serial_number": "S6"})
    assert problem(r, 422)["detail"] == "give model_id or lot_id"
    assert count(session_factory, Dut) == 3

    page = client.get(url).json()
    assert page["total"] == 2 and [d["serial_number"] for d in page["items"]] == ["S1", "S2"]
    assert client.get(f"/api/v1/lots/{lot['id']}").json()["dut_count"] == 2
    found = client.get("/api/v1/duts?serial=S1").json()
    assert found["total"] == 2 and {d["model_id"] for d in found["items"]} == {m["id"], other["id"]}
    found = client.get(f"/api/v1/duts?serial=S1&model_id={other['id']}").json()
    assert [d["lot_id"] for d in found["items"]] == [None]
    # A lot is found by one of its DUTs' serial numbers.
    lots = client.get("/api/v1/lots?dut_serial=S2").json()
    assert [x["id"] for x in lots["items"]] == [lot["id"]]
    assert client.get(f"/api/v1/duts/{created[0]['id']}").json()["serial_number"] == "S1"
    assert problem(client.get("/api/v1/duts/999999"), 404)["field"] == "dut_id"
    assert problem(client.get("/api/v1/lots/999999/duts"), 404)["field"] == "lot_id"


def test_dut_update_and_utc_timestamps(client: Any) -> None:
    m = post(client, "/api/v1/models", BMI088)
    d = post(client, "/api/v1/duts", {"serial_number": "G1", "model_id": m["id"]})
    # Both backends answer timestamps with their UTC offset (SQLite stores them naive).
    assert d["created_at"].endswith(("Z", "+00:00"))
    r = client.patch(f"/api/v1/duts/{d['id']}", json={"golden": True, "input_axis": "x"})
    assert r.status_code == 200, r.text
    assert (r.json()["golden"], r.json()["input_axis"]) == (True, "x")
    assert r.json()["input_axis_definition"] == ""  # not given: unchanged
    r = client.patch(f"/api/v1/duts/{d['id']}", json={"golden": None})
    assert problem(r, 422)["field"] == "golden"
    r = client.patch(f"/api/v1/duts/{d['id']}", json={"serial_number": "G2"})
    assert "body.serial_number" in problem(r, 422)["detail"]
    assert client.get(f"/api/v1/duts/{d['id']}").json()["serial_number"] == "G1"
    assert problem(client.patch("/api/v1/duts/999999", json={}), 404)["field"] == "dut_id"


def test_request_validation_names_the_first_field(client: Any) -> None:
    r = client.post("/api/v1/lots", json={"model_id": "one", "lot_code": "X"})
    body = problem(r, 422)
    assert body["field"] == "body.model_id"
    assert body["errors"][0]["field"] == "body.model_id"


def test_nul_in_text_is_bad_input(client: Any, session_factory: sessionmaker[Session]) -> None:
    m = post(client, "/api/v1/models", BMI088)
    r = client.post("/api/v1/lots", json={"model_id": m["id"], "lot_code": "L\u00001"})
    body = problem(r, 422)
    assert body["field"] == "body.lot_code" and "NUL" in body["detail"]
    assert count(session_factory, Lot) == 0
