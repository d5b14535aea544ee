"""The evidence bundle and ``gyroqual verify-report``.

The lot of ``test_lot_report`` (two simulated DUTs, three runs each): the bundle holds the
report, its CSV, the six raw files byte-identical to the raw store and a manifest; verify
recomputes every run-level value and uncertainty from those raw files and holds; a flipped
byte in a raw file, or a changed value in report.json, is named.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session

from gyroqual.cli import main
from gyroqual.domain.reports.bundle import MANIFEST, build_bundle, raw_member, verify_bundle
from gyroqual.domain.reports.pdf import render_pdf
from gyroqual.domain.reports.service import lot_report, report_document
from gyroqual.domain.runs.service import raw_store
from gyroqual.settings import Settings

from .test_lot_report import stim_lot  # noqa: F401 - the fixture


def _rewrite(src: Path, dst: Path, change: dict[str, bytes]) -> None:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for info in zin.infolist():
            zout.writestr(info, change.get(info.filename, zin.read(info.filename)))


@pytest.fixture
def bundle(session: Session, settings: Settings, stim_lot: int, tmp_path: Path) -> Path:  # noqa: F811
    rep = lot_report(session=session, lot_id=stim_lot, generated_by="tester")
    doc = report_document(rep)
    path = tmp_path / "lot.zip"
    with open(path, "wb") as fh:
        build_bundle(fh, document=doc, pdf=render_pdf(rep, document=doc), store=raw_store(settings))
    return path


def test_bundle_members_and_verify(bundle: Path, settings: Settings, capsys: Any) -> None:
    with zipfile.ZipFile(bundle) as zf:
        names = zf.namelist()
        doc = json.loads(zf.read("report.json"))
        assert zf.read("report.pdf").startswith(b"%PDF-")
        assert len(doc["runs"]) == 6
        store = raw_store(settings)
        for run in doc["runs"]:
            data = zf.read(raw_member(run))
            assert data == store.get(run["sha256"]).read_bytes()  # byte-identical
            assert hashlib.sha256(data).hexdigest() == run["sha256"]
        lines = zf.read(MANIFEST).decode().splitlines()
        assert len(lines) == len(names) - 1
        for line in lines:  # sha256sum format: "<hex>  <name>"
            digest, name = line.split("  ", 1)
            assert hashlib.sha256(zf.read(name)).hexdigest() == digest
        rows = list(csv.DictReader(io.StringIO(zf.read("report.csv").decode())))
    lin = next(r for r in rows if r["dut"] == "N2612-04" and r["item"] == "4.4.6")
    assert lin["verdict"] == "fail" and lin["clause"].startswith("5.1.3.6")
    assert lin["algorithm_version"] and lin["unit"] and lin["upper_limit"]
    # each row's uncertainty is its judged result's (in the result's unit), where it has one
    results = {str(r["result_id"]): r for d in doc["duts"] for r in d["results"]}
    with_u = [
        row
        for row in rows
        if row["result_id"] and results[row["result_id"]]["uncertainty"] is not None
    ]
    assert with_u and all(
        float(row["uncertainty"]) == results[row["result_id"]]["uncertainty"]
        and row["uncertainty_unit"] == results[row["result_id"]]["unit"]
        for row in with_u
    )
    assert len({r["dut"] for r in rows}) == 12
    check = verify_bundle(bundle)
    assert check.holds, check.problems
    assert check.n_runs == 6 and check.n_files == len(names) - 1 and check.n_numbers > 20
    assert main(["verify-report", str(bundle)]) == 0
    assert "holds" in capsys.readouterr().out


def test_verify_names_a_tampered_raw_file(bundle: Path, tmp_path: Path, capsys: Any) -> None:
    with zipfile.ZipFile(bundle) as zf:
        doc = json.loads(zf.read("report.json"))
        run = doc["runs"][0]
        raw = bytearray(zf.read(raw_member(run)))
    i = raw.rindex(b"1")  # a digit of the last rows: still a parseable file
    raw[i : i + 1] = b"7"
    bad = tmp_path / "bad-raw.zip"
    _rewrite(bundle, bad, {raw_member(run): bytes(raw)})
    check = verify_bundle(bad)
    assert not check.holds
    text = "\n".join(check.problems)
    assert f"{raw_member(run)}: SHA-256" in text  # the manifest
    assert f"run {run['run_id']}: raw file" in text  # the report's hash of the raw file
    assert main(["verify-report", str(bad)]) == 1
    assert raw_member(run) in capsys.readouterr().out


def test_verify_names_a_changed_value(bundle: Path, tmp_path: Path) -> None:
    with zipfile.ZipFile(bundle) as zf:
        doc = json.loads(zf.read("report.json"))
    dut = next(d for d in doc["duts"] if d["serial_number"] == "N2612-04")
    res = next(r for r in dut["results"] if r["key"] == "linearity_error_max")
    res["value"] = res["value"] * 0.5
    doc["software"]["result_algorithm_versions"] = ["0.9"]
    bad = tmp_path / "bad-json.zip"
    _rewrite(bundle, bad, {"report.json": json.dumps(doc).encode()})
    check = verify_bundle(bad)
    text = "\n".join(check.problems)
    assert "report.json: SHA-256" in text  # the manifest
    assert "report.json: its content hashes to" in text  # the report's own hash
    assert f"N2612-04 run {res['run_id']} linearity_error_max value" in text
    assert any("version(s) 0.9" in n and "installed one is" in n for n in check.notes)


def test_bundle_route(client: Any, stim_lot: int, tmp_path: Path) -> None:  # noqa: F811
    r = client.get(f"/api/v1/lots/{stim_lot}/report.zip")
    assert r.status_code == 200 and r.headers["content-type"] == "application/zip"
    path = tmp_path / "route.zip"
    path.write_bytes(r.content)
    assert verify_bundle(path).holds


def test_report_csv_neutralises_text_cells_and_keeps_negative_numbers() -> None:
    """OWASP CSV injection (docs/exports.md): a serial, a name or a reason beginning with
    = + - @ gets one ' in front; value, uncertainty and limits stay numbers, negative too."""
    from gyroqual.domain.reports.bundle import report_csv

    verdict = {
        "item": "4.4.6",
        "name": "@bias",
        "value": -0.25,
        "unit": "deg/s",
        "expanded_uncertainty": 0.01,
        "lower": -0.5,
        "upper": 0.5,
        "verdict": "pass",
        "computed_verdict": "pass",
        "reason": "+within limits",
        "result_id": 7,
    }
    result = {
        "result_id": 7,
        "clause": "5.4.5",
        "uncertainty": 0.005,
        "unit": "deg/s",
        "algorithm_version": "bias-1",
    }
    document = {
        "duts": [
            {
                "serial_number": '=HYPERLINK("http://x.invalid","SN")',
                "golden": False,
                "results": [result],
                "verdicts": [verdict],
            },
            {"serial_number": "-SN-2", "golden": False, "results": [result], "verdicts": [verdict]},
        ]
    }
    rows = list(csv.DictReader(io.StringIO(report_csv(document).decode())))
    assert [r["dut"] for r in rows] == ['\'=HYPERLINK("http://x.invalid","SN")', "'-SN-2"]
    first = rows[0]
    assert (first["name"], first["reason"], first["item"]) == ("'@bias", "'+within limits", "4.4.6")
    assert (first["value"], first["lower_limit"], first["upper_limit"]) == ("-0.25", "-0.5", "0.5")
    assert float(first["value"]) == -0.25 and first["result_id"] == "7"
