"""A campaign's qualification report.

The data: the demo's STIM300 lot with two campaigns. Campaign A is the demo's (the full
plan); campaign B applies a second plan of two measurements only (the rate sweeps over
temperature, 5.1.3.3/5.1.3.4, and the static run, 5.3.4.1/5.4.5). N2612-03 and N2612-04 have
the TBASE sweep, one chamber sweep and a static run in A (as in ``test_lot_report``);
N2612-05 has its TBASE sweep in A and its chamber sweep and static run in B, so its
DUT-level results over temperature combine runs of both campaigns.

Expected, from how the data was made: campaign B's report holds N2612-05's two B runs and
nothing of A but the TBASE run its DUT-level results name; its verdicts and statistics
are of the items a rate sweep or a static run produces (IEC 62047-20 Table 4,
``items_for_kind``) only; its matrix has N2612-05 analysed in both columns and every other
DUT pending.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import shutil
import subprocess
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.cli.demo import STIM300, SeededModel, seed_demo
from gyroqual.cli.demo_runs import DESIGNS, STIM300_LOT, PlannedRun, seed_dut_runs
from gyroqual.domain.campaigns.schemas import CampaignCreate
from gyroqual.domain.campaigns.service import create_campaign
from gyroqual.domain.catalogue.items import items_for_kind
from gyroqual.domain.jobs import queued_jobs
from gyroqual.domain.plans.schemas import MeasurementIn, PlanCreate
from gyroqual.domain.plans.service import create_plan
from gyroqual.domain.reports.bundle import raw_member, verify_bundle
from gyroqual.domain.reports.service import (
    CampaignScope,
    build_report,
    canonical_json,
    lot_report,
    report_document,
)
from gyroqual.domain.reports.stored import generate_report
from gyroqual.persistence.models import Campaign, Run
from gyroqual.settings import Settings, get_settings

from .test_lot_report import _pdf_text, _runs, own_database

CODE_B = "STIM300-L2612-THERMAL"
#: Plan B: the demo plan's measurements 1 (sweeps over temperature) and 5 (static).
PLAN_B = [STIM300.measurements[1], STIM300.measurements[5]]


def _runs_b(plan: list[dict[str, Any]]) -> list[PlannedRun]:
    """N2612-05's runs in plan B: the chamber sweep and the static run of ``_runs``,
    renumbered to plan B's ordinals."""
    _, hot, static = _runs(list(STIM300.measurements))
    return [replace(hot, ordinal=0), replace(static, ordinal=1)]


@dataclass(frozen=True)
class TwoCampaigns:
    lot_id: int
    a: int
    b: int
    code_a: str


def campaign_b(session: Session, m: SeededModel) -> tuple[int, Campaign]:
    """Plan B (``PLAN_B``) and campaign B (``CODE_B``, active) on the seeded lot."""
    plan_b = create_plan(
        session=session,
        data=PlanCreate(
            name="STIM300 thermal",
            model_id=m.model.id,
            measurements=[MeasurementIn.model_validate(x) for x in PLAN_B],
        ),
    )
    b = create_campaign(
        session=session,
        data=CampaignCreate(code=CODE_B, plan_id=plan_b.plan.id, lot_id=m.lot.id, status="active"),
    )
    return plan_b.plan.id, b


