"""Queries on ``lots``; a lot's state is the status of its newest campaign ("none" without)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import date

from sqlalchemy import Select, func, select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Campaign, Dut, GyroModel, Lot


@dataclass(frozen=True)
class LotRow:
    lot: Lot
    model: GyroModel
    state: str
    dut_count: int


def _state_subquery():  # type: ignore[no-untyped-def]
    newest = (
        select(Campaign.lot_id, func.max(Campaign.id).label("campaign_id"))
        .group_by(Campaign.lot_id)
        .subquery()
    )
    return (
        select(newest.c.lot_id, Campaign.status)
        .join(Campaign, Campaign.id == newest.c.campaign_id)
        .subquery()
    )


def _dut_count_subquery():  # type: ignore[no-untyped-def]
    return (
        select(Dut.lot_id, func.count(Dut.id).label("n"))
        .where(Dut.deleted_at.is_(None))
        .group_by(Dut.lot_id)
        .subquery()
    )


def _base() -> Select:  # type: ignore[type-arg]
    state = _state_subquery()
    counts = _dut_count_subquery()
    state_col = func.coalesce(state.c.status, "none").label("state")
    return (
        select(Lot, GyroModel, state_col, func.coalesce(counts.c.n, 0).label("dut_count"))
        .join(GyroModel, GyroModel.id == Lot.model_id)
        .outerjoin(state, state.c.lot_id == Lot.id)
        .outerjoin(counts, counts.c.lot_id == Lot.id)
    )


#: Sort keys of :func:`search`.
SORTS = {
    "id": Lot.id,
    "lot_code": Lot.lot_code,
    "received_on": Lot.received_on,
    "manufactured_on": Lot.manufactured_on,
    "part_number": GyroModel.part_number,
}


def get_row(session: Session, lot_id: int) -> LotRow | None:
    row = session.execute(_base().where(Lot.id == lot_id)).one_or_none()
    return None if row is None else LotRow(row[0], row[1], row[2], int(row[3]))


def get(session: Session, lot_id: int) -> Lot | None:
    return session.get(Lot, lot_id)


def get_many(session: Session, ids: Iterable[int]) -> Sequence[Lot]:
    wanted = sorted(set(ids))
    if not wanted:
        return []
    return session.scalars(select(Lot).where(Lot.id.in_(wanted))).all()


def by_code(session: Session, lot_code: str) -> Sequence[Lot]:
    """The lots of any model whose code is exactly ``lot_code``."""
    return session.scalars(select(Lot).where(Lot.lot_code == lot_code).order_by(Lot.id)).all()


def find(session: Session, *, model_id: int, lot_code: str) -> Lot | None:
    stmt = select(Lot).where(Lot.model_id == model_id, Lot.lot_code == lot_code)
    return session.scalars(stmt).one_or_none()


def search(
    session: Session,
    *,
    model_id: int | None = None,
    state: str | None = None,
    received_from: date | None = None,
    received_to: date | None = None,
    lot_code: str | None = None,
    dut_serial: str | None = None,
    sort: str = "-id",
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[LotRow], int]:
    """One page of lots and the total count matching the filters (soft-deleted lots only with
    ``include_deleted``).

    ``sort`` is a key of :data:`SORTS`, "-" first for descending (default newest first).
    """
    stmt = _base()
    state_col = stmt.selected_columns.state
    if not include_deleted:
        stmt = stmt.where(Lot.deleted_at.is_(None))
    if model_id is not None:
        stmt = stmt.where(Lot.model_id == model_id)
    if state is not None:
        stmt = stmt.where(state_col == state)
    if received_from is not None:
        stmt = stmt.where(Lot.received_on >= received_from)
    if received_to is not None:
        stmt = stmt.where(Lot.received_on <= received_to)
    if lot_code:
        stmt = stmt.where(Lot.lot_code.contains(lot_code, autoescape=True))
    if dut_serial:
        stmt = stmt.where(Lot.id.in_(select(Dut.lot_id).where(Dut.serial_number == dut_serial)))
    total = session.scalar(select(func.count()).select_from(stmt.subquery())) or 0
    column = SORTS[sort.removeprefix("-")]
    order = column.desc() if sort.startswith("-") else column.asc()
    tie = Lot.id.desc() if sort.startswith("-") else Lot.id.asc()
    page = session.execute(stmt.order_by(order, tie).limit(limit).offset(offset)).all()
    return [LotRow(r[0], r[1], r[2], int(r[3])) for r in page], int(total)


def add(session: Session, lot: Lot) -> Lot:
    session.add(lot)
    session.flush()
    return lot
