"""Campaigns: a plan applied to a lot of the same model; status moves forward only."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from gyroqual.domain.campaigns.schemas import (
    CampaignCreate,
    CampaignOut,
    CampaignUpdate,
    campaign_out,
)
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.persistence.models import CAMPAIGN_STATUSES, Campaign
from gyroqual.persistence.repositories import campaigns as campaigns_repo
from gyroqual.persistence.repositories import lots as lots_repo
from gyroqual.persistence.repositories import plans as plans_repo


def create_campaign(*, session: Session, data: CampaignCreate) -> Campaign:
    """Apply a plan to a lot; the plan must be for the lot's model; ``code`` is unique."""
    plan = plans_repo.get(session, data.plan_id, with_measurements=False)
    if plan is None:
        raise NotFound(f"test plan {data.plan_id} not found", field="plan_id")
    if plan.deleted_at is not None:
        raise Conflict(f"test plan {plan.id} is deleted", field="plan_id")
    lot = lots_repo.get(session, data.lot_id)
    if lot is None:
        raise NotFound(f"lot {data.lot_id} not found", field="lot_id")
    if lot.deleted_at is not None:
        raise Conflict(f"lot {lot.lot_code!r} is deleted", field="lot_id")
    if plan.model_id != lot.model_id:
        raise InvalidInput(
            f"test plan {plan.id} is for model {plan.model_id} but lot {lot.lot_code!r} is of "
            f"model {lot.model_id}",
            field="plan_id",
        )
    if campaigns_repo.by_code(session, data.code):
        raise Conflict(f"campaign {data.code!r} exists already", field="code")
    return campaigns_repo.add(session, Campaign(**data.model_dump()))


def get_campaign(*, session: Session, campaign_id: int) -> Campaign:
    c = campaigns_repo.get(session, campaign_id)
    if c is None:
        raise NotFound(f"campaign {campaign_id} not found", field="campaign_id")
    return c


def get_campaign_by_ref(*, session: Session, ref: int | str) -> Campaign:
    """A campaign by id or code (a run's ``meta.campaign``)."""
    c = (
        campaigns_repo.get(session, ref)
        if isinstance(ref, int)
        else campaigns_repo.by_code(session, ref)
    )
    if c is None:
        raise NotFound(f"campaign {ref!r} not found", field="campaign")
    return c


def list_campaigns(
    *,
    session: Session,
    lot_id: int | None = None,
    plan_id: int | None = None,
    status: str | None = None,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[Campaign], int]:
    """A page of campaigns, newest first, and the total."""
    if status is not None and status not in CAMPAIGN_STATUSES:
        raise InvalidInput(
            f"status must be one of {', '.join(CAMPAIGN_STATUSES)}, got {status!r}",
            field="status",
        )
    return campaigns_repo.list_all(
        session, lot_id=lot_id, plan_id=plan_id, status=status, limit=limit, offset=offset
    )


def update_campaign(*, session: Session, campaign_id: int, data: CampaignUpdate) -> Campaign:
    """Change notes or move the status forward (planned -> active -> complete -> closed)."""
    c = get_campaign(session=session, campaign_id=campaign_id)
    if data.status is not None and data.status != c.status:
        order = CAMPAIGN_STATUSES.index
        if order(data.status) < order(c.status):
            raise InvalidInput(
                f"campaign {c.code!r} status cannot go back from {c.status} to {data.status}",
                field="status",
            )
        c.status = data.status
    if data.notes is not None:
        c.notes = data.notes
    session.flush()
    return c


def describe(*, session: Session, campaigns: Sequence[Campaign]) -> list[CampaignOut]:
    """Campaigns as API shapes with their lot code and plan name (two queries per page)."""
    lots = {lot.id: lot for lot in lots_repo.get_many(session, {c.lot_id for c in campaigns})}
    plans = {p.id: p for p in plans_repo.get_many(session, {c.plan_id for c in campaigns})}
    return [campaign_out(c, lots.get(c.lot_id), plans.get(c.plan_id)) for c in campaigns]
