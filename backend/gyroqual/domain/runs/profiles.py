"""Import profiles of a station: how its own export maps onto the run-file columns."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from gyroqual.domain.deletion import DeleteIn, soft_delete
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.runs.schemas import ProfileFields, ProfileIn
from gyroqual.persistence.models import ImportProfileRow, Station
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import stations as stations_repo


def _station(session: Session, station_id: int) -> Station:
    st = stations_repo.get(session, station_id)
    if st is None:
        raise NotFound(f"station {station_id} not found", field="station_id")
    return st


def _check(fields: ProfileFields, name: str) -> dict[str, object]:
    try:
        fields.to_profile(name)
    except ValueError as exc:
        raise InvalidInput(f"invalid import profile {name!r}: {exc}", field="profile") from None
    return fields.model_dump(mode="json", include=set(ProfileFields.model_fields))


def list_profiles(*, session: Session, station_id: int) -> Sequence[ImportProfileRow]:
    _station(session, station_id)
    return runs_repo.list_profiles(session, station_id)


def get_profile(*, session: Session, station_id: int, name: str) -> ImportProfileRow:
    st = _station(session, station_id)
    row = runs_repo.get_profile(session, station_id=station_id, name=name)
    if row is None:
        raise NotFound(f"station {st.name!r} has no import profile {name!r}", field="name")
    return row


def create_profile(*, session: Session, station_id: int, data: ProfileIn) -> ImportProfileRow:
    st = _station(session, station_id)
    body = _check(data, data.name)
    if runs_repo.get_profile(session, station_id=station_id, name=data.name) is not None:
        raise Conflict(
            f"station {st.name!r} has an import profile {data.name!r} already", field="name"
        )
    return runs_repo.add_profile(
        session, ImportProfileRow(station_id=station_id, name=data.name, profile=body)
    )


def replace_profile(
    *, session: Session, station_id: int, name: str, data: ProfileFields
) -> ImportProfileRow:
    row = get_profile(session=session, station_id=station_id, name=name)
    row.profile = _check(data, name)
    session.flush()
    return row


def delete_profile(*, session: Session, station_id: int, name: str, data: DeleteIn | None) -> None:
    """Soft-delete a profile with a reason; its name is free again for a new profile."""
    row = get_profile(session=session, station_id=station_id, name=name)
    soft_delete(session=session, row=row, what=f"import profile {name!r}", data=data)
