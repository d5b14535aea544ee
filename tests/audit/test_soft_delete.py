"""Soft deletion: DELETE needs a reason, hides the record from listings, cascades
to nothing, and is recorded in the audit trail as ``soft-delete``."""

from __future__ import annotations

from typing import Any

from tests.api._helpers import BMI088, post, problem

API = "/api/v1"


def _delete(client: Any, url: str, reason: str | None = "entered by mistake") -> Any:
    body = None if reason is None else {"reason": reason}
    return client.request("DELETE", url, json=body)


def _trail(client: Any, record_type: str, record_id: int) -> list[dict[str, Any]]:
    params = {"record_type": record_type, "record_id": str(record_id)}
    return client.get(f"{API}/audit", params=params).json()["items"]  # type: ignore[no-any-return]


def test_lot_and_dut_soft_delete(client: Any) -> None:
    model = post(client, f"{API}/models", BMI088)
    lot = post(client, f"{API}/lots", {"model_id": model["id"], "lot_code": "SD-1"})
    duts = post(
        client,
        f"{API}/lots/{lot['id']}/duts",
        [{"serial_number": "SD-1-01"}, {"serial_number": "SD-1-02"}],
    )

    # a reason is required (problem+json naming it); nothing changed
    assert problem(_delete(client, f"{API}/duts/{duts[0]['id']}", None), 422)["field"] == "reason"
    assert problem(_delete(client, f"{API}/duts/{duts[0]['id']}", "  "), 422)["field"] == "reason"
    assert client.get(f"{API}/lots/{lot['id']}").json()["dut_count"] == 2

    assert _delete(client, f"{API}/duts/{duts[0]['id']}", "serial misread").status_code == 204
    listed = client.get(f"{API}/lots/{lot['id']}/duts").json()
    assert [d["serial_number"] for d in listed["items"]] == ["SD-1-02"]
    assert client.get(f"{API}/lots/{lot['id']}").json()["dut_count"] == 1
    every = client.get(f"{API}/duts", params={"lot_id": lot["id"], "include_deleted": True})
    gone = next(d for d in every.json()["items"] if d["id"] == duts[0]["id"])
    assert gone["deleted_reason"] == "serial misread" and gone["deleted_at"]
    assert gone["deleted_by"] == "test-admin"  # the signed-in user
    # the DUT itself still answers, marked deleted; deleting twice is a conflict
    assert client.get(f"{API}/duts/{duts[0]['id']}").json()["deleted_at"] is not None
    assert _delete(client, f"{API}/duts/{duts[0]['id']}").status_code == 409
    # a run naming a deleted DUT finds no DUT
    assert client.get(f"{API}/duts", params={"serial": "SD-1-01"}).json()["total"] == 0

    (entry, *_) = _trail(client, "duts", duts[0]["id"])
    assert (entry["action"], entry["reason"]) == ("soft-delete", "serial misread")
    assert entry["before"]["deleted_at"] is None and entry["after"]["deleted_at"]

    # a lot: hidden from the list, its DUT stays (nothing cascades), no new DUT or campaign
    assert _delete(client, f"{API}/lots/{lot['id']}", "duplicate of SD-2").status_code == 204
    codes = [
        x["lot_code"] for x in client.get(f"{API}/lots", params={"limit": 500}).json()["items"]
    ]
    assert "SD-1" not in codes
    with_deleted = client.get(f"{API}/lots", params={"lot_code": "SD-1", "include_deleted": True})
    assert [x["deleted_reason"] for x in with_deleted.json()["items"]] == ["duplicate of SD-2"]
    assert client.get(f"{API}/duts/{duts[1]['id']}").json()["deleted_at"] is None
    r = client.post(f"{API}/duts", json={"lot_id": lot["id"], "serial_number": "SD-1-03"})
    assert problem(r, 409)["field"] == "lot_id"
    assert _trail(client, "lots", lot["id"])[0]["action"] == "soft-delete"


def test_equipment_and_plan_soft_delete(client: Any) -> None:
    eq = post(client, f"{API}/equipment", {"kind": "data_logger", "serial_number": "SD-DL-1"})
    assert problem(_delete(client, f"{API}/equipment/{eq['id']}", None), 422)["field"] == "reason"
    assert _delete(client, f"{API}/equipment/{eq['id']}", "retired").status_code == 204
    serials = [e["serial_number"] for e in client.get(f"{API}/equipment").json()["items"]]
    assert "SD-DL-1" not in serials
    assert client.get(f"{API}/equipment/{eq['id']}").json()["deleted_reason"] == "retired"

    model = post(client, f"{API}/models", BMI088)
    plan = post(client, f"{API}/plans", {"name": "sd", "model_id": model["id"]})
    assert (
        _delete(client, f"{API}/plans/{plan['id']}", "superseded by plan 'qual'").status_code == 204
    )
    listed = client.get(f"{API}/plans", params={"model_id": model["id"]}).json()
    assert listed["total"] == 0
    listed = client.get(f"{API}/plans", params={"model_id": model["id"], "include_deleted": True})
    assert [p["deleted_reason"] for p in listed.json()["items"]] == ["superseded by plan 'qual'"]
    lot = post(client, f"{API}/lots", {"model_id": model["id"], "lot_code": "SD-P"})
    r = client.post(
        f"{API}/campaigns", json={"code": "SD-C", "plan_id": plan["id"], "lot_id": lot["id"]}
    )
    assert problem(r, 409)["field"] == "plan_id"
    assert _delete(client, f"{API}/plans/999999").status_code == 404