def seed_two_campaigns(session: Session, settings: Settings) -> TwoCampaigns:
    """The lot and its two campaigns of the module doc."""
    seeded = seed_demo(session=session, models=[STIM300])
    (m,) = seeded.models
    plan_b, b = campaign_b(session, m)
    design = replace(DESIGNS[STIM300_LOT], runs=_runs)
    duts = sorted(m.duts, key=lambda d: d.serial_number)
    for index, dut in enumerate(duts, 1):
        common = dict(
            session=session,
            settings=settings,
            dut=dut,
            index=index,
            equipment=seeded.equipment,
        )
        if dut.serial_number in ("N2612-03", "N2612-04"):
            seed_dut_runs(
                **common,
                design=design,
                plan_id=m.plan_id,
                plan_spec=list(STIM300.measurements),
                campaign_code=m.campaign.code,
            )
        elif dut.serial_number == "N2612-05":
            seed_dut_runs(
                **common,
                design=replace(design, runs=lambda plan: _runs(plan)[:1]),
                plan_id=m.plan_id,
                plan_spec=list(STIM300.measurements),
                campaign_code=m.campaign.code,
            )
            seed_dut_runs(
                **common,
                design=replace(design, runs=_runs_b),
                plan_id=plan_b,
                plan_spec=PLAN_B,
                campaign_code=CODE_B,
            )
    session.flush()
    return TwoCampaigns(m.lot.id, m.campaign.id, b.id, m.campaign.code)


@pytest.fixture
def two(session: Session, settings: Settings) -> TwoCampaigns:
    return seed_two_campaigns(session, settings)


def _campaign_of(session: Session, run_ids: list[int]) -> set[int | None]:
    return {session.get(Run, i).campaign_id for i in run_ids}  # type: ignore[union-attr]


def test_campaign_report_holds_only_its_runs(session: Session, two: TwoCampaigns) -> None:
    rep_a = build_report(session=session, scope=CampaignScope(two.a), generated_by="tester")
    rep_b = build_report(session=session, scope=CampaignScope(two.b), generated_by="tester")
    lot = lot_report(session=session, lot_id=two.lot_id, generated_by="tester")
    assert rep_b.scope.text == f"campaign {CODE_B} (plan STIM300 thermal v1) on lot {STIM300_LOT}"
    assert rep_b.scope.campaign_status == "active" and rep_b.schema.startswith("gyroqual.campaign")
    assert lot.scope.text == f"lot {STIM300_LOT}" and lot.matrix is None
    # the runs: 3 + 3 + 1 in A, N2612-05's 2 in B; the lot's report has all 9
    assert len(rep_a.runs) == 7 and len(rep_b.runs) == 2 and len(lot.runs) == 9
    assert _campaign_of(session, [r.run_id for r in rep_a.runs]) == {two.a}
    assert _campaign_of(session, [r.run_id for r in rep_b.runs]) == {two.b}
    assert {r.dut for r in rep_b.runs} == {"N2612-05"}
    # only the campaign's plan, and the equipment its runs used (the chamber: B's sweep)
    assert [p.campaign_id for p in rep_b.plans] == [two.b] and len(rep_b.plans[0].measurements) == 2
    assert {p.campaign_id for p in lot.plans} == {two.a, two.b}
    chamber = next(e for e in rep_b.equipment if e.kind == "thermal_chamber")
    assert chamber.run_ids == tuple(r.run_id for r in rep_b.runs if r.kind == "rate_sweep")
    b_runs = {r.run_id for r in rep_b.runs}
    assert all(set(e.run_ids) <= b_runs for e in rep_b.equipment)

    # verdicts and statistics of plan B's items only: what a rate sweep or a static run gives
    items_b = {i.code for k in ("rate_sweep", "static") for i in items_for_kind(k)}
    assert set(rep_b.scope.items) == items_b
    by_serial = {d.serial_number: d for d in rep_b.duts}
    assert len(by_serial) == 12
    five = by_serial["N2612-05"]
    assert five.verdicts and {v.item for v in five.verdicts} <= items_b
    assert {v.item for v in lot.duts[0].verdicts} - items_b  # the lot's report has the others
    assert {i.item for i in rep_b.statistics.items} <= items_b
    # results: of B's runs, and the DUT-level ones that use one (naming both campaigns)
    run_level = [r for r in five.results if r.run_id is not None]
    dut_level = [r for r in five.results if r.run_id is None]
    assert run_level and all(r.run_id in b_runs for r in run_level)
    assert all(r.campaign_ids == (two.b,) for r in run_level)
    both = [r for r in dut_level if set(r.campaign_ids) == {two.a, two.b}]
    assert both, [(r.key, r.run_ids, r.campaign_ids) for r in dut_level]
    assert all(set(r.run_ids) & b_runs for r in dut_level)
    # every verdict is decided on a result the report holds
    reported = {r.result_id for r in five.results}
    assert {v.result_id for v in five.verdicts if v.result_id is not None} <= reported
    flags = {d.code: d for d in rep_b.deviations}
    combined = flags["combined_campaigns"]
    assert combined.duts == ("N2612-05",) and two.code_a in combined.text
    assert set(combined.result_ids) == {r.result_id for r in both}
    # N2612-03 has no run in B: no result there, B's items undecided; its DUT verdict is its own
    three = by_serial["N2612-03"]
    assert not three.results and three.scope_verdict == "incomplete"
    assert three.verdict == next(d for d in lot.duts if d.serial_number == "N2612-03").verdict
    # in A's report N2612-05 has its TBASE sweep only: no result of B's runs but combined ones
    five_a = next(d for d in rep_a.duts if d.serial_number == "N2612-05")
    a_runs = {r.run_id for r in rep_a.runs}
    assert five_a.results and all(set(r.run_ids) & a_runs for r in five_a.results)
    assert all(r.run_id in a_runs for r in five_a.results if r.run_id is not None)

    # the matrix: DUT x plan B's measurements
    mx = rep_b.matrix
    assert mx is not None and [c.ordinal for c in mx.columns] == [1, 2]
    rows = {r.dut: r for r in mx.rows}
    assert all(s in ("pass", "fail", "inconclusive") for s in rows["N2612-05"].states)
    assert rows["N2612-03"].states == ("pending", "pending")
    assert mx.counts["pending"] == 2 * 11 and sum(mx.counts.values()) == 24

    doc = report_document(rep_b)
    body = {k: v for k, v in doc.items() if k != "sha256"}
    assert doc["sha256"] == hashlib.sha256(canonical_json(body)).hexdigest()
    assert doc["scope"]["kind"] == "campaign" and doc["matrix"]["columns"][1]["kind"] == "static"


