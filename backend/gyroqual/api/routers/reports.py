"""Lot qualification reports (issue 6 "Qualification report"): JSON and PDF of one content.

The report service (the analysis core, matplotlib, reportlab) is imported on a report's first
request, not with the app: a web process that only ingests runs stays small (issue 2 memory
goal, ``tests/ingest/test_server_imports.py``).
"""

from __future__ import annotations

import re
from datetime import datetime
from typing import Annotated, Any, Literal

from fastapi import APIRouter, Depends, Request, status
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import IdPath
from gyroqual.domain.auth.roles import AUDITOR, ENGINEER, REVIEWER
from gyroqual.domain.jobs import Enqueue
from gyroqual.domain.reports.stored import get_report, request_report, stored_file

# Generating a stored report changes no qualification record: the engineer, the reviewer
# and the auditor may ask for one (and admin); every signed-in role reads.
router = APIRouter(
    tags=["reports"], dependencies=[router_access(write=(ENGINEER, REVIEWER, AUDITOR))]
)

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


class StoredReportOut(BaseModel):
    """A stored report (issue 6): ``queued``, ``generating``, ``ready`` or ``failed``; when
    ready, the SHA-256 of the report and of each stored file, and their download URLs."""

    model_config = ConfigDict(from_attributes=True)

    id: int
    lot_id: int
    status: Literal["queued", "generating", "ready", "failed"]
    decision_rule: Literal["simple", "guarded"]
    requested_by: str
    requested_at: datetime
    generated_at: datetime | None
    report_sha256: str | None
    pdf_sha256: str | None
    json_sha256: str | None
    bundle_sha256: str | None
    error_message: str | None
    url: str = ""
    pdf_url: str | None = None
    json_url: str | None = None
    bundle_url: str | None = None


def _out(row: object) -> StoredReportOut:
    out = StoredReportOut.model_validate(row)
    base = f"/api/v1/reports/{out.id}"
    ready = out.status == "ready"
    return out.model_copy(
        update={
            "url": base,
            "pdf_url": f"{base}/report.pdf" if ready else None,
            "json_url": f"{base}/report.json" if ready else None,
            "bundle_url": f"{base}/bundle.zip" if ready else None,
        }
    )


def _enqueue_report(request: Request) -> Enqueue:
    """The app's report queue (Celery in deployment, the background thread embedded)."""
    return request.app.state.enqueue_report  # type: ignore[no-any-return]


@router.post(
    "/lots/{lot_id}/reports",
    operation_id="create_lot_report",
    status_code=status.HTTP_202_ACCEPTED,
)
def create_lot_report(
    session: SessionDep,
    settings: SettingsDep,
    lot_id: IdPath,
    enqueue: Annotated[Enqueue, Depends(_enqueue_report)],
) -> StoredReportOut:
    """Queue the generation of the lot's report (202): poll ``GET /reports/{id}`` until it
    is ``ready``, then download the stored PDF, JSON and evidence bundle (the same bytes
    every time)."""
    row = request_report(
        session=session, lot_id=lot_id, rule=settings.decision_rule, enqueue=enqueue
    )
    return _out(row)


@router.get("/reports/{report_id}", operation_id="get_stored_report")
def get_stored_report(session: SessionDep, report_id: IdPath) -> StoredReportOut:
    """A stored report's status, hashes and download URLs."""
    return _out(get_report(session=session, report_id=report_id))


def _download(session: SessionDep, settings: SettingsDep, report_id: int, name: str) -> Response:
    data, media_type = stored_file(
        session=session,
        settings=settings,
        report_id=report_id,
        name=name,  # type: ignore[arg-type]
    )
    return Response(
        content=data,
        media_type=media_type,
        headers={"Content-Disposition": f'attachment; filename="report-{report_id}-{name}"'},
    )


@router.get(
    "/reports/{report_id}/report.pdf",
    operation_id="get_stored_report_pdf",
    response_class=Response,
    responses={200: {"content": {"application/pdf": {}}, "description": "the stored PDF"}},
)
def get_stored_report_pdf(
    session: SessionDep, settings: SettingsDep, report_id: IdPath
) -> Response:
    """The stored report's PDF (409 until it is ready)."""
    return _download(session, settings, report_id, "report.pdf")


@router.get(
    "/reports/{report_id}/report.json",
    operation_id="get_stored_report_json",
    response_class=Response,
    responses={200: {"content": {"application/json": {}}, "description": "the stored JSON"}},
)
def get_stored_report_json(
    session: SessionDep, settings: SettingsDep, report_id: IdPath
) -> Response:
    """The stored report's JSON document (409 until it is ready)."""
    return _download(session, settings, report_id, "report.json")


@router.get(
    "/reports/{report_id}/bundle.zip",
    operation_id="get_stored_report_bundle",
    response_class=Response,
    responses={200: {"content": {"application/zip": {}}, "description": "the stored bundle"}},
)
def get_stored_report_bundle(
    session: SessionDep, settings: SettingsDep, report_id: IdPath
) -> Response:
    """The stored report's evidence bundle (409 until it is ready)."""
    return _download(session, settings, report_id, "bundle.zip")
