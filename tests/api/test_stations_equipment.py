"""``/stations`` and ``/equipment`` (IEC 62047-20 Annex A calibration) on both backends."""

from __future__ import annotations

from datetime import date
from typing import Any

from sqlalchemy.orm import Session, sessionmaker

from gyroqual.domain.stations.service import past_due
from gyroqual.persistence.models import Equipment, Station

from ._helpers import count, post, problem

TABLE = {
    "kind": "rate_table",
    "manufacturer": "Acutronic",
    "model": "AC1120S",
    "serial_number": "RT-001",
    "calibration_certificate": "CAL-2026-117",
    "calibrated_on": "2026-01-10",
    "calibration_due_on": "2027-01-10",
}


def test_station_with_equipment_and_calibration_status(client: Any) -> None:
    st = post(client, "/api/v1/stations", {"name": "Bench 1", "location": "Lab B"})
    rt = post(client, "/api/v1/equipment", {**TABLE, "station_id": st["id"]})
    # Chamber calibrated 2025-06-01, due 2026-06-01: past due on 2026-12-16.
    ch = post(
        client,
        "/api/v1/equipment",
        {
            "kind": "thermal_chamber",
            "serial_number": "TC-9",
            "station_id": st["id"],
            "calibrated_on": "2025-06-01",
            "calibration_due_on": "2026-06-01",
        },
    )
    post(client, "/api/v1/equipment", {"kind": "data_logger", "serial_number": "DL-1"})

    detail = client.get(f"/api/v1/stations/{st['id']}?on_date=2026-12-16").json()
    by_serial = {e["serial_number"]: e for e in detail["equipment"]}
    assert set(by_serial) == {"RT-001", "TC-9"}
    # 2027-01-10 - 2026-12-16 = 15 + 10 = 25 days; 2026-06-01 - 2026-12-16 = -198 days.
    assert by_serial["RT-001"]["calibration_status"] == "valid"
    assert by_serial["RT-001"]["days_to_due"] == 25
    assert by_serial["TC-9"]["calibration_status"] == "past_due"
    assert by_serial["TC-9"]["past_due"] is True and by_serial["TC-9"]["days_to_due"] == -198
    # On its due date an instrument is still in calibration; the day after it is past due.
    e = client.get(f"/api/v1/equipment/{ch['id']}?on_date=2026-06-01").json()
    assert e["past_due"] is False and e["days_to_due"] == 0
    e = client.get(f"/api/v1/equipment/{ch['id']}?on_date=2026-06-02").json()
    assert e["past_due"] is True

    page = client.get("/api/v1/equipment?past_due=true&on_date=2026-12-16").json()
    assert page["total"] == 1 and page["items"][0]["id"] == ch["id"]
    page = client.get(f"/api/v1/equipment?station_id={st['id']}&limit=1").json()
    assert page["total"] == 2 and [x["id"] for x in page["items"]] == [rt["id"]]
    page = client.get("/api/v1/equipment?kind=data_logger").json()
    assert page["items"][0]["calibration_status"] == "no_due_date"

    # A new calibration of the chamber makes it valid again.
    r = client.put(
        f"/api/v1/equipment/{ch['id']}/calibration",
        json={
            "calibration_certificate": "CAL-2026-300",
            "calibrated_on": "2026-12-01",
            "calibration_due_on": "2027-12-01",
        },
    )
    assert r.status_code == 200 and r.json()["calibration_certificate"] == "CAL-2026-300"
    e = client.get(f"/api/v1/equipment/{ch['id']}?on_date=2026-12-16").json()
    assert e["calibration_status"] == "valid"
    stations = client.get("/api/v1/stations").json()
    assert stations["total"] == 1 and stations["items"][0]["name"] == "Bench 1"


def test_is_calibration_due_is_the_ingest_check() -> None:
    due = Equipment(kind="rate_table", serial_number="A", calibration_due_on=date(2026, 6, 1))
    none = Equipment(kind="rate_table", serial_number="B", calibration_due_on=None)
    assert due.is_calibration_due(date(2026, 6, 2)) and not due.is_calibration_due(date(2026, 6, 1))
    assert not none.is_calibration_due(date(2030, 1, 1))
    assert past_due([due, none], date(2026, 7, 1)) == [due]


def test_bad_station_and_equipment_input_named_and_nothing_stored(
    client: Any, session_factory: sessionmaker[Session]
) -> None:
    r = client.post("/api/v1/stations", json={"name": ""})
    assert "body.name" in problem(r, 422)["detail"]
    st = post(client, "/api/v1/stations", {"name": "Bench 1"})
    r = client.post("/api/v1/stations", json={"name": "Bench 1"})
    assert problem(r, 409)["detail"] == "station 'Bench 1' exists already"
    assert count(session_factory, Station) == 1

    r = client.post("/api/v1/equipment", json={**TABLE, "kind": "oscilloscope"})
    assert "body.kind" in problem(r, 422)["detail"]
    r = client.post("/api/v1/equipment", json={**TABLE, "station_id": 999999})
    assert problem(r, 404)["field"] == "station_id"
    r = client.post("/api/v1/equipment", json={**TABLE, "calibration_due_on": "2025-01-01"})
    body = problem(r, 422)
    assert body["field"] == "calibration_due_on"
    assert body["detail"] == "calibration_due_on 2025-01-01 is before calibrated_on 2026-01-10"
    r = client.post("/api/v1/equipment", json={**TABLE, "calibrated_on": "10/01/2026"})
    assert "body.calibrated_on" in problem(r, 422)["detail"]
    assert count(session_factory, Equipment) == 0
    rt = post(client, "/api/v1/equipment", {**TABLE, "station_id": st["id"]})
    r = client.post("/api/v1/equipment", json=TABLE)
    assert problem(r, 409)["detail"] == "rate_table with serial number 'RT-001' exists already"
    r = client.put(
        f"/api/v1/equipment/{rt['id']}/calibration",
        json={"calibrated_on": "2026-12-01", "calibration_due_on": "2026-11-01"},
    )
    assert problem(r, 422)["field"] == "calibration_due_on"
    # The failed re-calibration left the stored one as it was.
    assert client.get(f"/api/v1/equipment/{rt['id']}").json()["calibrated_on"] == "2026-01-10"
    assert count(session_factory, Equipment) == 1
    assert problem(client.get("/api/v1/equipment/999999"), 404)["field"] == "equipment_id"
    assert problem(client.get("/api/v1/stations/999999"), 404)["field"] == "station_id"
