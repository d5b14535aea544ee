"""The one check that a lot exists, for every service that takes a ``lot_id``."""

from __future__ import annotations

from sqlalchemy.orm import Session

from gyroqual.domain.errors import NotFound
from gyroqual.persistence.models import Lot
from gyroqual.persistence.repositories import lots as lots_repo


def existing_lot(session: Session, lot_id: int) -> Lot:
    """The lot ``lot_id`` (soft-deleted ones included); NotFound naming ``lot_id`` otherwise."""
    lot = lots_repo.get(session, lot_id)
    if lot is None:
        raise NotFound(f"lot {lot_id} not found", field="lot_id")
    return lot
