"""A limit change re-judges open lots, never closed ones, through the
API on both backends.

Hand example: the default virtual gyro's rate sweep has an initial scale factor variation
(4.4.3) of +1.72 % (simulator truth, tests/engine/test_matrix.py). Against max 2.5 % it
passes; the vendor tightens the limit to +/-1.5 % (version 2) and it fails, since
1.72 > 1.5. A DUT of a lot whose campaign is closed, one of a lot whose disposition a
reviewer signed, and a DUT of the open lot whose own DUT disposition is signed keep their
version-1 pass.
"""

from __future__ import annotations

from datetime import date
from pathlib import Path
from typing import Any

from sqlalchemy.orm import Session
from tests.api._helpers import sign_disposition

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.analysis.dut import process_run
from gyroqual.domain.analysis.rejudging import frozen_lot_ids, frozen_scope
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import (
    Campaign,
    DatasheetLimit,
    Dut,
    GyroModel,
    Lot,
    PlanMeasurement,
    TestPlan,
)
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate

API = "/api/v1"


def _analysed_sweep(
    session: Session, settings: Settings, tmp: Path, serial: str, campaign: str
) -> None:
    sim = simulate("rate_sweep", seed=1, dut=serial)
    path = tmp / f"{serial}.csv"
    write_run_csv(sim, path)
    run, _ = ingest_run(
        session=session,
        settings=settings,
        upload_path=path,
        filename=path.name,
        meta=dict(sim.meta, campaign=campaign),
    )
    process_run(session=session, run_id=run.id)


def _item(verdicts: dict[str, Any], item: str) -> list[dict[str, Any]]:
    return [v for v in verdicts["verdicts"] if v["item"] == item]


def test_limit_change_rejudges_open_lots_only(
    session: Session, settings: Settings, client: Any, client_as: Any, tmp_path: Path
) -> None:
    model = GyroModel(part_number="SIM-RJ", manufacturer="Virtual", iec_category=2, output_kind="V")
    session.add(model)
    session.flush()
    open_lot = Lot(model_id=model.id, lot_code="L-OPEN", size=1)
    closed_lot = Lot(model_id=model.id, lot_code="L-CLOSED", size=1)
    signed_lot = Lot(model_id=model.id, lot_code="L-SIGNED", size=1)
    plan = TestPlan(name="qual", model_id=model.id, version=1)
    session.add_all([open_lot, closed_lot, signed_lot, plan])
    session.flush()
    session.add(
        PlanMeasurement(plan_id=plan.id, ordinal=1, kind="rate_sweep", label="sf", conditions={})
    )
    a = Dut(model_id=model.id, lot_id=open_lot.id, serial_number="RJ-OPEN")
    b = Dut(model_id=model.id, lot_id=closed_lot.id, serial_number="RJ-CLOSED")
    c = Dut(model_id=model.id, lot_id=signed_lot.id, serial_number="RJ-SIGNED")
    e = Dut(model_id=model.id, lot_id=open_lot.id, serial_number="RJ-DUT-SIGNED")
    closing = Campaign(code="C-CLOSED", plan_id=plan.id, lot_id=closed_lot.id, status="complete")
    session.add_all(
        [
            a,
            b,
            c,
            e,
            Campaign(code="C-OPEN", plan_id=plan.id, lot_id=open_lot.id, status="active"),
            Campaign(code="C-SIGNED", plan_id=plan.id, lot_id=signed_lot.id, status="active"),
            closing,
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.3",
                min=-2.5,
                max=2.5,
                unit="%",
                effective_from=date(2025, 1, 1),
            ),
        ]
    )
    session.flush()
    _analysed_sweep(session, settings, tmp_path, "RJ-OPEN", "C-OPEN")
    _analysed_sweep(session, settings, tmp_path, "RJ-CLOSED", "C-CLOSED")
    _analysed_sweep(session, settings, tmp_path, "RJ-SIGNED", "C-SIGNED")
    _analysed_sweep(session, settings, tmp_path, "RJ-DUT-SIGNED", "C-OPEN")
    closing.status = "closed"
    session.commit()
    assert frozen_lot_ids(session, model_id=model.id) == {closed_lot.id}
    # a reviewer signs the third lot's disposition: its verdicts are frozen too
    sign_disposition(
        client_as("reviewer"), signed_lot.id, decision="accept", reason="all items within limits"
    )
    assert frozen_lot_ids(session, model_id=model.id) == {closed_lot.id, signed_lot.id}
    # and one DUT of the open lot: only that DUT is frozen, not its lot
    sign_disposition(
        client_as("reviewer"),
        open_lot.id,
        decision="accept",
        reason="reviewed on its own for a customer",
        dut_id=e.id,
    )
    assert frozen_scope(session, model_id=model.id) == ({closed_lot.id, signed_lot.id}, {e.id})

    for dut in (a, b, c, e):
        (v,) = _item(client.get(f"{API}/duts/{dut.id}/verdicts").json(), "4.4.3")
        assert (v["verdict"], v["limit_version"]) == ("pass", 1), v
        assert abs(v["value"] - 1.72) < 0.3  # the simulator's truth, inside 2.5 %

    r = client.put(
        f"{API}/models/{model.id}/limits/4.4.3",
        json={
            "min": -1.5,
            "max": 1.5,
            "unit": "%",
            "effective_from": "2026-12-01",
            "reason": "datasheet rev. B tightens the scale-factor non-linearity",
        },
    )
    assert r.status_code == 201, r.text
    assert r.json()["version"] == 2

    # the open lot's DUT: now judged against version 2 and failing (1.72 % > 1.5 %)
    body = client.get(f"{API}/duts/{a.id}/verdicts").json()
    (v,) = _item(body, "4.4.3")
    assert (v["verdict"], v["limit_version"], v["superseded_at"]) == ("fail", 2, None)
    assert body["dut"]["verdict"] == "fail"
    # the old verdict stays visible, superseded
    hist = _item(client.get(f"{API}/duts/{a.id}/verdicts?all_versions=true").json(), "4.4.3")
    assert [(h["verdict"], h["limit_version"]) for h in hist] == [("pass", 1), ("fail", 2)]
    assert hist[0]["superseded_at"] is not None and hist[1]["superseded_at"] is None

    # the closed and the signed lot's DUTs and the signed DUT keep their stored version-1 pass
    for dut in (b, c, e):
        hist_b = _item(
            client.get(f"{API}/duts/{dut.id}/verdicts?all_versions=true").json(), "4.4.3"
        )
        assert [(h["verdict"], h["limit_version"], h["superseded_at"]) for h in hist_b] == [
            ("pass", 1, None)
        ]
    # and the signature still covers what it signed
    (d,) = client.get(f"{API}/lots/{signed_lot.id}/dispositions").json()
    assert d["state"] == "signed"
