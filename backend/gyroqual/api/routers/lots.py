"""``/lots``: lots of a model, paginated list with filters, and their DUTs."""

from __future__ import annotations

from datetime import date

from fastapi import APIRouter, Query, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import TEXT_FILTER, IdPath, IdQuery, IncludeDeleted, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.deletion import DeleteIn
from gyroqual.domain.duts import service as duts_service
from gyroqual.domain.duts.schemas import DutFields, DutOut
from gyroqual.domain.lots import service
from gyroqual.domain.lots.schemas import LotCreate, LotOut, LotPage, LotState
from gyroqual.domain.pagination import DEFAULT_LIMIT, MAX_ID, MAX_LIMIT, Page

router = APIRouter(prefix="/lots", tags=["lots"], dependencies=[router_access(write=ENGINEER)])


@router.get("", operation_id="list_lots")
def list_lots(
    session: SessionDep,
    settings: SettingsDep,
    model_id: IdQuery = None,
    state: LotState | None = Query(default=None, description="status of the newest campaign"),
    received_from: date | None = None,
    received_to: date | None = None,
    lot_code: str | None = Query(
        default=None, max_length=100, pattern=TEXT_FILTER, description="substring of the lot code"
    ),
    dut_serial: str | None = Query(
        default=None, max_length=100, pattern=TEXT_FILTER, description="lots holding this serial"
    ),
    sort: str = Query(
        default="-id",
        max_length=32,
        description="id, lot_code, received_on, manufactured_on or part_number; - descending",
    ),
    limit: int = Query(default=DEFAULT_LIMIT, ge=1, le=MAX_LIMIT, description="page size"),
    offset: int = Query(default=0, ge=0, le=MAX_ID, description="rows to skip"),
    include_deleted: IncludeDeleted = False,
) -> LotPage:
    rows, total = service.list_lots(
        session=session,
        model_id=model_id,
        state=state,
        received_from=received_from,
        received_to=received_to,
        lot_code=lot_code,
        dut_serial=dut_serial,
        sort=sort,
        include_deleted=include_deleted,
        limit=limit,
        offset=offset,
    )
    counts = service.lot_counts(session=session, rows=rows, rule=settings.decision_rule)
    return LotPage(
        items=[LotOut.of(r, counts.get(r.lot.id)) for r in rows],
        total=total,
        limit=limit,
        offset=offset,
    )


@router.post("", operation_id="create_lot", status_code=status.HTTP_201_CREATED)
def create_lot(session: SessionDep, body: LotCreate) -> LotOut:
    return LotOut.of(service.create_lot(session=session, data=body))


@router.get("/{lot_id}", operation_id="get_lot")
def get_lot(session: SessionDep, settings: SettingsDep, lot_id: IdPath) -> LotOut:
    row = service.get_lot(session=session, lot_id=lot_id)
    counts = service.lot_counts(session=session, rows=[row], rule=settings.decision_rule)
    return LotOut.of(row, counts.get(lot_id))


@router.get("/{lot_id}/duts", operation_id="list_lot_duts")
def list_lot_duts(session: SessionDep, lot_id: IdPath, paging: PageDep) -> Page[DutOut]:
    rows, total = duts_service.list_lot_duts(
        session=session, lot_id=lot_id, limit=paging.limit, offset=paging.offset
    )
    return Page[DutOut](
        items=[DutOut.model_validate(d) for d in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("/{lot_id}/duts", operation_id="add_lot_duts", status_code=status.HTTP_201_CREATED)
def add_lot_duts(session: SessionDep, lot_id: IdPath, body: list[DutFields]) -> list[DutOut]:
    """Add several DUTs to the lot at once: all or none."""
    created = duts_service.create_lot_duts(session=session, lot_id=lot_id, duts=body)
    return [DutOut.model_validate(d) for d in created]


@router.delete("/{lot_id}", operation_id="delete_lot", status_code=status.HTTP_204_NO_CONTENT)
def delete_lot(session: SessionDep, lot_id: IdPath, body: DeleteIn | None = None) -> None:
    """Soft-delete a lot (its DUTs stay) with a ``reason`` (required): hidden from listings, kept with
    everything it refers to, recorded in the audit trail."""
    service.delete_lot(session=session, lot_id=lot_id, data=body)
