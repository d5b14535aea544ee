"""``/users``: local accounts (admin; the auditor may read them)."""

from __future__ import annotations

from fastapi import APIRouter, status

from gyroqual.api.access import CurrentUser, allow
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, PageDep
from gyroqual.domain.auth import service
from gyroqual.domain.auth.roles import ADMIN, AUDITOR
from gyroqual.domain.auth.schemas import UserCreate, UserOut, UserUpdate
from gyroqual.domain.pagination import Page

router = APIRouter(prefix="/users", tags=["users"], dependencies=[allow(ADMIN)])


@router.get("", operation_id="list_users", dependencies=[allow(AUDITOR)])
def list_users(session: SessionDep, paging: PageDep) -> Page[UserOut]:
    rows, total = service.list_users(session=session, limit=paging.limit, offset=paging.offset)
    return Page[UserOut](
        items=[UserOut.model_validate(u) for u in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_user", status_code=status.HTTP_201_CREATED)
def create_user(session: SessionDep, body: UserCreate) -> UserOut:
    return UserOut.model_validate(service.create_user(session=session, data=body))


@router.get("/{user_id}", operation_id="get_user", dependencies=[allow(AUDITOR)])
def get_user(session: SessionDep, user_id: IdPath) -> UserOut:
    return UserOut.model_validate(service.get_user(session=session, user_id=user_id))


@router.patch("/{user_id}", operation_id="update_user")
def update_user(session: SessionDep, user_id: IdPath, body: UserUpdate, by: CurrentUser) -> UserOut:
    """Change a role or name, or disable the account (its sessions end)."""
    return UserOut.model_validate(
        service.update_user(session=session, user_id=user_id, data=body, by=by)
    )
