"""``/duts``: devices under test, looked up by id or listed by serial number, model or lot."""

from __future__ import annotations

from fastapi import APIRouter, Query, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import TEXT_FILTER, IdPath, IdQuery, IncludeDeleted, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.deletion import DeleteIn
from gyroqual.domain.duts import service
from gyroqual.domain.duts.schemas import DutCreate, DutOut, DutUpdate
from gyroqual.domain.pagination import Page

router = APIRouter(prefix="/duts", tags=["duts"], dependencies=[router_access(write=ENGINEER)])


@router.get("", operation_id="list_duts")
def list_duts(
    session: SessionDep,
    paging: PageDep,
    serial: str | None = Query(
        default=None, min_length=1, max_length=100, pattern=TEXT_FILTER, description="serial number"
    ),
    model_id: IdQuery = None,
    lot_id: IdQuery = None,
    include_deleted: IncludeDeleted = False,
) -> Page[DutOut]:
    """DUTs matching the filters; a serial number is unique per model, not across models."""
    rows, total = service.list_duts(
        session=session,
        serial_number=serial,
        model_id=model_id,
        lot_id=lot_id,
        include_deleted=include_deleted,
        limit=paging.limit,
        offset=paging.offset,
    )
    return Page[DutOut](
        items=[DutOut.model_validate(d) for d in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_dut", status_code=status.HTTP_201_CREATED)
def create_dut(session: SessionDep, body: DutCreate) -> DutOut:
    return DutOut.model_validate(service.create_dut(session=session, data=body))


@router.get("/{dut_id}", operation_id="get_dut")
def get_dut(session: SessionDep, dut_id: IdPath) -> DutOut:
    return DutOut.model_validate(service.get_dut(session=session, dut_id=dut_id))


@router.patch("/{dut_id}", operation_id="update_dut")
def update_dut(session: SessionDep, dut_id: IdPath, body: DutUpdate) -> DutOut:
    """Flag a golden (reference) unit or correct its input-axis definition."""
    return DutOut.model_validate(service.update_dut(session=session, dut_id=dut_id, data=body))


@router.delete("/{dut_id}", operation_id="delete_dut", status_code=status.HTTP_204_NO_CONTENT)
def delete_dut(session: SessionDep, dut_id: IdPath, body: DeleteIn | None = None) -> None:
    """Soft-delete a DUT (its runs and results stay) with a ``reason`` (required): hidden from listings, kept with
    everything it refers to, recorded in the audit trail."""
    service.delete_dut(session=session, dut_id=dut_id, data=body)
