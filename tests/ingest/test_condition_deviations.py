"""Recorded conditions against the plan (ISO/IEC 17025 7.8.2.1): a run whose recorded
conditions lie outside its plan measurement's tolerances is accepted, analysed and flagged,
with both values, on the run (``POST /api/v1/runs``, ``GET /api/v1/runs/{id}``).

The plan measurement of the bench (``conftest.make_bench``) states a static record of
``data_length_s`` 3600 s at ``latitude_deg`` 48.1; the default tolerances are those of
``gyroqual.domain.plans.deviations.TOLERANCES`` (data length: at least the planned value,
short by at most 1 %, i.e. 3564 s; latitude: +/- 0.01 deg).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError
from sqlalchemy.orm import Session

from gyroqual.domain.plans.deviations import condition_deviations
from gyroqual.domain.runs.service import ingest_run
from gyroqual.settings import Settings

STATIC_CSV = b"t,out,temp\n0.0,0.1,25.0\n0.001,-0.25,25.125\n0.002,0.3333333333333333,25.25\n"


def _meta(bench: Any, conditions: dict[str, Any]) -> dict[str, Any]:
    return {
        "dut": bench.dut.serial_number,
        "kind": "static",
        "campaign": bench.campaign.code,
        "conditions": conditions,
    }


def _deviations(run: dict[str, Any]) -> list[dict[str, Any]]:
    return [f for f in run["flags"] if f["code"] == "condition_deviation"]


def test_run_as_planned_has_no_deviation(bench: Any, upload: Any) -> None:
    # 3570 s is 30 s short of 3600 s: inside the 1 % (36 s); 48.105 deg is 0.005 deg off
    run = upload(STATIC_CSV, _meta(bench, {"data_length_s": 3570.0, "latitude_deg": 48.105}))
    assert run.status_code == 201, run.text
    assert _deviations(run.json()) == []


def test_deviating_run_is_flagged_with_both_values(bench: Any, upload: Any, client: Any) -> None:
    # 1800 s is half the planned 3600 s; 48.5 deg is 0.4 deg off the planned 48.1 deg
    resp = upload(STATIC_CSV, _meta(bench, {"data_length_s": 1800.0, "latitude_deg": 48.5}))
    assert resp.status_code == 201, resp.text  # accepted: a deviation is flagged, not refused
    flags = {f["condition"]: f for f in _deviations(resp.json())}
    assert set(flags) == {"data_length_s", "latitude_deg"}
    length = flags["data_length_s"]
    assert (length["planned"], length["recorded"], length["unit"]) == (3600.0, 1800.0, "s")
    assert "at least the planned value" in length["tolerance"]
    assert "planned 3600 s, recorded 1800 s" in length["message"]
    lat = flags["latitude_deg"]
    assert (lat["planned"], lat["recorded"], lat["unit"]) == (48.1, 48.5, "deg")
    assert "0.01 deg" in lat["tolerance"]
    # the run's own record says the same (GET), and its conditions are what it recorded
    detail = client.get(f"/api/v1/runs/{resp.json()['id']}").json()
    assert {f["condition"] for f in _deviations(detail)} == {"data_length_s", "latitude_deg"}
    assert detail["conditions"]["data_length_s"] == 1800.0


def test_run_without_own_conditions_takes_the_plans_and_has_no_deviation(
    bench: Any, upload: Any
) -> None:
    meta = {"dut": bench.dut.serial_number, "kind": "static", "campaign": bench.campaign.code}
    run = upload(STATIC_CSV, meta).json()
    assert run["conditions"] == {"data_length_s": 3600.0, "latitude_deg": 48.1}
    assert _deviations(run) == []


@pytest.mark.parametrize(
    ("planned", "recorded", "deviates"),
    [
        # a longer warm-up or record never deviates; a shorter one beyond 1 % does
        ({"warmup_time_s": 1800.0}, {"warmup_time_s": 3600.0}, []),
        ({"warmup_time_s": 1800.0}, {"warmup_time_s": 1700.0}, ["warmup_time_s"]),
        # rate levels: as many as planned, each within 0.01 deg/s + 0.1 %
        ({"rates_dps": [-100.0, 0.0, 100.0]}, {"rates_dps": [-100.05, 0.0, 100.05]}, []),
        ({"rates_dps": [-100.0, 0.0, 100.0]}, {"rates_dps": [-100.0, 0.0, 99.0]}, ["rates_dps"]),
        ({"rates_dps": [-100.0, 0.0, 100.0]}, {"rates_dps": [-100.0, 100.0]}, ["rates_dps"]),
        # a multi-level measurement (Table 5 T1..T(m+1)): the run's level must be a planned one
        ({"temperatures_degc": [-40.0, 25.0, 85.0]}, {"ambient_temp_degc": 84.5}, []),
        (
            {"temperatures_degc": [-40.0, 25.0, 85.0]},
            {"ambient_temp_degc": 70.0},
            ["ambient_temp_degc"],
        ),
        ({"voltages_v": [4.5, 5.0, 5.5]}, {"nominal_supply_v": 5.04}, []),
        ({"voltages_v": [4.5, 5.0, 5.5]}, {"nominal_supply_v": 5.2}, ["nominal_supply_v"]),
        # supply and orientation
        ({"nominal_supply_v": 5.0}, {"nominal_supply_v": 4.9}, ["nominal_supply_v"]),
        ({"input_axis": "up"}, {"input_axis": "down"}, ["input_axis"]),
        # a slower temperature ramp is fine, a faster one beyond 10 % is not
        ({"temp_ramp_degc_per_min": 1.0}, {"temp_ramp_degc_per_min": 0.5}, []),
        (
            {"temp_ramp_degc_per_min": 1.0},
            {"temp_ramp_degc_per_min": 2.0},
            ["temp_ramp_degc_per_min"],
        ),
        # a condition the run does not record is not compared
        ({"hold_time_s": 1800.0}, {}, []),
    ],
)
def test_tolerances(planned: dict[str, Any], recorded: dict[str, Any], deviates: list[str]) -> None:
    found = condition_deviations(planned=planned, recorded=recorded)
    assert [d.condition for d in found] == deviates


def test_laboratory_tolerances_replace_the_defaults(
    bench: Any, session: Session, settings: Settings, tmp_path: Path
) -> None:
    """GYROQUAL_CONDITION_TOLERANCES: ``data_length_s`` 2000 s lets a 1800 s record of the
    planned 3600 s pass (short by 1800 s <= 2000 s); the latitude keeps its default 0.01 deg."""
    lab = settings.model_copy(update={"condition_tolerances": {"data_length_s": 2000.0}})
    path = tmp_path / "run.csv"
    path.write_bytes(STATIC_CSV)
    run, _ = ingest_run(
        session=session,
        settings=lab,
        upload_path=path,
        filename=path.name,
        meta=_meta(bench, {"data_length_s": 1800.0, "latitude_deg": 48.5}),
    )
    flags = [f for f in run.equipment_flags if f["code"] == "condition_deviation"]
    assert [f["condition"] for f in flags] == ["latitude_deg"]


def test_laboratory_tolerances_are_checked() -> None:
    with pytest.raises(ValidationError, match="'warmup_s' is not a compared condition"):
        Settings(condition_tolerances={"warmup_s": 10.0})
    with pytest.raises(ValidationError, match="must be a number >= 0"):
        Settings(condition_tolerances={"warmup_time_s": -1.0})
    assert Settings(condition_tolerances={"warmup_time_s": 60.0}).condition_tolerances == {
        "warmup_time_s": 60.0
    }
