"""Queries on ``gyro_models``."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import GyroModel
from gyroqual.persistence.repositories._paging import page


def get(session: Session, model_id: int) -> GyroModel | None:
    return session.get(GyroModel, model_id)


def find(session: Session, *, manufacturer: str, part_number: str) -> GyroModel | None:
    stmt = select(GyroModel).where(
        GyroModel.manufacturer == manufacturer, GyroModel.part_number == part_number
    )
    return session.scalars(stmt).one_or_none()


def list_all(
    session: Session, *, category: int | None = None, limit: int = 50, offset: int = 0
) -> tuple[Sequence[GyroModel], int]:
    """One page of models (by manufacturer, part number) and the total matching."""
    stmt = select(GyroModel).order_by(GyroModel.manufacturer, GyroModel.part_number, GyroModel.id)
    if category is not None:
        stmt = stmt.where(GyroModel.iec_category == category)
    return page(session, stmt, limit=limit, offset=offset)


def add(session: Session, model: GyroModel) -> GyroModel:
    session.add(model)
    session.flush()
    return model
