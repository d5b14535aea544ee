"""DUTs: serial numbers of a model (unique per model), each in at most one lot."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from gyroqual.domain.deletion import DeleteIn, soft_delete
from gyroqual.domain.duts.schemas import DutCreate, DutFields, DutUpdate
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.lots.lookup import existing_lot
from gyroqual.domain.models.service import get_model
from gyroqual.persistence.models import Dut
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import lots as lots_repo


def create_dut(*, session: Session, data: DutCreate) -> Dut:
    """Add a DUT to a model (and a lot); the model comes from the lot when omitted."""
    model_id = data.model_id
    if data.lot_id is not None:
        lot = lots_repo.get(session, data.lot_id)
        if lot is None:
            raise NotFound(f"lot {data.lot_id} not found", field="lot_id")
        if lot.deleted_at is not None:
            raise Conflict(f"lot {lot.lot_code!r} is deleted", field="lot_id")
        if model_id is not None and model_id != lot.model_id:
            raise InvalidInput(
                f"lot {lot.lot_code!r} is of model {lot.model_id}, not of model {model_id}",
                field="model_id",
            )
        model_id = lot.model_id
        if lot.size is not None and duts_repo.count_for_lot(session, lot.id) >= lot.size:
            raise Conflict(
                f"lot {lot.lot_code!r} holds {lot.size} DUTs already (its size)", field="lot_id"
            )
    if model_id is None:
        raise InvalidInput("give model_id or lot_id", field="model_id")
    get_model(session=session, model_id=model_id)
    if duts_repo.by_serial(session, data.serial_number, model_id=model_id):
        raise Conflict(
            f"DUT {data.serial_number!r} exists already for model {model_id}",
            field="serial_number",
        )
    fields = data.model_dump(exclude={"model_id", "lot_id"})
    return duts_repo.add(session, Dut(model_id=model_id, lot_id=data.lot_id, **fields))


def create_lot_duts(*, session: Session, lot_id: int, duts: Sequence[DutFields]) -> list[Dut]:
    """Add several DUTs to one lot, all or none (the caller's transaction)."""
    seen: set[str] = set()
    for i, d in enumerate(duts):
        if d.serial_number in seen:
            raise InvalidInput(
                f"duts[{i}]: serial_number {d.serial_number!r} appears twice",
                field=f"duts[{i}].serial_number",
            )
        seen.add(d.serial_number)
    return [
        create_dut(session=session, data=DutCreate(lot_id=lot_id, **d.model_dump())) for d in duts
    ]


def get_dut(*, session: Session, dut_id: int) -> Dut:
    dut = duts_repo.get(session, dut_id)
    if dut is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    return dut


def list_duts(
    *,
    session: Session,
    serial_number: str | None = None,
    model_id: int | None = None,
    lot_id: int | None = None,
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Dut], int]:
    """A page of DUTs matching the filters (a serial number is unique per model; soft-deleted
    DUTs only with ``include_deleted``)."""
    return duts_repo.list_all(
        session,
        serial_number=serial_number,
        model_id=model_id,
        lot_id=lot_id,
        include_deleted=include_deleted,
        limit=limit,
        offset=offset,
    )


def update_dut(*, session: Session, dut_id: int, data: DutUpdate) -> Dut:
    """Change a DUT's input-axis definition or golden flag (the fields given)."""
    dut = get_dut(session=session, dut_id=dut_id)
    for name, value in data.model_dump(exclude_unset=True).items():
        if value is None:
            raise InvalidInput(f"{name} may not be null", field=name)
        setattr(dut, name, value)
    session.flush()
    return dut


def get_dut_by_serial(*, session: Session, serial_number: str, model_id: int | None = None) -> Dut:
    """The one DUT with ``serial_number``; NotFound, or InvalidInput when several models have it."""
    found = duts_repo.by_serial(session, serial_number, model_id=model_id)
    if not found:
        raise NotFound(f"DUT {serial_number!r} not found", field="dut")
    if len(found) > 1:
        raise InvalidInput(
            f"DUT serial {serial_number!r} exists for models "
            f"{', '.join(str(d.model_id) for d in found)}; name the model",
            field="dut",
        )
    return found[0]


def list_lot_duts(
    *, session: Session, lot_id: int, limit: int = 50, offset: int = 0
) -> tuple[Sequence[Dut], int]:
    """A page of the lot's DUTs by serial number; NotFound for an unknown lot."""
    existing_lot(session, lot_id)
    return duts_repo.list_all(session, lot_id=lot_id, limit=limit, offset=offset)


def delete_dut(*, session: Session, dut_id: int, data: DeleteIn | None) -> None:
    """Soft-delete a DUT with a reason: it leaves the lot's listings and statistics; its runs,
    results and verdicts stay as they are."""
    dut = get_dut(session=session, dut_id=dut_id)
    soft_delete(session=session, row=dut, what=f"DUT {dut.serial_number!r}", data=data)
