"""``/stations``: test stations, each with its equipment and calibration status (Annex A)."""

from __future__ import annotations

from datetime import UTC, date, datetime

from fastapi import APIRouter, Query, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.pagination import Page
from gyroqual.domain.stations import service
from gyroqual.domain.stations.schemas import EquipmentOut, StationCreate, StationDetail, StationOut

router = APIRouter(
    prefix="/stations", tags=["stations"], dependencies=[router_access(write=ENGINEER)]
)


@router.get("", operation_id="list_stations")
def list_stations(session: SessionDep, paging: PageDep) -> Page[StationOut]:
    rows, total = service.list_stations(session=session, limit=paging.limit, offset=paging.offset)
    return Page[StationOut](
        items=[StationOut.model_validate(s) for s in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_station", status_code=status.HTTP_201_CREATED)
def create_station(session: SessionDep, body: StationCreate) -> StationOut:
    return StationOut.model_validate(service.create_station(session=session, data=body))


@router.get("/{station_id}", operation_id="get_station")
def get_station(
    session: SessionDep,
    station_id: IdPath,
    on_date: date | None = Query(default=None, description="status date (default today, UTC)"),
) -> StationDetail:
    """The station and its equipment, calibration status on ``on_date``."""
    station = service.get_station(session=session, station_id=station_id)
    day = on_date or datetime.now(UTC).date()
    equipment = service.station_equipment(session=session, station_id=station_id)
    return StationDetail(
        id=station.id,
        name=station.name,
        location=station.location,
        notes=station.notes,
        equipment=[EquipmentOut.of(e, day) for e in equipment],
    )
