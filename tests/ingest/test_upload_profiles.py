"""Import profiles: CRUD under /api/v1/stations/{id}/profiles, and an upload that uses one."""

from __future__ import annotations

from typing import Any

# A logger export: semicolon separated, decimal comma, own column names, temperature in
# tenths of a degree, plus a column we do not want.
LOGGER_EXPORT = "Zeit_s;Omega;T_dC;Kanal\n0,0;0,5;251;A\n0,5;-1,25;252;A\n1,0;2,0;253;A\n"

PROFILE = {
    "name": "lablogger-v2",
    "delimiter": ";",
    "decimal": ",",
    "renames": {"Zeit_s": "t", "Omega": "out", "T_dC": "temp"},
    "scale": {"temp": 0.1},
    "ignore": ["Kanal"],
}


def test_profile_crud(bench: Any, client: Any) -> None:
    base = f"/api/v1/stations/{bench.station.id}/profiles"
    created = client.post(base, json=PROFILE)
    assert created.status_code == 201, created.text
    assert created.json()["renames"] == PROFILE["renames"]
    assert client.post(base, json=PROFILE).status_code == 409
    assert [p["name"] for p in client.get(base).json()] == ["lablogger-v2"]
    replaced = client.put(f"{base}/lablogger-v2", json={"delimiter": ",", "decimal": "."})
    assert replaced.status_code == 200 and replaced.json()["renames"] == {}
    # deleting is a soft delete that needs a reason; the name is free again afterwards
    no_reason = client.delete(f"{base}/lablogger-v2")
    assert no_reason.status_code == 422 and no_reason.json()["field"] == "reason"
    gone = client.request("DELETE", f"{base}/lablogger-v2", json={"reason": "logger replaced"})
    assert gone.status_code == 204
    assert client.get(f"{base}/lablogger-v2").status_code == 404
    assert client.get(base).json() == []
    again = client.post(base, json={"name": "lablogger-v2", "delimiter": ","})
    assert again.status_code == 201, again.text
    assert client.get("/api/v1/stations/999999/profiles").status_code == 404


def test_invalid_profile_is_422_naming_the_entry(bench: Any, client: Any) -> None:
    base = f"/api/v1/stations/{bench.station.id}/profiles"
    resp = client.post(base, json={"name": "bad", "renames": {"Zeit": "time"}})
    assert resp.status_code == 422
    assert "'time' is not a canonical column" in resp.json()["detail"]
    resp = client.post(base, json={"name": "bad", "delimiter": ",", "decimal": ","})
    assert resp.status_code == 422
    assert client.get(base).json() == []


def test_upload_with_station_profile(bench: Any, client: Any, upload: Any) -> None:
    base = f"/api/v1/stations/{bench.station.id}/profiles"
    assert client.post(base, json=PROFILE).status_code == 201
    meta = {
        "dut": bench.dut.serial_number,
        "kind": "static",
        "station": bench.station.name,
        "profile": "lablogger-v2",
    }
    resp = upload(LOGGER_EXPORT.encode(), meta, filename="export.csv")
    assert resp.status_code == 201, resp.text
    run = resp.json()
    assert run["station_id"] == bench.station.id
    data = client.get(f"/api/v1/runs/{run['id']}/data", params={"channels": "out,temp"}).json()
    assert data["series"]["out"]["x"] == [0.0, 0.5, 1.0]
    assert data["series"]["out"]["y"] == [0.5, -1.25, 2.0]
    # 251 tenths * 0.1 etc., computed in float64 as the parser does
    assert data["series"]["temp"]["y"] == [251 * 0.1, 252 * 0.1, 253 * 0.1]
    # the original export is kept verbatim
    assert client.get(f"/api/v1/runs/{run['id']}/file").content == LOGGER_EXPORT.encode()


def test_unknown_profile_is_422(bench: Any, upload: Any, counts: Any) -> None:
    meta = {"dut": bench.dut.serial_number, "kind": "static", "profile": "nope"}
    resp = upload(LOGGER_EXPORT.encode(), meta)
    assert resp.status_code == 422
    assert resp.json()["field"] == "meta.profile"
    assert counts() == (0, 0)


def test_without_profile_the_export_is_rejected_by_column(bench: Any, upload: Any) -> None:
    resp = upload(LOGGER_EXPORT.encode(), {"dut": bench.dut.serial_number, "kind": "static"})
    assert resp.status_code == 422
    body = resp.json()
    assert body["column"] == "Zeit_s" and body["row"] == 1
    assert "unknown column 'Zeit_s'" in body["detail"]
