"""Fixtures of the upload tests: platform rows made through the ORM models directly.

Helpers are fixtures (``bench``, ``upload``, ``counts``, ``stored_files``) because the
importlib import mode does not let test modules import each other.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from datetime import date
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import (
    Campaign,
    Dut,
    Equipment,
    GyroModel,
    Lot,
    PlanMeasurement,
    Run,
    RunChannel,
    Station,
    TestPlan,
)
from gyroqual.settings import Settings


@dataclass
class Bench:
    model: GyroModel
    lot: Lot
    dut: Dut
    station: Station
    table: Equipment
    old_logger: Equipment
    plan: TestPlan
    campaign: Campaign
    static_pm: PlanMeasurement


def make_bench(session: Session) -> Bench:
    model = GyroModel(
        part_number="GQ-100", manufacturer="Acme", iec_category=3, output_kind="dps", notes=""
    )
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code="L-001", size=12)
    station = Station(name="bench-4", location="lab", notes="")
    session.add_all([lot, station])
    session.flush()
    dut = Dut(model_id=model.id, lot_id=lot.id, serial_number="SN-0001", input_axis="z")
    table = Equipment(
        station_id=station.id,
        kind="rate_table",
        serial_number="RT-7",
        calibration_due_on=date(2999, 1, 1),
    )
    old_logger = Equipment(
        station_id=station.id,
        kind="data_logger",
        serial_number="DL-2",
        calibration_due_on=date(2020, 1, 31),
    )
    plan = TestPlan(name="qual", model_id=model.id, version=1, notes="")
    session.add_all([dut, table, old_logger, plan])
    session.flush()
    pm = PlanMeasurement(
        plan_id=plan.id,
        ordinal=1,
        kind="static",
        label="bias and noise",
        conditions={"data_length_s": 3600.0, "latitude_deg": 48.1},
        repeats=1,
    )
    campaign = Campaign(code="C-2026-01", plan_id=plan.id, lot_id=lot.id, status="active")
    session.add_all([pm, campaign])
    session.flush()
    session.commit()
    return Bench(model, lot, dut, station, table, old_logger, plan, campaign, pm)


@pytest.fixture
def bench(session: Session) -> Bench:
    return make_bench(session)


@pytest.fixture
def upload(client: Any) -> Any:
    """``upload(content, meta, filename="run.csv")`` -> the HTTP response."""
    return lambda content, meta, filename="run.csv": post_run(client, content, meta, filename)


@pytest.fixture
def counts(session: Session) -> Any:
    """``counts()`` -> (runs, channel blocks) stored."""
    return lambda: count_rows(session)


@pytest.fixture
def stored_files(settings: Settings) -> Any:
    """``stored_files()`` -> every file under the data dir (raw store and temp files)."""
    return lambda: files_under(settings)


def post_run(
    client: Any,
    content: bytes,
    meta: dict[str, Any] | str,
    filename: str = "run.csv",
) -> Any:
    meta_text = meta if isinstance(meta, str) else json.dumps(meta)
    return client.post(
        "/api/v1/runs",
        files={"file": (filename, content, "application/octet-stream")},
        data={"meta": meta_text},
    )


def count_rows(session: Session) -> tuple[int, int]:
    """(runs, channel blocks) stored."""
    session.expire_all()
    return (
        int(session.scalar(select(func.count(Run.id))) or 0),
        int(session.scalar(select(func.count(RunChannel.id))) or 0),
    )


def files_under(settings: Settings) -> list[Path]:
    """Every file under the data dir (raw store and incoming temp files)."""
    root = Path(settings.data_dir)
    return sorted(p for p in root.rglob("*") if p.is_file()) if root.exists() else []
