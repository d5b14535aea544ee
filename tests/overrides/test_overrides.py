"""Verdict overrides with a reason, through the API on real analysed runs.

The failing DUT, by hand: a category 1 part (mandatory measurable items 4.4.2, 4.4.10 and
4.4.23, IEC 62047-20 Table 4 mark M) with the default virtual gyro's rate sweep, static
record and frequency response analysed. Its initial scale factor variation (4.4.3) is
+1.72 % (simulator truth, tests/engine/test_limit_rejudge.py); against the datasheet's
+/-1.5 % it fails (1.72 > 1.5), and every other item passes (4.4.2 typ 0.0066 V/(deg/s) and
4.4.10 typ 2.5 V are typ-only, informational; 4.4.23 109 Hz >= 10 Hz). So the DUT fails on
4.4.3 alone, as the demo's N2612-04 fails on one item; a reviewer's override of 4.4.3 to
pass makes it pass, and withdrawing the override makes it fail again.
"""

from __future__ import annotations

import csv
import io
import zipfile
from datetime import date
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session
from tests.api._helpers import count, problem, sign_disposition

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.analysis.dut import process_run
from gyroqual.domain.reports.bundle import build_bundle, verify_bundle
from gyroqual.domain.reports.pdf import render_pdf
from gyroqual.domain.reports.service import lot_report, report_document
from gyroqual.domain.runs.service import ingest_run, raw_store
from gyroqual.persistence.models import (
    Campaign,
    DatasheetLimit,
    Dut,
    GyroModel,
    Lot,
    PlanMeasurement,
    TestPlan,
    VerdictOverride,
)
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate

API = "/api/v1"
PASSWORD = "correct horse battery staple"  # tests/conftest.py TEST_PASSWORD
NCR = "NCR-2611-07: rate table fixture loose during the sweep; re-seated, retest planned"

pytestmark = pytest.mark.parametrize("db_backend", ["postgres"], indirect=True, scope="session")


@pytest.fixture
def failing(session: Session, settings: Settings, tmp_path: Path) -> dict[str, Any]:
    """A lot of one DUT whose only failing item is 4.4.3 (see module doc), analysed."""
    model = GyroModel(part_number="OVR-1", manufacturer="Virtual", iec_category=1, output_kind="V")
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code="L-OVR", size=1)
    plan = TestPlan(name="qual", model_id=model.id, version=1)
    session.add_all([lot, plan])
    session.flush()
    kinds = ("rate_sweep", "static", "frequency_response")
    session.add_all(
        PlanMeasurement(plan_id=plan.id, ordinal=i, kind=k, label=k, conditions={})
        for i, k in enumerate(kinds, start=1)
    )
    dut = Dut(model_id=model.id, lot_id=lot.id, serial_number="OVR-01")
    campaign = Campaign(code="C-OVR", plan_id=plan.id, lot_id=lot.id, status="active")
    limits = {
        "4.4.2": (None, 0.0066, None, "V/(deg/s)"),
        "4.4.3": (-1.5, None, 1.5, "%"),
        "4.4.10": (None, 2.5, None, "V"),
        "4.4.23": (10.0, None, None, "Hz"),
    }
    session.add_all(
        [dut, campaign]
        + [
            DatasheetLimit(
                model_id=model.id,
                item_code=code,
                min=lo,
                typ=typ,
                max=hi,
                unit=unit,
                effective_from=date(2025, 1, 1),
            )
            for code, (lo, typ, hi, unit) in limits.items()
        ]
    )
    session.flush()
    extra = {"static": {"warmup_s": 60.0, "data_length_s": 600.0}}
    for seed, kind in enumerate(kinds, start=1):
        sim = simulate(kind, seed=seed, dut=dut.serial_number, **extra.get(kind, {}))
        path = tmp_path / f"{kind}.csv"
        write_run_csv(sim, path)
        run, _ = ingest_run(
            session=session,
            settings=settings,
            upload_path=path,
            filename=path.name,
            meta=dict(sim.meta, campaign=campaign.code),
        )
        process_run(session=session, run_id=run.id)
    session.commit()
    return {"model_id": model.id, "lot_id": lot.id, "dut_id": dut.id, "campaign_id": campaign.id}


def _verdicts(client: Any, dut_id: int) -> dict[str, Any]:
    r = client.get(f"{API}/duts/{dut_id}/verdicts")
    assert r.status_code == 200, r.text
    return r.json()  # type: ignore[no-any-return]


