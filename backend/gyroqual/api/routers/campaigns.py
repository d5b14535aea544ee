"""``/campaigns``: a test plan applied to a lot, with status."""

from __future__ import annotations

from fastapi import APIRouter, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, IdQuery, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.campaigns import service
from gyroqual.domain.campaigns.schemas import (
    CampaignCreate,
    CampaignOut,
    CampaignStatus,
    CampaignUpdate,
)
from gyroqual.domain.pagination import Page

router = APIRouter(
    prefix="/campaigns", tags=["campaigns"], dependencies=[router_access(write=ENGINEER)]
)


@router.get("", operation_id="list_campaigns")
def list_campaigns(
    session: SessionDep,
    paging: PageDep,
    lot_id: IdQuery = None,
    plan_id: IdQuery = None,
    status: CampaignStatus | None = None,
) -> Page[CampaignOut]:
    rows, total = service.list_campaigns(
        session=session,
        lot_id=lot_id,
        plan_id=plan_id,
        status=status,
        limit=paging.limit,
        offset=paging.offset,
    )
    return Page[CampaignOut](
        items=service.describe(session=session, campaigns=rows),
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_campaign", status_code=status.HTTP_201_CREATED)
def create_campaign(session: SessionDep, body: CampaignCreate) -> CampaignOut:
    c = service.create_campaign(session=session, data=body)
    return service.describe(session=session, campaigns=[c])[0]


@router.get("/{campaign_id}", operation_id="get_campaign")
def get_campaign(session: SessionDep, campaign_id: IdPath) -> CampaignOut:
    c = service.get_campaign(session=session, campaign_id=campaign_id)
    return service.describe(session=session, campaigns=[c])[0]


@router.patch("/{campaign_id}", operation_id="update_campaign")
def update_campaign(session: SessionDep, campaign_id: IdPath, body: CampaignUpdate) -> CampaignOut:
    """Change notes, or move the status forward (planned, active, complete, closed)."""
    c = service.update_campaign(session=session, campaign_id=campaign_id, data=body)
    return service.describe(session=session, campaigns=[c])[0]
