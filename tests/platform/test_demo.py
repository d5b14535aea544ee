"""``gyroqual seed-demo``: the demo data on both backends, idempotent, visible through the API."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session

from gyroqual.cli import main
from gyroqual.cli.demo import INSTRUMENTS, MODELS, seed_demo
from gyroqual.domain.catalogue import get_item


def test_seed_demo_creates_the_demo_and_is_idempotent(session: Session, client: Any) -> None:
    first = seed_demo(session=session)
    session.commit()
    # 5 instruments + station, and per model: model, lot, plan, campaign.
    assert first.created == len(INSTRUMENTS) + 1 + 4 * len(MODELS)
    assert [m.model.iec_category for m in first.models] == [1, 2, 3]
    assert [len(m.duts) for m in first.models] == [3, 3, 12]
    # Exactly one instrument (the thermal chamber) is past its calibration due date.
    past = [e.kind for e in first.equipment if e.is_calibration_due(datetime.now(UTC).date())]
    assert past == ["thermal_chamber"]

    again = seed_demo(session=session)
    session.commit()
    assert again.created == 0
    assert [m.model.id for m in again.models] == [m.model.id for m in first.models]

    lots = client.get("/api/v1/lots?lot_code=STIM300").json()
    assert lots["total"] == 1
    lot = lots["items"][0]
    assert (lot["dut_count"], lot["iec_category"], lot["state"]) == (12, 3, "active")
    for seeded in first.models:
        plan = client.get(f"/api/v1/plans/{seeded.plan_id}").json()
        assert plan["missing_items"] == [], seeded.model.part_number
        limits = client.get(f"/api/v1/models/{seeded.model.id}/limits").json()["limits"]
        spec = next(s for s in MODELS if s.part_number == seeded.model.part_number)
        assert len(limits) == len(spec.limits)
        for lim in limits:
            assert get_item(lim["item_code"]) is not None and lim["note"], lim
    # The STIM300 bias instability is the raw Allan minimum (Safran/Sensonor), 0.3 deg/h.
    stim = first.models[2].model.id
    bi = [
        x
        for x in client.get(f"/api/v1/models/{stim}/limits").json()["limits"]
        if x["item_code"] == "4.4.21"
    ]
    assert [(x["definition"], x["typ"], x["unit"]) for x in bi] == [("allan_min_raw", 0.3, "deg/h")]


def test_seed_demo_command_twice(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    url = f"sqlite:///{tmp_path / 'demo.db'}"
    outputs = []
    for _ in range(2):
        assert main(["seed-demo", "--database-url", url]) == 0
        outputs.append(capsys.readouterr().out)
    assert "created  lot 3: STIM300-L2612 of STIM300, 12 DUTs (N2612-01 .. N2612-12)" in outputs[0]
    assert "(PAST DUE)" in outputs[0]
    assert outputs[1].splitlines()[-1].startswith("seed-demo: 0 created, 18 existed")
