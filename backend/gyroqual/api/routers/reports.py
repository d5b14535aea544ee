"""Lot qualification reports (issue 6 "Qualification report"): JSON and PDF of one content.

The report service (the analysis core, matplotlib, reportlab) is imported on a report's first
request, not with the app: a web process that only ingests runs stays small (issue 2 memory
goal, ``tests/ingest/test_server_imports.py``).
"""

from __future__ import annotations

import re
from typing import Any

from fastapi import APIRouter
from fastapi.responses import Response

from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import IdPath

router = APIRouter(tags=["reports"])

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


@router.get("/lots/{lot_id}/report.json", operation_id="get_lot_report_json")
def get_lot_report_json(session: SessionDep, settings: SettingsDep, lot_id: IdPath) -> Any:
    """The lot's qualification report as JSON, with ``sha256``: the SHA-256 of the UTF-8
    JSON (sorted keys, no spaces) of every other key."""
    from gyroqual.domain.reports.service import lot_report, report_document

    report = lot_report(session=session, lot_id=lot_id, rule=settings.decision_rule)
    return report_document(report)


@router.get(
    "/lots/{lot_id}/report.pdf",
    operation_id="get_lot_report_pdf",
    response_class=Response,
    responses={200: {"content": {"application/pdf": {}}, "description": "the report as PDF"}},
)
def get_lot_report_pdf(session: SessionDep, settings: SettingsDep, lot_id: IdPath) -> Response:
    """The lot's qualification report as PDF; its JSON document is attached to the PDF
    (``report.json``) and its SHA-256 printed on every page."""
    from gyroqual.domain.reports.pdf import render_pdf
    from gyroqual.domain.reports.service import lot_report, report_document

    report = lot_report(session=session, lot_id=lot_id, rule=settings.decision_rule)
    data = render_pdf(report, document=report_document(report))
    name = _UNSAFE.sub("_", report.lot.lot_code) or f"lot-{lot_id}"
    return Response(
        content=data,
        media_type="application/pdf",
        headers={"Content-Disposition": f'attachment; filename="{name}-report.pdf"'},
    )


@router.get(
    "/lots/{lot_id}/report.zip",
    operation_id="get_lot_report_bundle",
    response_class=Response,
    responses={
        200: {
            "content": {"application/zip": {}},
            "description": "the evidence bundle: PDF, JSON, CSV, raw files, MANIFEST.sha256",
        }
    },
)
def get_lot_report_bundle(session: SessionDep, settings: SettingsDep, lot_id: IdPath) -> Response:
    """The lot's evidence bundle (zip): ``report.pdf``, ``report.json``, ``report.csv``,
    every raw run file as uploaded and ``MANIFEST.sha256``; ``gyroqual verify-report``
    checks it offline."""
    import io

    from gyroqual.domain.reports.bundle import build_bundle
    from gyroqual.domain.reports.pdf import render_pdf
    from gyroqual.domain.reports.service import lot_report, report_document
    from gyroqual.domain.runs.service import raw_store

    report = lot_report(session=session, lot_id=lot_id, rule=settings.decision_rule)
    document = report_document(report)
    buf = io.BytesIO()
    build_bundle(
        buf, document=document, pdf=render_pdf(report, document=document), store=raw_store(settings)
    )
    name = _UNSAFE.sub("_", report.lot.lot_code) or f"lot-{lot_id}"
    return Response(
        content=buf.getvalue(),
        media_type="application/zip",
        headers={"Content-Disposition": f'attachment; filename="{name}-evidence.zip"'},
    )