def _item(body: dict[str, Any], item: str) -> dict[str, Any]:
    (v,) = [i for i in body["dut"]["items"] if i["item"] == item]
    return v


def _override(client: Any, dut_id: int, item: str = "4.4.3", **body: Any) -> Any:
    payload = {"verdict": "pass", "reason": NCR, "password": PASSWORD, **body}
    return client.post(f"{API}/duts/{dut_id}/verdicts/{item}/override", json=payload)


def _lot_item(client: Any, lot_id: int, item: str) -> dict[str, Any]:
    (dut,) = client.get(f"{API}/lots/{lot_id}/verdicts").json()["items"]
    (v,) = [i for i in dut["items"] if i["item"] == item]
    return {"dut": dut, "item": v}


def test_override_flips_the_failing_dut_and_withdraw_flips_it_back(
    client_as: Any, failing: dict[str, Any]
) -> None:
    reviewer, auditor = client_as("reviewer"), client_as("auditor")
    dut_id, lot_id = failing["dut_id"], failing["lot_id"]
    before = _verdicts(reviewer, dut_id)
    assert before["dut"]["verdict"] == "fail"
    assert [i["item"] for i in before["dut"]["items"] if i["verdict"] == "fail"] == ["4.4.3"]
    computed = _item(before, "4.4.3")
    assert abs(computed["value"] - 1.72) < 0.1 and computed["computed_verdict"] is None
    (row,) = [v for v in before["verdicts"] if v["item"] == "4.4.3"]

    r = _override(reviewer, dut_id)
    assert r.status_code == 201, r.text
    o = r.json()
    assert (o["original_verdict"], o["verdict"], o["state"]) == ("fail", "pass", "active")
    assert (o["verdict_id"], o["reason"], o["created_by_name"]) == (row["id"], NCR, "test-reviewer")

    # the DUT verdict takes the effective verdict, the computed one stays beside it
    after = _verdicts(auditor, dut_id)
    assert after["dut"]["verdict"] == "pass" and after["dut"]["reasons"] == []
    item = _item(after, "4.4.3")
    assert (item["verdict"], item["computed_verdict"], item["override_id"]) == (
        "pass",
        "fail",
        o["id"],
    )
    assert f"fail -> pass, overridden by test-reviewer: {NCR}" in item["reason"]
    # the stored verdict row is not edited
    (row_after,) = [v for v in after["verdicts"] if v["item"] == "4.4.3"]
    assert row_after == row
    assert [x["id"] for x in after["overrides"]] == [o["id"]]

    # lot review, lot counts and yields: 1 DUT, now passing; first pass stays computed
    lot = _lot_item(auditor, lot_id, "4.4.3")
    assert lot["dut"]["verdict"] == "pass"
    assert (lot["item"]["verdict"], lot["item"]["computed_verdict"]) == ("pass", "fail")
    assert lot["item"]["override"]["created_by_name"] == "test-reviewer"
    assert lot["item"]["override"]["reason"] == NCR
    summary = auditor.get(f"{API}/lots/{lot_id}/summary").json()
    assert (summary["n_pass"], summary["n_fail"]) == (1, 0)
    assert (summary["final_yield"], summary["first_pass_yield"]) == (1.0, 0.0)
    listed = auditor.get(f"{API}/lots/{lot_id}").json()
    assert listed["counts"]["pass"] == 1 and listed["counts"]["fail"] == 0
    assert listed["yield_pct"] == {"first_pass": 0.0, "final": 100.0}

    # the campaign matrix cell of the rate sweep (4.4.2, 4.4.3) shows the override
    cells = auditor.get(f"{API}/campaigns/{failing['campaign_id']}/matrix").json()["cells"]
    (sweep,) = [c for c in cells if "4.4.3" in c["items"]]
    assert (sweep["state"], sweep["overridden"]) == ("pass", ["4.4.3"])

    # the audit trail has the create with the reason
    trail = auditor.get(
        f"{API}/audit", params={"record_type": "verdict_overrides", "record_id": str(o["id"])}
    ).json()["items"]
    assert [(e["action"], e["reason"], e["actor_name"]) for e in trail] == [
        ("create", NCR, "test-reviewer")
    ]
    assert trail[0]["after"]["original_verdict"] == "fail"

    # withdraw: the computed fail is back
    why = "NCR-2611-07 closed: the fixture was fine, the part fails"
    w = reviewer.post(f"{API}/verdict-overrides/{o['id']}/withdraw", json={"reason": why})
    assert w.status_code == 200, w.text
    assert (w.json()["state"], w.json()["withdraw_reason"]) == ("withdrawn", why)
    assert w.json()["withdrawn_by_name"] == "test-reviewer"
    back = _verdicts(auditor, dut_id)
    assert back["dut"]["verdict"] == "fail"
    assert _item(back, "4.4.3")["computed_verdict"] is None
    summary = auditor.get(f"{API}/lots/{lot_id}/summary").json()
    assert (summary["n_pass"], summary["n_fail"], summary["final_yield"]) == (0, 1, 0.0)
    trail = auditor.get(
        f"{API}/audit", params={"record_type": "verdict_overrides", "record_id": str(o["id"])}
    ).json()["items"]
    assert [(e["action"], e["reason"]) for e in trail] == [("update", why), ("create", NCR)]
    assert trail[0]["after"]["withdraw_reason"] == why
    # withdrawn twice: 409
    again = reviewer.post(f"{API}/verdict-overrides/{o['id']}/withdraw", json={"reason": why})
    assert problem(again, 409)["field"] == "override_id"
    listed_o = auditor.get(f"{API}/duts/{dut_id}/verdict-overrides").json()
    assert [(x["id"], x["state"]) for x in listed_o] == [(o["id"], "withdrawn")]


