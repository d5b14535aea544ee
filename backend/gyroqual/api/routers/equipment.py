"""``/equipment``: instruments with calibration status (IEC 62047-20 Annex A)."""

from __future__ import annotations

from datetime import UTC, date, datetime

from fastapi import APIRouter, Query, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, IdQuery, IncludeDeleted, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.deletion import DeleteIn
from gyroqual.domain.pagination import Page
from gyroqual.domain.stations import service
from gyroqual.domain.stations.schemas import (
    Calibration,
    EquipmentCreate,
    EquipmentKind,
    EquipmentOut,
)

router = APIRouter(
    prefix="/equipment", tags=["equipment"], dependencies=[router_access(write=ENGINEER)]
)


def _today() -> date:
    return datetime.now(UTC).date()


@router.get("", operation_id="list_equipment")
def list_equipment(
    session: SessionDep,
    paging: PageDep,
    station_id: IdQuery = None,
    kind: EquipmentKind | None = None,
    past_due: bool = Query(default=False, description="only items past due on on_date"),
    on_date: date | None = Query(default=None, description="status date (default today, UTC)"),
    include_deleted: IncludeDeleted = False,
) -> Page[EquipmentOut]:
    day = on_date or _today()
    rows, total = service.list_equipment(
        session=session,
        station_id=station_id,
        kind=kind,
        past_due_on=day if past_due else None,
        include_deleted=include_deleted,
        limit=paging.limit,
        offset=paging.offset,
    )
    return Page[EquipmentOut](
        items=[EquipmentOut.of(e, day) for e in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_equipment", status_code=status.HTTP_201_CREATED)
def create_equipment(session: SessionDep, body: EquipmentCreate) -> EquipmentOut:
    return EquipmentOut.of(service.create_equipment(session=session, data=body), _today())


@router.get("/{equipment_id}", operation_id="get_equipment")
def get_equipment(
    session: SessionDep, equipment_id: IdPath, on_date: date | None = None
) -> EquipmentOut:
    e = service.get_equipment(session=session, equipment_id=equipment_id)
    return EquipmentOut.of(e, on_date or _today())


@router.put("/{equipment_id}/calibration", operation_id="record_calibration")
def record_calibration(
    session: SessionDep, equipment_id: IdPath, body: Calibration
) -> EquipmentOut:
    """Record a new calibration (certificate, calibrated on, due on)."""
    e = service.record_calibration(session=session, equipment_id=equipment_id, data=body)
    return EquipmentOut.of(e, _today())


@router.delete(
    "/{equipment_id}", operation_id="delete_equipment", status_code=status.HTTP_204_NO_CONTENT
)
def delete_equipment(
    session: SessionDep, equipment_id: IdPath, body: DeleteIn | None = None
) -> None:
    """Soft-delete an instrument with a ``reason`` (required): hidden from listings, kept with
    everything it refers to, recorded in the audit trail."""
    service.delete_equipment(session=session, equipment_id=equipment_id, data=body)
