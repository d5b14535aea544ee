"""``/tokens``: station API tokens (admin creates and revokes; the auditor may list them).

A token is shown once, when it is created; only its SHA-256 is stored. It is accepted as
``Authorization: Bearer <token>`` on ``POST /runs`` only (scope ``upload_runs``), and only
for runs of its station when it names one.
"""

from __future__ import annotations

from fastapi import APIRouter, status

from gyroqual.api.access import CurrentUser, allow
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath, PageDep
from gyroqual.domain.auth import service
from gyroqual.domain.auth.roles import ADMIN, AUDITOR
from gyroqual.domain.auth.schemas import TokenCreate, TokenCreated, TokenOut
from gyroqual.domain.pagination import Page

router = APIRouter(prefix="/tokens", tags=["tokens"], dependencies=[allow(ADMIN)])


@router.get("", operation_id="list_tokens", dependencies=[allow(AUDITOR)])
def list_tokens(session: SessionDep, paging: PageDep) -> Page[TokenOut]:
    rows, total = service.list_tokens(session=session, limit=paging.limit, offset=paging.offset)
    return Page[TokenOut](
        items=[TokenOut.model_validate(t) for t in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


@router.post("", operation_id="create_token", status_code=status.HTTP_201_CREATED)
def create_token(session: SessionDep, body: TokenCreate, by: CurrentUser) -> TokenCreated:
    """A new station token; the answer holds the secret ``token``, shown this once."""
    row, secret = service.create_token(session=session, data=body, created_by=by)
    return TokenCreated(**TokenOut.model_validate(row).model_dump(), token=secret)


@router.delete("/{token_id}", operation_id="revoke_token")
def revoke_token(session: SessionDep, token_id: IdPath) -> TokenOut:
    """Revoke a token (kept, stamped ``revoked_at``); it is refused from now on."""
    return TokenOut.model_validate(service.revoke_token(session=session, token_id=token_id))