def test_bad_overrides_are_refused_and_store_nothing(
    client_as: Any, failing: dict[str, Any], session_factory: Any
) -> None:
    reviewer = client_as("reviewer")
    dut_id = failing["dut_id"]
    # reason missing, blank, too short
    body = problem(
        reviewer.post(
            f"{API}/duts/{dut_id}/verdicts/4.4.3/override",
            json={"verdict": "pass", "password": PASSWORD},
        ),
        422,
    )
    assert body["field"] == "reason"
    for reason in ("   ", "fixture"):
        assert problem(_override(reviewer, dut_id, reason=reason), 422)["field"] == "reason"
    # wrong password: the signature check of a disposition
    body = problem(_override(reviewer, dut_id, password="not it"), 403)
    assert body["field"] == "password"
    # the computed verdict again
    body = problem(_override(reviewer, dut_id, verdict="fail"), 422)
    assert body["field"] == "verdict" and "computed fail already" in body["detail"]
    # an unknown verdict
    body = problem(_override(reviewer, dut_id, verdict="not_measured"), 422)
    assert body["field"] == "body.verdict"  # refused by the request schema
    # no such DUT, no current verdict of the item (4.4.21 has no limit: never judged)
    assert problem(_override(reviewer, 999_999), 404)["field"] == "dut_id"
    body = problem(_override(reviewer, dut_id, item="4.4.21"), 404)
    assert body["field"] == "item" and "4.4.21" in body["detail"]
    assert count(session_factory, VerdictOverride) == 0
    # the first one is stored; a second active one of the item conflicts
    first = _override(reviewer, dut_id)
    assert first.status_code == 201, first.text
    body = problem(_override(reviewer, dut_id, verdict="marginal"), 409)
    assert body["field"] == "item" and "withdraw it first" in body["detail"]
    assert count(session_factory, VerdictOverride) == 1
    # withdraw: a reason is needed; no such override
    url = f"{API}/verdict-overrides/{first.json()['id']}/withdraw"
    assert problem(reviewer.post(url, json={"reason": ""}), 422)["field"] == "reason"
    missing = reviewer.post(f"{API}/verdict-overrides/999999/withdraw", json={"reason": NCR})
    assert problem(missing, 404)["field"] == "override_id"


def test_only_reviewers_and_admins_override(client_as: Any, failing: dict[str, Any]) -> None:
    dut_id = failing["dut_id"]
    for role in ("engineer", "operator", "auditor"):
        body = problem(_override(client_as(role), dut_id), 403)
        assert f"the {role} role may not POST" in body["detail"]
    assert problem(_override(client_as(None), dut_id), 401)
    admin = _override(client_as("admin"), dut_id)
    assert admin.status_code == 201, admin.text
    o = admin.json()
    url = f"{API}/verdict-overrides/{o['id']}/withdraw"
    assert problem(client_as("operator").post(url, json={"reason": NCR}), 403)
    # every signed-in role reads them
    for role in ("engineer", "operator", "auditor", "reviewer"):
        r = client_as(role).get(f"{API}/duts/{dut_id}/verdict-overrides")
        assert r.status_code == 200 and [x["id"] for x in r.json()] == [o["id"]]


