"""Stations and equipment; equipment past its calibration due date is flagged (Annex A)."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import date

from sqlalchemy.orm import Session

from gyroqual.domain.deletion import DeleteIn, soft_delete
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.stations.schemas import Calibration, EquipmentCreate, StationCreate
from gyroqual.persistence.models import Equipment, Station
from gyroqual.persistence.repositories import equipment as equipment_repo
from gyroqual.persistence.repositories import stations as stations_repo


def create_station(*, session: Session, data: StationCreate) -> Station:
    if stations_repo.by_name(session, data.name):
        raise Conflict(f"station {data.name!r} exists already", field="name")
    return stations_repo.add(session, Station(**data.model_dump()))


def get_station(*, session: Session, station_id: int) -> Station:
    station = stations_repo.get(session, station_id)
    if station is None:
        raise NotFound(f"station {station_id} not found", field="station_id")
    return station


def list_stations(
    *, session: Session, limit: int = 50, offset: int = 0
) -> tuple[Sequence[Station], int]:
    return stations_repo.list_all(session, limit=limit, offset=offset)


def station_equipment(*, session: Session, station_id: int) -> Sequence[Equipment]:
    """Every instrument of a station."""
    get_station(session=session, station_id=station_id)
    return equipment_repo.list_for_station(session, station_id)


def _check_calibration(data: Calibration) -> None:
    if (
        data.calibrated_on is not None
        and data.calibration_due_on is not None
        and data.calibration_due_on < data.calibrated_on
    ):
        raise InvalidInput(
            f"calibration_due_on {data.calibration_due_on} is before calibrated_on "
            f"{data.calibrated_on}",
            field="calibration_due_on",
        )


def create_equipment(*, session: Session, data: EquipmentCreate) -> Equipment:
    """Add an instrument (optionally at a station); kind + serial number are unique."""
    if data.station_id is not None:
        get_station(session=session, station_id=data.station_id)
    _check_calibration(data)
    if equipment_repo.find(session, kind=data.kind, serial_number=data.serial_number):
        raise Conflict(
            f"{data.kind} with serial number {data.serial_number!r} exists already",
            field="serial_number",
        )
    return equipment_repo.add(session, Equipment(**data.model_dump()))


def get_equipment(*, session: Session, equipment_id: int) -> Equipment:
    e = equipment_repo.get(session, equipment_id)
    if e is None:
        raise NotFound(f"equipment {equipment_id} not found", field="equipment_id")
    return e


def list_equipment(
    *,
    session: Session,
    station_id: int | None = None,
    kind: str | None = None,
    past_due_on: date | None = None,
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Equipment], int]:
    """A page of equipment (of a station, of a kind, or past due on ``past_due_on``;
    soft-deleted items only with ``include_deleted``)."""
    return equipment_repo.list_all(
        session,
        station_id=station_id,
        kind=kind,
        past_due_on=past_due_on,
        include_deleted=include_deleted,
        limit=limit,
        offset=offset,
    )


def record_calibration(*, session: Session, equipment_id: int, data: Calibration) -> Equipment:
    """Record a new calibration (certificate, date, due date) of an instrument."""
    e = get_equipment(session=session, equipment_id=equipment_id)
    _check_calibration(data)
    e.calibration_certificate = data.calibration_certificate
    e.calibrated_on = data.calibrated_on
    e.calibration_due_on = data.calibration_due_on
    session.flush()
    return e


def resolve_equipment(*, session: Session, refs: Sequence[int | str]) -> list[Equipment]:
    """Equipment named by id or serial number (a run's ``meta.equipment``).

    Raises InvalidInput (field ``equipment[i]``) for an unknown or ambiguous reference.
    """
    out: list[Equipment] = []
    for i, ref in enumerate(refs):
        if isinstance(ref, int):
            e = equipment_repo.get(session, ref)
            if e is None:
                raise InvalidInput(f"equipment {ref} not found", field=f"equipment[{i}]")
        else:
            found = equipment_repo.by_serial(session, ref)
            if not found:
                raise InvalidInput(
                    f"equipment with serial number {ref!r} not found", field=f"equipment[{i}]"
                )
            if len(found) > 1:
                raise InvalidInput(
                    f"equipment serial number {ref!r} is ambiguous (ids "
                    f"{', '.join(str(x.id) for x in found)}); use the id",
                    field=f"equipment[{i}]",
                )
            e = found[0]
        out.append(e)
    return out


def past_due(equipment: Sequence[Equipment], on_date: date) -> list[Equipment]:
    """The items of ``equipment`` past their calibration due date on ``on_date`` (Annex A)."""
    return [e for e in equipment if e.is_calibration_due(on_date)]


def delete_equipment(*, session: Session, equipment_id: int, data: DeleteIn | None) -> None:
    """Soft-delete an instrument with a reason (retired): new runs cannot name it; the runs
    recorded with it keep it."""
    e = get_equipment(session=session, equipment_id=equipment_id)
    what = f"{e.kind} {e.serial_number!r}"
    soft_delete(session=session, row=e, what=what, data=data)
