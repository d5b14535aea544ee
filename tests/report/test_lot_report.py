"""The lot qualification report: content, JSON hash, PDF.

The data: the demo's STIM300 model, station and plan (:func:`seed_demo`) and, of its lot, two
DUTs whose runs the demo simulates (:func:`seed_dut_runs`) for three of the plan's
measurements only, so the test runs in seconds: the TBASE sweep (where the demo's N2612-04
is made non-linear, cubic 1.6e-9 /(deg/s)^2: 4.4.6 linearity fails, N2612-03 passes it),
one sweep at another temperature in the thermal chamber, which the demo seeds past its
calibration due date (Annex A: the run is flagged), and a 10 min static run (Allan overlay).
"""

from __future__ import annotations

import hashlib
import io
import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session

from gyroqual.cli.demo import STIM300, seed_demo
from gyroqual.cli.demo_runs import DESIGNS, STIM300_LOT, PlannedRun, seed_dut_runs, stim300_runs
from gyroqual.domain.analysis.dut import process_run
from gyroqual.domain.reports.service import (
    canonical_json,
    condition_unit,
    lot_report,
    report_document,
)
from gyroqual.settings import Settings

SEEDED = ("N2612-03", "N2612-04")


def _runs(plan: list[dict[str, Any]]) -> list[PlannedRun]:
    every = stim300_runs(plan)
    base = every[0]
    hot = next(r for r in every if r.ordinal == 1)
    static = PlannedRun(
        5, "static", {"warmup_s": 60.0, "data_length_s": 600.0, "sample_rate_hz": 20.0}
    )  # the plan's 60 s warm-up; 10 min of the planned 4 h: a deviation from the plan
    return [base, hot, static]


@pytest.fixture
def stim_lot(session: Session, settings: Settings) -> int:
    """The seeded-like STIM300 lot (see module doc); returns its id."""
    seeded = seed_demo(session=session, models=[STIM300])
    (m,) = seeded.models
    design = replace(DESIGNS[STIM300_LOT], runs=_runs)
    duts = sorted(m.duts, key=lambda d: d.serial_number)
    for index, dut in enumerate(duts, 1):
        if dut.serial_number not in SEEDED:
            continue
        seed_dut_runs(
            session=session,
            settings=settings,
            design=design,
            dut=dut,
            index=index,
            plan_id=m.plan_id,
            plan_spec=list(STIM300.measurements),
            campaign_code=m.campaign.code,
            equipment=seeded.equipment,
        )
    session.flush()
    return m.lot.id


def test_condition_units() -> None:
    assert [condition_unit(n) for n in ("settle_time_s", "rates_dps", "t_base_degc")] == [
        "s",
        "deg/s",
        "degC",
    ]
    assert condition_unit("temp_ramp_degc_per_min") == "degC/min"
    assert condition_unit("stability_samples") == ""