def test_campaign_report_routes_pdf_and_csv(
    client: Any, client_as: Any, session: Session, two: TwoCampaigns, tmp_path: Path
) -> None:
    r = client.get(f"/api/v1/campaigns/{two.b}/report.json")
    assert r.status_code == 200, r.text
    doc = r.json()
    assert doc["scope"]["campaign_code"] == CODE_B and len(doc["runs"]) == 2

    csv_r = client.get(f"/api/v1/campaigns/{two.b}/report.csv")
    assert csv_r.status_code == 200 and csv_r.headers["content-type"].startswith("text/csv")
    assert f'filename="{CODE_B}-report.csv"' in csv_r.headers["content-disposition"]
    rows = list(csv.DictReader(io.StringIO(csv_r.text)))
    # one row per DUT x judged item of the campaign, the same values as the JSON
    assert len(rows) == sum(len(d["verdicts"]) for d in doc["duts"])
    five = next(d for d in doc["duts"] if d["serial_number"] == "N2612-05")
    for v in five["verdicts"]:
        (row,) = [x for x in rows if x["dut"] == "N2612-05" and x["item"] == v["item"]]
        assert row["verdict"] == v["verdict"]
        assert (row["value"] and float(row["value"])) == (v["value"] or "")
    lot_csv = client.get(f"/api/v1/lots/{two.lot_id}/report.csv")
    assert lot_csv.status_code == 200 and len(lot_csv.text.splitlines()) > len(rows) + 1

    pdf = client.get(f"/api/v1/campaigns/{two.b}/report.pdf")
    assert pdf.status_code == 200 and pdf.headers["content-type"] == "application/pdf"
    data = pdf.content
    flat = " ".join(_pdf_text(data).split())
    assert f"Qualification report: campaign {CODE_B} (plan STIM300 thermal v1)" in flat
    assert "Campaign matrix (active)" in flat and "pending" in flat
    nospace = flat.replace(" ", "")
    assert "combined_campaigns" in nospace
    for run in doc["runs"]:
        assert run["sha256"] in flat.replace(" ", "")
    from pypdf import PdfReader

    reader = PdfReader(io.BytesIO(data))
    # the PDF's own JSON (another request: another generated_at, so another hash)
    (attached,) = reader.attachments["report.json"]
    pdf_doc = json.loads(attached)
    assert pdf_doc["scope"] == doc["scope"] and pdf_doc["runs"] == doc["runs"]
    for page in reader.pages:  # the report's own SHA-256 on every page
        assert pdf_doc["sha256"][:16] in "".join((page.extract_text() or "").split())
    with_images = [p for p in reader.pages if p.images]
    assert with_images  # the campaign's Allan overlay and distributions
    if shutil.which("pdftoppm") is not None:
        (tmp_path / "c.pdf").write_bytes(data)
        subprocess.run(
            ["pdftoppm", "-png", "-r", "30", str(tmp_path / "c.pdf"), str(tmp_path / "p")],
            check=True,
            timeout=120,
        )
        assert len(list(tmp_path.glob("p-*.png"))) == len(reader.pages)

    # dispositions: whether each covers the campaign's current results (its hash is of
    # every current result of its DUTs). Only N2612-05 has results in B.
    from tests.conftest import TEST_PASSWORD

    reviewer = client_as("reviewer")
    five_id = next(d["dut_id"] for d in doc["duts"] if d["serial_number"] == "N2612-05")
    sign = {"decision": "accept", "reason": "N2612-05 conforms", "meaning": "approved"}
    for extra in ({"dut_id": five_id}, {}):
        r = reviewer.post(
            f"/api/v1/lots/{two.lot_id}/dispositions",
            json={**sign, **extra, "password": TEST_PASSWORD},
        )
        assert r.status_code == 201, r.text
    covers_b = {
        d["dut"]: d["covers"]
        for d in client.get(f"/api/v1/campaigns/{two.b}/report.json").json()["dispositions"]
    }
    assert covers_b == {"N2612-05": "all", None: "all"}
    covers_a = {
        d["dut"]: d["covers"]
        for d in client.get(f"/api/v1/campaigns/{two.a}/report.json").json()["dispositions"]
    }
    assert covers_a == {"N2612-05": "part", None: "all"}  # A has results of 03 and 04 too

    missing = client.get("/api/v1/campaigns/999999/report.json")
    assert missing.status_code == 404 and missing.json()["field"] == "campaign_id"
    assert missing.headers["content-type"].startswith("application/problem+json")


