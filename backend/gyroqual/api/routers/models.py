"""``/models``: gyro models and their versioned datasheet limits (IEC 62047-20 Tables 2-4)."""

from __future__ import annotations

from fastapi import APIRouter, Query, status

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import IdPath, ItemPath, PageDep
from gyroqual.domain.auth.roles import ENGINEER
from gyroqual.domain.catalogue import get_item
from gyroqual.domain.catalogue.schemas import MissingItemOut
from gyroqual.domain.models import service
from gyroqual.domain.models.schemas import (
    GyroModelCreate,
    GyroModelOut,
    LimitCreate,
    LimitOut,
    LimitVersion,
    ModelLimitsOut,
)
from gyroqual.domain.pagination import Page
from gyroqual.persistence.models import DatasheetLimit

router = APIRouter(prefix="/models", tags=["models"], dependencies=[router_access(write=ENGINEER)])


def _limit(row: DatasheetLimit) -> LimitOut:
    out = LimitOut.model_validate(row)
    item = get_item(row.item_code)
    out.item_name = item.name if item else ""
    out.unused_columns = service.unused_columns(row)
    return out


@router.get("", operation_id="list_models")
def list_models(
    session: SessionDep,
    paging: PageDep,
    category: int | None = Query(default=None, ge=1, le=3, description="IEC Table 1 category"),
) -> Page[GyroModelOut]:
    rows, total = service.list_models(
        session=session, category=category, limit=paging.limit, offset=paging.offset
    )
    return Page[GyroModelOut](
        items=[GyroModelOut.model_validate(m) for m in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_model", status_code=status.HTTP_201_CREATED)
def create_model(session: SessionDep, body: GyroModelCreate) -> GyroModelOut:
    return GyroModelOut.model_validate(service.create_model(session=session, data=body))


@router.get("/{model_id}", operation_id="get_model")
def get_model(session: SessionDep, model_id: IdPath) -> GyroModelOut:
    return GyroModelOut.model_validate(service.get_model(session=session, model_id=model_id))


@router.get("/{model_id}/limits", operation_id="list_model_limits")
def list_model_limits(
    session: SessionDep, model_id: IdPath, history: bool = False
) -> ModelLimitsOut:
    """The model's current limits (every version with ``history``) and the mandatory items
    of its category that have no current limit (``missing_mandatory``)."""
    model, rows, missing = service.list_limits(session=session, model_id=model_id, history=history)
    return ModelLimitsOut(
        model_id=model.id,
        iec_category=model.iec_category,
        limits=[_limit(r) for r in rows],
        missing_mandatory=[MissingItemOut.of(i) for i in missing],
    )


@router.post(
    "/{model_id}/limits", operation_id="add_model_limit", status_code=status.HTTP_201_CREATED
)
def add_model_limit(
    session: SessionDep, settings: SettingsDep, model_id: IdPath, body: LimitCreate
) -> LimitOut:
    """Add an item's first limit; the model's DUTs outside closed campaigns are judged
    against it."""
    return _limit(
        service.add_limit(
            session=session, model_id=model_id, data=body, rule=settings.decision_rule
        )
    )


@router.put(
    "/{model_id}/limits/{item_code}",
    operation_id="version_model_limit",
    status_code=status.HTTP_201_CREATED,
)
def version_model_limit(
    session: SessionDep,
    settings: SettingsDep,
    model_id: IdPath,
    item_code: ItemPath,
    body: LimitVersion,
) -> LimitOut:
    """Supersede the current limit of an item with a new version (the old one is kept); the
    model's DUTs outside closed campaigns are re-judged against it (their old verdicts stay,
    superseded). ``reason`` is required and kept in the audit trail."""
    return _limit(
        service.version_limit(
            session=session,
            model_id=model_id,
            item_code=item_code,
            data=body,
            rule=settings.decision_rule,
        )
    )


@router.get("/{model_id}/limits/{item_code}", operation_id="get_model_limit_history")
def get_model_limit_history(
    session: SessionDep, model_id: IdPath, item_code: ItemPath
) -> list[LimitOut]:
    """Every version of the model's limit for one item, oldest first (the last is current)."""
    rows = service.limit_history(session=session, model_id=model_id, item_code=item_code)
    return [_limit(r) for r in rows]
