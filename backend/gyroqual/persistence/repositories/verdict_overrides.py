"""Queries on ``verdict_overrides`` (an override is active while not withdrawn and its verdict
row is current)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import VerdictOverride, VerdictRow


def get(session: Session, override_id: int) -> VerdictOverride | None:
    return session.get(VerdictOverride, override_id)


def add(session: Session, row: VerdictOverride) -> VerdictOverride:
    session.add(row)
    session.flush()
    return row


def for_dut(session: Session, *, dut_id: int) -> Sequence[VerdictOverride]:
    """Every override of a DUT (active, lapsed, withdrawn), oldest first."""
    stmt = (
        select(VerdictOverride).where(VerdictOverride.dut_id == dut_id).order_by(VerdictOverride.id)
    )
    return session.scalars(stmt).all()


def for_duts(session: Session, *, dut_ids: Iterable[int]) -> Sequence[VerdictOverride]:
    """Every override of the DUTs, by DUT, oldest first (one query)."""
    ids = sorted(set(dut_ids))
    if not ids:
        return []
    stmt = (
        select(VerdictOverride)
        .where(VerdictOverride.dut_id.in_(ids))
        .order_by(VerdictOverride.dut_id, VerdictOverride.id)
    )
    return session.scalars(stmt).all()


def active_for_duts(session: Session, *, dut_ids: Iterable[int]) -> Sequence[VerdictOverride]:
    """The active overrides of the DUTs: not withdrawn, on a current verdict row (one query)."""
    ids = sorted(set(dut_ids))
    if not ids:
        return []
    stmt = (
        select(VerdictOverride)
        .join(VerdictRow, VerdictRow.id == VerdictOverride.verdict_id)
        .where(
            VerdictOverride.dut_id.in_(ids),
            VerdictOverride.withdrawn_at.is_(None),
            VerdictRow.superseded_at.is_(None),
        )
        .order_by(VerdictOverride.dut_id, VerdictOverride.item)
    )
    return session.scalars(stmt).all()
