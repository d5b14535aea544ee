"""Queries on ``campaigns``."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Campaign
from gyroqual.persistence.repositories._paging import page


def get(session: Session, campaign_id: int) -> Campaign | None:
    return session.get(Campaign, campaign_id)


def by_code(session: Session, code: str) -> Campaign | None:
    return session.scalars(select(Campaign).where(Campaign.code == code)).one_or_none()


def list_all(
    session: Session,
    *,
    lot_id: int | None = None,
    plan_id: int | None = None,
    status: str | None = None,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Campaign], int]:
    """A page of campaigns, newest first, and the total matching."""
    stmt = select(Campaign).order_by(Campaign.id.desc())
    if lot_id is not None:
        stmt = stmt.where(Campaign.lot_id == lot_id)
    if plan_id is not None:
        stmt = stmt.where(Campaign.plan_id == plan_id)
    if status is not None:
        stmt = stmt.where(Campaign.status == status)
    return page(session, stmt, limit=limit, offset=offset)


def plan_is_used(session: Session, plan_id: int) -> bool:
    stmt = select(Campaign.id).where(Campaign.plan_id == plan_id).limit(1)
    return session.scalar(stmt) is not None


def add(session: Session, campaign: Campaign) -> Campaign:
    session.add(campaign)
    session.flush()
    return campaign