def test_stored_campaign_report_and_bundle(
    client: Any,
    client_as: Any,
    settings: Settings,
    session_factory: sessionmaker[Session],
    two: TwoCampaigns,
    tmp_path: Path,
) -> None:
    r = client.post(f"/api/v1/campaigns/{two.b}/reports")
    assert r.status_code == 202, r.text
    body = r.json()
    assert body["campaign_id"] == two.b and body["lot_id"] == two.lot_id
    rid = body["id"]
    with session_factory() as s:  # its job is in the queue, committed with the report
        assert [(j.kind, j.target_id) for j in queued_jobs(s)] == [("generate_report", rid)]
    assert generate_report(rid, settings=settings, factory=session_factory) == "ready"
    st = client.get(f"/api/v1/reports/{rid}").json()
    first = {n: client.get(st[f"{n}_url"]).content for n in ("pdf", "json", "bundle")}
    again = {n: client.get(st[f"{n}_url"]).content for n in ("pdf", "json", "bundle")}
    assert first == again  # the same request later: the same stored file
    doc = json.loads(first["json"])
    assert doc["scope"]["campaign_id"] == two.b and doc["sha256"] == st["report_sha256"]
    # the bundle holds the campaign's raw files only and holds offline
    bundle = tmp_path / "campaign.zip"
    bundle.write_bytes(first["bundle"])
    with zipfile.ZipFile(bundle) as zf:
        raws = sorted(n for n in zf.namelist() if n.startswith("raw/"))
    assert raws == sorted(raw_member(run) for run in doc["runs"]) and len(raws) == 2
    check = verify_bundle(bundle)
    assert check.holds, check.problems
    assert check.n_runs == 2 and check.n_numbers > 0
    # a flipped byte in one raw file is found
    tampered = tmp_path / "tampered.zip"
    with zipfile.ZipFile(bundle) as zin, zipfile.ZipFile(tampered, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info.filename)
            if info.filename == raws[0]:
                data = data[:200] + bytes([data[200] ^ 0x01]) + data[201:]
            zout.writestr(info, data)
    bad = verify_bundle(tampered)
    assert not bad.holds
    assert any(raws[0] in p and "MANIFEST" in p for p in bad.problems), bad.problems
    assert any(raws[0] in p and "the report states" in p for p in bad.problems), bad.problems

    assert client.post("/api/v1/campaigns/999999/reports").json()["field"] == "campaign_id"
    assert client_as("operator").post(f"/api/v1/campaigns/{two.b}/reports").status_code == 403