def test_report_content_and_hash(session: Session, stim_lot: int) -> None:
    rep = lot_report(session=session, lot_id=stim_lot, rule="simple", generated_by="tester")
    assert (rep.lot.lot_code, rep.model.part_number, rep.model.iec_category) == (
        STIM300_LOT,
        "STIM300",
        3,
    )
    assert rep.decision_rule == "simple" and "ISO 14253-1" in rep.decision_rule_text
    by_serial = {d.serial_number: d for d in rep.duts}
    assert len(by_serial) == 12
    bad = by_serial["N2612-04"]
    (lin,) = [v for v in bad.verdicts if v.item == "4.4.6"]
    assert bad.verdict == "fail" and lin.verdict == "fail"
    good = {v.item: v.verdict for v in by_serial["N2612-03"].verdicts}
    assert good["4.4.6"] == "pass"
    # the judged result is reported with its run, version and algorithm version
    (res,) = [r for r in bad.results if r.result_id == lin.result_id]
    assert res.key == "linearity_error_max" and res.clause.startswith("5.1.3.6")
    assert res.run_ids and res.version == 1 and res.algorithm_version
    # 3 runs for each seeded DUT; the chamber sweep is flagged (Annex A)
    assert len(rep.runs) == 6 and all(len(r.sha256) == 64 for r in rep.runs)
    chamber = next(e for e in rep.equipment if e.kind == "thermal_chamber")
    assert chamber.past_due_on_report_date and len(chamber.past_due_run_ids) == 2
    past_due = {r.run_id for r in rep.runs if any("equipment_past_due" in f for f in r.flags)}
    assert past_due == set(chamber.past_due_run_ids)
    flags = {d.code: d for d in rep.deviations}
    assert set(flags["equipment_past_due"].run_ids) == set(chamber.past_due_run_ids)
    assert flags["equipment_past_due"].duts == SEEDED
    # the static runs subtract the physical Earth-rate component, not the printed (24)
    assert "erratum" in flags["earth_rate_formula"].text
    # the plan's conditions with units
    (plan,) = rep.plans
    settle = next(c for m in plan.measurements for c in m.conditions if c.name == "settle_time_s")
    assert settle.unit == "s"
    # statistics: 10 DUTs without runs are incomplete; 4.4.6 over the two measured DUTs
    st = rep.statistics
    assert (st.n_duts, st.n_fail, st.n_pass + st.n_incomplete) == (12, 1, 11)
    lin_stats = next(i for i in st.items if i.item == "4.4.6")
    assert lin_stats.n == 2 and lin_stats.worst_dut == "N2612-04"
    keys = [f.key for f in rep.figures]
    assert keys[0] == "lot_allan" and "distribution_4.4.6" in keys
    assert any(k.startswith("dut_N2612-04_run_") and k.endswith("_sweep") for k in keys)

    doc = report_document(rep)
    body = {k: v for k, v in doc.items() if k != "sha256"}
    assert doc["sha256"] == hashlib.sha256(canonical_json(body)).hexdigest()
    # the JSON survives a round trip through text and still matches its hash
    again = json.loads(json.dumps(doc))
    assert (
        hashlib.sha256(
            canonical_json({k: v for k, v in again.items() if k != "sha256"})
        ).hexdigest()
        == doc["sha256"]
    )
    assert doc["generated_by"] == "tester"


def _pdf_text(data: bytes) -> str:
    from pypdf import PdfReader

    reader = PdfReader(io.BytesIO(data))
    return "\n".join(page.extract_text() or "" for page in reader.pages)


def test_report_pdf(session: Session, stim_lot: int, tmp_path: Path) -> None:
    from gyroqual.domain.reports.pdf import render_pdf

    rep = lot_report(session=session, lot_id=stim_lot, rule="simple", generated_by="tester")
    doc = report_document(rep)
    data = render_pdf(rep, document=doc)
    assert data.startswith(b"%PDF-")
    (tmp_path / "report.pdf").write_bytes(data)
    text = _pdf_text(data)
    flat = " ".join(text.split())
    assert "N2612-04" in flat and "4.4.6" in flat
    assert "simple acceptance (ISO 14253-1)" in flat
    assert "Deviations and flags" in flat and "equipment_past_due" in flat
    for run in rep.runs:
        assert run.sha256 in flat.replace(" ", ""), run.run_id
    assert doc["sha256"] in flat.replace(" ", "")
    from pypdf import PdfReader

    reader = PdfReader(io.BytesIO(data))
    images = sum(len(p.images) for p in reader.pages)
    assert images >= len(rep.figures)
    # the JSON the hash is of travels inside the PDF
    (attached,) = reader.attachments["report.json"]
    assert json.loads(attached) == doc


def test_report_routes(client: Any, stim_lot: int) -> None:
    r = client.get(f"/api/v1/lots/{stim_lot}/report.json")
    assert r.status_code == 200
    doc = r.json()
    body = {k: v for k, v in doc.items() if k != "sha256"}
    assert doc["sha256"] == hashlib.sha256(canonical_json(body)).hexdigest()
    assert doc["lot"]["lot_code"] == STIM300_LOT and doc["decision_rule"] == "simple"
    bad = next(d for d in doc["duts"] if d["serial_number"] == "N2612-04")
    assert bad["verdict"] == "fail"
    pdf = client.get(f"/api/v1/lots/{stim_lot}/report.pdf")
    assert pdf.status_code == 200 and pdf.headers["content-type"] == "application/pdf"
    assert pdf.content.startswith(b"%PDF-")
    assert f'filename="{STIM300_LOT}-report.pdf"' in pdf.headers["content-disposition"]
    missing = client.get("/api/v1/lots/999999/report.json")
    assert missing.status_code == 404
    assert missing.headers["content-type"].startswith("application/problem+json")
    assert missing.json()["field"] == "lot_id"


