"""``/audit``: the audit trail, filtered and paged, and as CSV."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated

from fastapi import APIRouter, Depends, Query
from fastapi.responses import StreamingResponse

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.downloads import attachment
from gyroqual.api.paging import TEXT_FILTER, PageDep
from gyroqual.domain.audit import service
from gyroqual.domain.audit.schemas import AuditAction, AuditEntryOut, AuditFacetsOut
from gyroqual.domain.pagination import Page

# Read-only: every signed-in role reads the trail (the auditor's task); no route changes it.
router = APIRouter(tags=["audit"], dependencies=[router_access(write=())])


def _filters(
    record_type: str | None = Query(
        default=None, max_length=64, pattern=TEXT_FILTER, description="e.g. datasheet_limits"
    ),
    record_id: str | None = Query(
        default=None, max_length=64, pattern=TEXT_FILTER, description="the record's id"
    ),
    actor: str | None = Query(
        default=None, max_length=200, pattern=TEXT_FILTER, description="actor name"
    ),
    since: datetime | None = Query(default=None, description="at or after (ISO 8601)"),
    until: datetime | None = Query(default=None, description="before (ISO 8601)"),
    action: AuditAction | None = None,
) -> service.AuditFilter:
    return service.AuditFilter(
        record_type=record_type,
        record_id=record_id,
        actor=actor,
        since=since,
        until=until,
        action=action,
    )


FilterDep = Annotated[service.AuditFilter, Depends(_filters)]


@router.get("/audit", operation_id="list_audit_entries")
def list_audit_entries(
    session: SessionDep, filters: FilterDep, paging: PageDep
) -> Page[AuditEntryOut]:
    """Audit entries matching the filters, newest first."""
    rows, total = service.list_entries(
        session=session, filters=filters, limit=paging.limit, offset=paging.offset
    )
    return Page[AuditEntryOut](
        items=[AuditEntryOut.model_validate(r) for r in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.get("/audit/facets", operation_id="get_audit_facets")
def get_audit_facets(session: SessionDep) -> AuditFacetsOut:
    """The values the filters take: record types and actor names."""
    record_types, actors = service.facets(session=session)
    return AuditFacetsOut(record_types=record_types, actors=actors)


@router.get(
    "/audit.csv",
    operation_id="export_audit_csv",
    response_class=StreamingResponse,
    responses={200: {"content": {"text/csv": {}}, "description": "the entries as CSV"}},
)
def export_audit_csv(session: SessionDep, filters: FilterDep) -> StreamingResponse:
    """Every entry matching the filters as CSV, oldest first (before/after as JSON)."""
    lines = list(service.csv_lines(session=session, filters=filters))
    return StreamingResponse(
        iter(lines),
        media_type="text/csv; charset=utf-8",
        headers=attachment("audit.csv"),
    )
