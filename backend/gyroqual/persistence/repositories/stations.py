"""Queries on ``stations``."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Station
from gyroqual.persistence.repositories._paging import page


def get(session: Session, station_id: int) -> Station | None:
    return session.get(Station, station_id)


def by_name(session: Session, name: str) -> Station | None:
    return session.scalars(select(Station).where(Station.name == name)).one_or_none()


def list_all(
    session: Session, *, limit: int = 50, offset: int = 0
) -> tuple[Sequence[Station], int]:
    return page(session, select(Station).order_by(Station.name), limit=limit, offset=offset)


def add(session: Session, station: Station) -> Station:
    session.add(station)
    session.flush()
    return station