@contextmanager
def own_database(tmp_path: Path) -> Iterator[tuple[Session, Settings, str]]:
    """A SQLite database of its own under ``tmp_path`` (a command opens its own connection,
    so what it reads must be committed there): a unit of work on it, its settings (raw
    files under ``tmp_path / "data"``) and its URL; committed when the block ends."""
    from gyroqual.persistence.db import make_engine, make_session_factory, unit_of_work
    from gyroqual.persistence.migrate import upgrade_head

    url = f"sqlite:///{tmp_path / 'cli.db'}"
    upgrade_head(url)
    settings = Settings(database_url=url, data_dir=tmp_path / "data", analyze_on_accept=False)
    engine = make_engine(url)
    try:
        with unit_of_work(make_session_factory(engine)) as session:
            yield session, settings, url
    finally:
        engine.dispose()


def test_report_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``gyroqual report --lot CODE -o FILE`` on a database of its own: the PDF and its
    JSON."""
    from gyroqual.cli import main

    with own_database(tmp_path) as (session, settings, url):
        seeded = seed_demo(session=session, models=[STIM300])
        (m,) = seeded.models
        dut = next(d for d in m.duts if d.serial_number == "N2612-04")
        seed_dut_runs(
            session=session,
            settings=settings,
            design=replace(DESIGNS[STIM300_LOT], runs=lambda plan: _runs(plan)[:1]),
            dut=dut,
            index=4,
            plan_id=m.plan_id,
            plan_spec=list(STIM300.measurements),
            campaign_code=m.campaign.code,
            equipment=seeded.equipment,
        )
    out, js = tmp_path / "lot.pdf", tmp_path / "lot.json"
    argv = ["report", "--lot", STIM300_LOT, "-o", str(out), "--json", str(js)]
    assert main([*argv, "--database-url", url, "--generated-by", "auditor A"]) == 0
    doc = json.loads(js.read_text())
    assert doc["generated_by"] == "auditor A" and doc["sha256"] in capsys.readouterr().out
    flat = " ".join(_pdf_text(out.read_bytes()).split())
    assert "N2612-04" in flat and "4.4.6" in flat and "auditor A" in flat
    assert main(["report", "--lot", "NO-SUCH-LOT", "-o", str(out), "--database-url", url]) == 2
    assert "no lot 'NO-SUCH-LOT'" in capsys.readouterr().err


def test_superseded_flag_only_for_a_reanalysis_or_a_retest(
    session: Session, settings: Settings, stim_lot: int
) -> None:
    """A fresh lot has every result at version 1 and no supersede flag. A DUT-level result
    that gains a version because another sweep of its DUT arrived is not flagged (nothing was
    superseded by a re-analysis); a re-analysed run is, and so is every DUT-level result
    computed from it."""
    rep = lot_report(session=session, lot_id=stim_lot)
    results = [r for d in rep.duts for r in d.results]
    assert results and {r.version for r in results} == {1}
    assert "superseded_results" not in {d.code for d in rep.deviations}

    # one more sweep (a second temperature of measurement 1) for N2612-03: 4.4.4 again, v2
    seeded = seed_demo(session=session, models=[STIM300])
    (m,) = seeded.models
    every = stim300_runs(list(STIM300.measurements))
    cold = [r for r in every if r.ordinal == 1][1]
    design = replace(DESIGNS[STIM300_LOT], runs=lambda plan: [*_runs(plan), cold])
    dut = next(d for d in m.duts if d.serial_number == "N2612-03")
    index = sorted(d.serial_number for d in m.duts).index("N2612-03") + 1
    done = seed_dut_runs(
        session=session,
        settings=settings,
        design=design,
        dut=dut,
        index=index,
        plan_id=m.plan_id,
        plan_spec=list(STIM300.measurements),
        campaign_code=m.campaign.code,
        equipment=seeded.equipment,
    )
    assert done.created == 1
    rep = lot_report(session=session, lot_id=stim_lot)
    dut_level = [r for d in rep.duts for r in d.results if r.run_id is None]
    grown = [r for r in dut_level if r.version == 2]
    assert grown and all(r.superseded_by is None for r in grown)
    assert "superseded_results" not in {d.code for d in rep.deviations}

    # a re-analysis of N2612-03's TBASE sweep: its results and the DUT-level ones are flagged
    base = min(r.run_id for r in rep.runs if r.dut == "N2612-03" and r.kind == "rate_sweep")
    process_run(session=session, run_id=base, force=True, reason="test: re-analysis")
    rep = lot_report(session=session, lot_id=stim_lot)
    flag = next(d for d in rep.deviations if d.code == "superseded_results")
    assert "superseded by a re-analysis" in flag.text and flag.duts == ("N2612-03",)
    assert base in flag.run_ids
    flagged = {r.result_id for d in rep.duts for r in d.results if r.superseded_by}
    assert set(flag.result_ids) == flagged
    (dut03,) = [d for d in rep.duts if d.serial_number == "N2612-03"]
    assert {r.superseded_by for r in dut03.results if r.run_id == base} == {"re-analysis"}
    assert {r.superseded_by for r in dut03.results if r.run_id is None} == {"re-analysis"}


def test_condition_deviation_in_the_report(session: Session, settings: Settings) -> None:
    """ISO/IEC 17025 7.8.2.1: a run recorded with a 30 s warm-up where its plan measurement
    states 60 s (short by 30 s, more than the 1 % tolerance) is listed in the report's
    deviations with both values and flagged with its run. (Both static runs of this short
    fixture record 600 s of the planned 14400 s: that deviates too.)"""
    seeded = seed_demo(session=session, models=[STIM300])
    (m,) = seeded.models
    design = replace(
        DESIGNS[STIM300_LOT], runs=_runs, run_options={"N2612-03": {"static": {"warmup_s": 30.0}}}
    )
    for index, dut in enumerate(sorted(m.duts, key=lambda d: d.serial_number), 1):
        if dut.serial_number in SEEDED:
            seed_dut_runs(
                session=session,
                settings=settings,
                design=design,
                dut=dut,
                index=index,
                plan_id=m.plan_id,
                plan_spec=list(STIM300.measurements),
                campaign_code=m.campaign.code,
                equipment=seeded.equipment,
            )
    rep = lot_report(session=session, lot_id=m.lot.id)
    (static,) = [r for r in rep.runs if r.dut == "N2612-03" and r.kind == "static"]
    got = {d.condition: (d.planned, d.recorded, d.unit) for d in static.condition_deviations}
    assert got == {"warmup_time_s": (60.0, 30.0, "s"), "data_length_s": (14400.0, 600.0, "s")}
    assert any(f.startswith("condition_deviation: warm-up time") for f in static.flags)
    (other,) = [r for r in rep.runs if r.dut == "N2612-04" and r.kind == "static"]
    assert [d.condition for d in other.condition_deviations] == ["data_length_s"]
    deviated = [r for r in rep.runs if r.condition_deviations]
    assert deviated == [static, other]  # the sweeps are as planned
    flag = next(d for d in rep.deviations if d.code == "condition_deviations")
    assert flag.duts == SEEDED and flag.run_ids == (static.run_id, other.run_id)
    assert "ISO/IEC 17025 7.8.2.1" in flag.text
    assert "warm-up time planned 60 s, recorded 30 s" in flag.text
    # the PDF prints it among its deviations
    from gyroqual.domain.reports.pdf import render_pdf

    text = _pdf_text(render_pdf(rep, document=report_document(rep)))
    assert "planned 60 s, recorded 30 s" in " ".join(text.split())