def test_override_lapses_when_the_item_is_re_judged(
    client: Any, client_as: Any, failing: dict[str, Any]
) -> None:
    reviewer = client_as("reviewer")
    dut_id, lot_id = failing["dut_id"], failing["lot_id"]
    o = _override(reviewer, dut_id).json()
    assert _verdicts(reviewer, dut_id)["dut"]["verdict"] == "pass"
    # the vendor's datasheet rev. B: +/-1.6 %; 1.72 % still fails, on limit version 2
    r = client.put(
        f"{API}/models/{failing['model_id']}/limits/4.4.3",
        json={
            "min": -1.6,
            "max": 1.6,
            "unit": "%",
            "effective_from": "2026-12-01",
            "reason": "datasheet rev. B widens the scale-factor variation",
        },
    )
    assert r.status_code == 201, r.text
    body = _verdicts(reviewer, dut_id)
    item = _item(body, "4.4.3")
    # the new verdict is the computed fail; the override made on version 1 no longer applies
    assert (item["verdict"], item["limit_version"], item["computed_verdict"]) == ("fail", 2, None)
    assert item["lapsed_override_id"] == o["id"]
    assert body["dut"]["verdict"] == "fail"
    assert [(x["id"], x["state"]) for x in body["overrides"]] == [(o["id"], "lapsed")]
    lot = _lot_item(reviewer, lot_id, "4.4.3")
    assert lot["item"]["override"] is None and lot["item"]["lapsed_override"]["id"] == o["id"]
    # the reviewer looks again and may override the new verdict
    again = _override(reviewer, dut_id)
    assert again.status_code == 201, again.text
    assert again.json()["verdict_id"] != o["verdict_id"]
    body = _verdicts(reviewer, dut_id)
    assert body["dut"]["verdict"] == "pass"
    assert _item(body, "4.4.3")["lapsed_override_id"] is None


def test_an_override_makes_a_signed_disposition_stale(
    client_as: Any, failing: dict[str, Any]
) -> None:
    reviewer = client_as("reviewer")
    lot_id = failing["lot_id"]
    signed = sign_disposition(reviewer, lot_id, decision="reject", reason="OVR-01 fails 4.4.3")
    assert signed["state"] == "signed"
    o = _override(reviewer, failing["dut_id"]).json()
    (d,) = reviewer.get(f"{API}/lots/{lot_id}/dispositions").json()
    assert d["state"] == "stale" and d["current_sha256"] != d["results_sha256"]
    # withdrawn: the results are again those signed
    reviewer.post(f"{API}/verdict-overrides/{o['id']}/withdraw", json={"reason": NCR})
    (d,) = reviewer.get(f"{API}/lots/{lot_id}/dispositions").json()
    assert d["state"] == "signed"


def test_report_shows_computed_and_effective_verdicts_and_lists_overrides(
    client_as: Any, failing: dict[str, Any], session: Session, settings: Settings, tmp_path: Path
) -> None:
    reviewer = client_as("reviewer")
    o = _override(reviewer, failing["dut_id"]).json()
    session.expire_all()
    rep = lot_report(session=session, lot_id=failing["lot_id"], generated_by="tester")
    doc = report_document(rep)
    (dut,) = doc["duts"]
    assert dut["verdict"] == "pass"
    (v,) = [v for v in dut["verdicts"] if v["item"] == "4.4.3"]
    assert (v["verdict"], v["computed_verdict"], v["override_id"]) == ("pass", "fail", o["id"])
    (listed,) = dut["overrides"]
    assert (listed["created_by"], listed["reason"], listed["state"]) == (
        "test-reviewer",
        NCR,
        "active",
    )
    (dev,) = [d for d in doc["deviations"] if d["code"] == "verdict_override"]
    assert "OVR-01 item 4.4.3" in dev["text"] and "fail -> pass" in dev["text"]
    assert "test-reviewer" in dev["text"] and NCR in dev["text"]
    path = tmp_path / "lot.zip"
    with open(path, "wb") as fh:
        build_bundle(fh, document=doc, pdf=render_pdf(rep, document=doc), store=raw_store(settings))
    with zipfile.ZipFile(path) as zf:
        rows = list(csv.DictReader(io.StringIO(zf.read("report.csv").decode())))
        pdf_text = zf.read("report.pdf")
    (row,) = [r for r in rows if r["item"] == "4.4.3"]
    assert (row["verdict"], row["computed_verdict"]) == ("pass", "fail")
    assert pdf_text.startswith(b"%PDF-")
    # the recomputed numbers are the computed ones: the override is a decision, not a number
    check = verify_bundle(path)
    assert check.holds, check.problems
    assert check.n_runs == 3
