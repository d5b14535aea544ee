"""``/stations/{station_id}/profiles``: a station's import profiles."""

from __future__ import annotations

from fastapi import APIRouter, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, NamePath
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.deletion import DeleteIn
from gyroqual.domain.runs import profiles as service
from gyroqual.domain.runs.schemas import ProfileFields, ProfileIn, ProfileOut
from gyroqual.persistence.models import ImportProfileRow

router = APIRouter(
    prefix="/stations/{station_id}/profiles",
    tags=["import profiles"],
    dependencies=[router_access(write=ENGINEER)],
)


def _out(row: ImportProfileRow) -> ProfileOut:
    return ProfileOut(
        id=row.id,
        station_id=row.station_id,
        name=row.name,
        created_at=row.created_at,
        updated_at=row.updated_at,
        **row.profile,
    )


@router.get("", operation_id="list_import_profiles")
def list_import_profiles(session: SessionDep, station_id: IdPath) -> list[ProfileOut]:
    return [_out(r) for r in service.list_profiles(session=session, station_id=station_id)]


@router.post("", operation_id="create_import_profile", status_code=status.HTTP_201_CREATED)
def create_import_profile(session: SessionDep, station_id: IdPath, body: ProfileIn) -> ProfileOut:
    return _out(service.create_profile(session=session, station_id=station_id, data=body))


@router.get("/{name}", operation_id="get_import_profile")
def get_import_profile(session: SessionDep, station_id: IdPath, name: NamePath) -> ProfileOut:
    return _out(service.get_profile(session=session, station_id=station_id, name=name))


@router.put("/{name}", operation_id="replace_import_profile")
def replace_import_profile(
    session: SessionDep, station_id: IdPath, name: NamePath, body: ProfileFields
) -> ProfileOut:
    return _out(
        service.replace_profile(session=session, station_id=station_id, name=name, data=body)
    )


@router.delete(
    "/{name}", operation_id="delete_import_profile", status_code=status.HTTP_204_NO_CONTENT
)
def delete_import_profile(
    session: SessionDep, station_id: IdPath, name: NamePath, body: DeleteIn | None = None
) -> None:
    """Soft-delete the profile with a ``reason`` (required); its name is free again."""
    service.delete_profile(session=session, station_id=station_id, name=name, data=body)
