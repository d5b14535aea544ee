"""Lots: a quantity of one model's DUTs made and received together."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import date

from sqlalchemy.orm import Session

from gyroqual.domain.analysis.disposition import LotCounts, lot_counts_service
from gyroqual.domain.deletion import DeleteIn, soft_delete
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.lots.lookup import existing_lot
from gyroqual.domain.lots.schemas import LotCreate
from gyroqual.domain.models.service import get_model
from gyroqual.domain.verdicts import DecisionRule
from gyroqual.persistence.models import Lot
from gyroqual.persistence.repositories import lots as lots_repo
from gyroqual.persistence.repositories.lots import LotRow

LOT_STATES = ("none", "planned", "active", "complete", "closed")


def create_lot(*, session: Session, data: LotCreate) -> LotRow:
    """Add a lot; ``lot_code`` is unique per model."""
    get_model(session=session, model_id=data.model_id)
    if (
        data.manufactured_on is not None
        and data.received_on is not None
        and data.received_on < data.manufactured_on
    ):
        raise InvalidInput(
            f"received_on {data.received_on} is before manufactured_on {data.manufactured_on}",
            field="received_on",
        )
    if lots_repo.find(session, model_id=data.model_id, lot_code=data.lot_code):
        raise Conflict(
            f"lot {data.lot_code!r} exists already for model {data.model_id}", field="lot_code"
        )
    lot = lots_repo.add(session, Lot(**data.model_dump()))
    return get_lot(session=session, lot_id=lot.id)


def get_lot(*, session: Session, lot_id: int) -> LotRow:
    row = lots_repo.get_row(session, lot_id)
    if row is None:
        raise NotFound(f"lot {lot_id} not found", field="lot_id")
    return row


def list_lots(
    *,
    session: Session,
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
    """A page of lots matching the filters (default newest first; soft-deleted lots only
    with ``include_deleted``), and the total count."""
    if sort.removeprefix("-") not in lots_repo.SORTS:
        raise InvalidInput(
            f"sort must be one of {', '.join(lots_repo.SORTS)} (prefix - for descending), "
            f"got {sort!r}",
            field="sort",
        )
    if state is not None and state not in LOT_STATES:
        raise InvalidInput(
            f"state must be one of {', '.join(LOT_STATES)}, got {state!r}", field="state"
        )
    if received_from and received_to and received_to < received_from:
        raise InvalidInput("received_to is before received_from", field="received_to")
    return lots_repo.search(
        session,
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


def lot_counts(
    *, session: Session, rows: Sequence[LotRow], rule: DecisionRule = "simple"
) -> dict[int, LotCounts]:
    """Pass / fail / incomplete counts and yields of these lots (a fixed number of queries
    for the whole page, from the stored verdicts; see ``domain.analysis.disposition``)."""
    return lot_counts_service(session=session, models={r.lot.id: r.model for r in rows}, rule=rule)


def delete_lot(*, session: Session, lot_id: int, data: DeleteIn | None) -> None:
    """Soft-delete a lot with a reason; its DUTs, runs and results stay as they are."""
    lot = existing_lot(session, lot_id)
    soft_delete(session=session, row=lot, what=f"lot {lot.lot_code!r}", data=data)
