"""``/plans`` (Tables 5-8 conditions) and ``/campaigns`` on PostgreSQL and SQLite."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session, sessionmaker

from gyroqual.persistence.models import Campaign, PlanMeasurement, TestPlan

from ._helpers import BMI088, count, post, problem

# Category 1 mandatory Table 4 items with a measuring method (guide section 2): 4.4.2 (rate
# sweep), 4.4.10 (static) and 4.4.23 (frequency response).
SWEEP = {
    "kind": "rate_sweep",
    "label": "scale factor at TBASE",
    "conditions": {"t_base_degc": 25, "rates_dps": [-300, -150, 0, 150, 300]},
}
STATIC = {
    "kind": "static",
    "conditions": {"warmup_time_s": 600, "data_length_s": 3600, "latitude_deg": 48.1},
}
FREQ = {
    "kind": "frequency_response",
    "conditions": {"excitation": "stepped_sine", "frequencies_hz": [1, 10, 50, 100]},
}


def _setup(client: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    m = post(client, "/api/v1/models", BMI088)
    lot = post(client, "/api/v1/lots", {"model_id": m["id"], "lot_code": "L1"})
    return m, lot


def test_plan_conditions_typed_and_missing_mandatory_flagged(client: Any) -> None:
    m, _ = _setup(client)
    p = post(
        client, "/api/v1/plans", {"name": "qual", "model_id": m["id"], "measurements": [STATIC]}
    )
    assert p["version"] == 1
    assert [x["code"] for x in p["missing_items"]] == ["4.4.2", "4.4.23"]
    ms = p["measurements"]
    assert [(x["ordinal"], x["kind"]) for x in ms] == [(1, "static")]
    # Stored as the validated Conditions, ints read as the typed floats, unset fields absent.
    assert ms[0]["conditions"] == {
        "warmup_time_s": 600.0,
        "data_length_s": 3600.0,
        "latitude_deg": 48.1,
    }
    # Adding the two missing measurements clears the flag.
    r = client.post(f"/api/v1/plans/{p['id']}/measurements", json=SWEEP)
    assert r.status_code == 201
    p2 = post(client, f"/api/v1/plans/{p['id']}/measurements", FREQ)
    assert p2["missing_items"] == [] and [x["ordinal"] for x in p2["measurements"]] == [1, 2, 3]
    assert p2["measurements"][1]["conditions"]["rates_dps"] == [-300.0, -150.0, 0.0, 150.0, 300.0]
    # Saving the name again adds version 2, a full plan from the start.
    full = post(
        client,
        "/api/v1/plans",
        {"name": "qual", "model_id": m["id"], "measurements": [SWEEP, STATIC, FREQ]},
    )
    assert full["version"] == 2 and full["missing_items"] == []
    page = client.get(f"/api/v1/plans?model_id={m['id']}").json()
    assert page["total"] == 2 and [x["version"] for x in page["items"]] == [1, 2]
    assert client.get(f"/api/v1/plans/{full['id']}").json()["name"] == "qual"


def test_bad_plan_conditions_name_the_field_and_nothing_stored(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m, _ = _setup(client)

    def bad(measurement: dict[str, Any]) -> dict[str, Any]:
        body = {"name": "p", "model_id": m["id"], "measurements": [STATIC, measurement]}
        return problem(client.post("/api/v1/plans", json=body), 422)

    b = bad({"kind": "rate_sweep", "conditions": {"rates_dps": [-10, 10]}})
    assert b["field"] == "measurements[1].conditions.rates_dps"
    assert b["detail"] == (
        "measurements[1].conditions.rates_dps: rates_dps needs at least 3 rates (x1..x2n+1, n >= 1)"
    )
    b = bad({"kind": "static", "conditions": {"latitude_deg": 100}})
    assert b["field"] == "measurements[1].conditions.latitude_deg"
    b = bad({"kind": "static", "conditions": {"warmup_time_s": "ten minutes"}})
    assert b["field"] == "measurements[1].conditions.warmup_time_s"
    b = bad({"kind": "static", "conditions": {"colour": "red"}})
    assert (
        b["detail"] == "measurements[1].conditions.colour: not a specified condition of Tables 5-8"
    )
    b = bad({"kind": "spin", "conditions": {}})
    assert "body.measurements.1.kind" in b["detail"]
    b = bad({"kind": "static", "repeats": 0})
    assert "body.measurements.1.repeats" in b["detail"]
    r = client.post("/api/v1/plans", json={"name": "p", "model_id": 999999})
    assert problem(r, 404)["field"] == "model_id"
    assert count(session_factory, TestPlan) == 0 and count(session_factory, PlanMeasurement) == 0

    p = post(client, "/api/v1/plans", {"name": "p", "model_id": m["id"], "measurements": [STATIC]})
    r = client.post(
        f"/api/v1/plans/{p['id']}/measurements",
        json={"kind": "thermal", "conditions": {"hold_time_s": 0}},
    )
    assert problem(r, 422)["detail"] == "conditions.hold_time_s: hold_time_s must be > 0, got 0.0"
    assert count(session_factory, PlanMeasurement) == 1
    assert problem(client.get("/api/v1/plans/999999"), 404)["field"] == "plan_id"


def test_campaign_applies_plan_to_lot_and_moves_forward(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    m, lot = _setup(client)
    plan = post(
        client,
        "/api/v1/plans",
        {"name": "qual", "model_id": m["id"], "measurements": [SWEEP, STATIC, FREQ]},
    )
    c = post(
        client, "/api/v1/campaigns", {"code": "C-1", "plan_id": plan["id"], "lot_id": lot["id"]}
    )
    assert c["status"] == "planned"
    assert (c["lot_code"], c["model_id"], c["plan_name"], c["plan_version"]) == (
        "L1",
        m["id"],
        "qual",
        1,
    )
    assert client.get(f"/api/v1/lots/{lot['id']}").json()["state"] == "planned"
    r = client.patch(f"/api/v1/campaigns/{c['id']}", json={"status": "active", "notes": "go"})
    assert r.status_code == 200 and r.json()["status"] == "active"
    assert client.get("/api/v1/lots?state=active").json()["total"] == 1
    r = client.patch(f"/api/v1/campaigns/{c['id']}", json={"status": "planned"})
    body = problem(r, 422)
    assert body["field"] == "status"
    assert body["detail"] == "campaign 'C-1' status cannot go back from active to planned"
    assert client.get(f"/api/v1/campaigns/{c['id']}").json()["status"] == "active"

    # A plan used by a campaign is frozen: a change is a new version.
    r = client.post(f"/api/v1/plans/{plan['id']}/measurements", json=STATIC)
    assert problem(r, 422)["field"] == "plan_id"
    page = client.get(f"/api/v1/campaigns?lot_id={lot['id']}&status=active").json()
    assert page["total"] == 1 and page["items"][0]["code"] == "C-1"
    assert page["items"][0]["lot_code"] == "L1"

    # Bad input: a plan of another model, unknown ids, a duplicate code; nothing stored.
    other = post(client, "/api/v1/models", {**BMI088, "part_number": "BMI085"})
    other_plan = post(client, "/api/v1/plans", {"name": "q", "model_id": other["id"]})
    body = {"code": "C-2", "plan_id": other_plan["id"], "lot_id": lot["id"]}
    b = problem(client.post("/api/v1/campaigns", json=body), 422)
    assert b["field"] == "plan_id"
    assert b["detail"] == (
        f"test plan {other_plan['id']} is for model {other['id']} but lot 'L1' is of model {m['id']}"
    )
    b = problem(client.post("/api/v1/campaigns", json={**body, "plan_id": 999999}), 404)
    assert b["field"] == "plan_id"
    b = problem(
        client.post("/api/v1/campaigns", json={**body, "plan_id": plan["id"], "lot_id": 999999}),
        404,
    )
    assert b["field"] == "lot_id"
    b = problem(
        client.post("/api/v1/campaigns", json={**body, "plan_id": plan["id"], "code": "C-1"}), 409
    )
    assert b["field"] == "code"
    b = problem(client.post("/api/v1/campaigns", json={**body, "status": "paused"}), 422)
    assert "body.status" in b["detail"]
    assert count(session_factory, Campaign) == 1
    assert problem(client.get("/api/v1/campaigns/999999"), 404)["field"] == "campaign_id"


def test_non_finite_numbers_are_refused(client: Any) -> None:
    # JSON has no NaN, but Python's parser reads the NaN / Infinity tokens: refuse them.
    m, _ = _setup(client)
    body = '{"name": "p", "model_id": %d, "measurements": [{"kind": "static", "conditions": {"t_base_degc": NaN}}]}'
    r = client.post(
        "/api/v1/plans", content=body % m["id"], headers={"Content-Type": "application/json"}
    )
    assert problem(r, 422)["field"] == "measurements[0].conditions.t_base_degc"
    r = client.post(
        f"/api/v1/models/{m['id']}/limits",
        content='{"item_code": "4.4.11", "max": Infinity, "unit": "deg/s"}',
        headers={"Content-Type": "application/json"},
    )
    assert "body.max" in problem(r, 422)["detail"]
    assert client.get(f"/api/v1/plans?model_id={m['id']}").json()["total"] == 0
