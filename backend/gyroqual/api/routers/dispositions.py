"""Lot and DUT dispositions with electronic signature."""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, status
from pydantic import BaseModel, Field

from gyroqual.api.access import CurrentUser, router_access
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import IdPath
from gyroqual.domain.auth.roles import REVIEWER
from gyroqual.domain.dispositions import service
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.timestamps import UtcDatetime
from gyroqual.limits import DbId

router = APIRouter(tags=["dispositions"], dependencies=[router_access(write=REVIEWER)])


class SignatureIn(InputModel):
    meaning: Literal["reviewed", "approved"] = Field(description="what the signature means")
    password: str = Field(min_length=1, max_length=1024, description="the signer's password")


class DispositionCreate(SignatureIn):
    dut_id: DbId | None = Field(default=None, description="one DUT of the lot; none: the lot")
    decision: Literal["accept", "reject"]
    reason: str = Field(min_length=1, max_length=4000)


class SignatureOut(BaseModel):
    user_id: int
    signer_name: str
    meaning: str
    signed_at: UtcDatetime
    results_sha256: str


class DispositionOut(BaseModel):
    id: int
    lot_id: int
    dut_id: int | None
    dut_serial: str | None
    decision: str
    reason: str
    state: Literal["awaiting_signature", "signed", "stale"]
    required_signatures: int
    results_sha256: str = Field(description="SHA-256 of the results and verdicts it covers")
    current_sha256: str = Field(description="the same hash of the results now")
    created_by_id: int
    created_at: UtcDatetime
    signatures: list[SignatureOut]

    @classmethod
    def of(cls, v: service.DispositionView) -> DispositionOut:
        d = v.disposition
        return cls(
            id=d.id,
            lot_id=d.lot_id,
            dut_id=d.dut_id,
            dut_serial=v.dut_serial,
            decision=d.decision,
            reason=d.reason,
            state=v.state,
            required_signatures=d.required_signatures,
            results_sha256=d.results_sha256,
            current_sha256=v.current_sha256,
            created_by_id=d.created_by_id,
            created_at=d.created_at,
            signatures=[
                SignatureOut(
                    user_id=s.user_id,
                    signer_name=s.signer_name,
                    meaning=s.meaning,
                    signed_at=s.signed_at,
                    results_sha256=s.results_sha256,
                )
                for s in v.signatures
            ],
        )


@router.get("/lots/{lot_id}/dispositions", operation_id="list_lot_dispositions")
def list_lot_dispositions(session: SessionDep, lot_id: IdPath) -> list[DispositionOut]:
    """The lot's and its DUTs' dispositions, oldest first, each with its state now
    (``stale`` once the results it covers changed)."""
    return [DispositionOut.of(v) for v in service.list_dispositions(session=session, lot_id=lot_id)]


@router.post(
    "/lots/{lot_id}/dispositions",
    operation_id="create_lot_disposition",
    status_code=status.HTTP_201_CREATED,
)
def create_lot_disposition(
    session: SessionDep,
    settings: SettingsDep,
    user: CurrentUser,
    lot_id: IdPath,
    body: DispositionCreate,
) -> DispositionOut:
    """Accept or reject the lot (or one DUT) with a reason and sign it: the password again,
    the meaning of the signature; the results it covers are hashed."""
    view = service.create_disposition(
        session=session,
        lot_id=lot_id,
        dut_id=body.dut_id,
        decision=body.decision,
        reason=body.reason,
        meaning=body.meaning,
        signer=user,
        password=body.password,
        required_signatures=settings.disposition_signatures,
        authors=service.result_authors(session=session, lot_id=lot_id, dut_id=body.dut_id),
    )
    return DispositionOut.of(view)


@router.post(
    "/dispositions/{disposition_id}/signatures",
    operation_id="sign_disposition",
    status_code=status.HTTP_201_CREATED,
)
def sign_disposition(
    session: SessionDep, user: CurrentUser, disposition_id: IdPath, body: SignatureIn
) -> DispositionOut:
    """The second signature of a disposition that needs two (another person than the first)."""
    view = service.add_signature(
        session=session,
        disposition_id=disposition_id,
        meaning=body.meaning,
        signer=user,
        password=body.password,
        authors=service.result_authors_of(session=session, disposition_id=disposition_id),
    )
    return DispositionOut.of(view)