def test_report_command_campaign(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """``gyroqual report --campaign CODE --bundle FILE`` on a database of its own, then
    ``gyroqual verify-report`` on that bundle: it holds; with a raw file changed it does not."""
    from gyroqual.cli import main

    with own_database(tmp_path) as (session, settings, url):
        seeded = seed_demo(session=session, models=[STIM300])
        (m,) = seeded.models
        plan_b, _ = campaign_b(session, m)
        seed_dut_runs(
            session=session,
            settings=settings,
            design=replace(DESIGNS[STIM300_LOT], runs=lambda plan: _runs_b(plan)[1:]),
            dut=next(d for d in m.duts if d.serial_number == "N2612-05"),
            index=5,
            plan_id=plan_b,
            plan_spec=PLAN_B,
            campaign_code=CODE_B,
            equipment=seeded.equipment,
        )
    out, bundle = tmp_path / "c.pdf", tmp_path / "c.zip"
    argv = ["report", "--campaign", CODE_B, "-o", str(out), "--bundle", str(bundle)]
    # the command reads the raw files from GYROQUAL_DATA_DIR: the store seeded above
    monkeypatch.setenv("GYROQUAL_DATA_DIR", str(tmp_path / "data"))
    get_settings.cache_clear()
    try:
        assert main([*argv, "--database-url", url, "--generated-by", "auditor A"]) == 0
        printed = capsys.readouterr().out
        assert f"campaign {CODE_B} (plan STIM300 thermal v1) on lot {STIM300_LOT}" in printed
        flat = " ".join(_pdf_text(out.read_bytes()).split())
        assert f"campaign {CODE_B}" in flat and "N2612-05" in flat
        assert main(["verify-report", str(bundle)]) == 0
        assert "verify-report: holds" in capsys.readouterr().out
        with zipfile.ZipFile(bundle) as zin:
            (raw,) = [n for n in zin.namelist() if n.startswith("raw/")]
            members = {n: zin.read(n) for n in zin.namelist()}
        members[raw] = members[raw].replace(b",", b";", 1)
        with zipfile.ZipFile(bundle, "w") as zout:
            for name, data in members.items():
                zout.writestr(name, data)
        assert main(["verify-report", str(bundle)]) == 1
        told = capsys.readouterr().out
        assert "does not hold" in told and raw in told
        assert main(["report", "--campaign", "NO-SUCH", "-o", str(out), "--database-url", url]) == 2
        assert "no campaign 'NO-SUCH'" in capsys.readouterr().err
    finally:
        monkeypatch.undo()
        get_settings.cache_clear()
