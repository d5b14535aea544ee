"""Lot and DUT dispositions with electronic signature.

A reviewer accepts or rejects a lot, or one DUT of it, with a reason; signing asks for the
reviewer's password again and records the signer's name, the meaning of the signature
(``reviewed`` or ``approved``), the time and the SHA-256 of the results it covers
(:func:`covered_results_sha256`: every current result and verdict of the DUTs covered).

- A disposition is never edited: there is no update; it only takes signatures until it has
  its ``required_signatures`` (the setting ``GYROQUAL_DISPOSITION_SIGNATURES``, 1 or 2),
  then it is ``signed`` and takes none.
- New results (a re-analysis, a new attempt, a re-judged verdict) change the hash: the
  disposition is then ``stale`` and takes no more signatures; a new disposition is signed.
- Four eyes: a user who uploaded or re-analysed a run whose results the disposition covers
  (``authors``, read from the audit trail by the caller) may not sign it, and one user signs
  a disposition once.

Services never commit (the request does).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Literal

from sqlalchemy.orm import Session

from gyroqual.domain.audit.service import record_anchor
from gyroqual.domain.auth.passwords import verify_password
from gyroqual.domain.errors import Conflict, Forbidden, InvalidInput, NotFound
from gyroqual.domain.lots.lookup import existing_lot
from gyroqual.persistence.models import Disposition, DispositionSignature, Dut, User
from gyroqual.persistence.repositories import dispositions as dispositions_repo
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import verdict_overrides as overrides_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

Decision = Literal["accept", "reject"]
Meaning = Literal["reviewed", "approved"]
DispositionState = Literal["awaiting_signature", "signed", "stale"]


@dataclass(frozen=True)
class DispositionView:
    """A disposition, its signatures and its state now."""

    disposition: Disposition
    dut_serial: str | None
    signatures: tuple[DispositionSignature, ...]
    current_sha256: str

    @property
    def stale(self) -> bool:
        return self.current_sha256 != self.disposition.results_sha256

    @property
    def state(self) -> DispositionState:
        if self.stale:
            return "stale"
        if len(self.signatures) >= self.disposition.required_signatures:
            return "signed"
        return "awaiting_signature"


def _covered_duts(session: Session, lot_id: int, dut_id: int | None) -> list[Dut]:
    if dut_id is not None:
        dut = duts_repo.get(session, dut_id)
        if dut is None or dut.lot_id != lot_id:
            raise NotFound(f"lot {lot_id} has no DUT {dut_id}", field="dut_id")
        return [dut]
    duts, _ = duts_repo.list_all(session, lot_id=lot_id, limit=100_000)
    return list(duts)


def covered_results_sha256(*, session: Session, lot_id: int, dut_id: int | None = None) -> str:
    """SHA-256 of the current results and verdicts of the DUTs a disposition covers (the lot's
    or one DUT): id, version, value, uncertainty and status of each result, id, item, verdict
    and limit version of each verdict, and (for a DUT that has any) id, verdict row and verdict
    of each active verdict override, as UTF-8 JSON with sorted keys and no spaces. An override
    made or withdrawn after signing therefore makes the disposition stale."""
    covered = []
    duts = sorted(_covered_duts(session, lot_id, dut_id), key=lambda d: d.id)
    overrides: dict[int, list[list[object]]] = {}
    for o in overrides_repo.active_for_duts(session, dut_ids=[d.id for d in duts]):
        overrides.setdefault(o.dut_id, []).append([o.id, o.item, o.verdict_id, o.verdict])
    for dut in duts:
        results = [
            [
                r.id,
                r.run_id,
                r.key,
                r.qualifier,
                r.version,
                r.value,
                r.unit,
                r.uncertainty,
                r.status,
            ]
            for r in sorted(
                results_repo.current_for_dut(session, dut_id=dut.id), key=lambda r: r.id
            )
        ]
        verdicts = [
            [v.id, v.item, v.verdict, v.result_id, v.limit_id, v.limit_version, v.decision_rule]
            for v in sorted(
                verdicts_repo.current_for_dut(session, dut_id=dut.id), key=lambda v: v.id
            )
        ]
        entry: dict[str, object] = {"dut_id": dut.id, "results": results, "verdicts": verdicts}
        if dut.id in overrides:  # absent without overrides: earlier signatures keep their hash
            entry["overrides"] = sorted(overrides[dut.id])
        covered.append(entry)
    text = json.dumps(covered, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def check_password(user: User, password: str) -> None:
    """The password re-entered for a signature (a disposition, a verdict override) is the
    user's own.

    Raises
    ------
    Forbidden
        It is not (``field`` ``password``).
    """
    if not verify_password(user.password_hash, password):
        raise Forbidden("the password is not the signer's: a signature needs it", field="password")


def _check_signer(user: User, password: str, authors: Iterable[int]) -> None:
    check_password(user, password)
    if user.id in set(authors):
        raise Forbidden(
            f"{user.username} uploaded or re-analysed a run whose results this disposition "
            "covers and may not sign it (four eyes)",
            field="password",
        )


def _sign(
    session: Session, d: Disposition, user: User, meaning: Meaning, sha256: str, at: datetime
) -> None:
    signature = DispositionSignature(
        disposition_id=d.id,
        user_id=user.id,
        signer_name=user.full_name or user.username,
        meaning=meaning,
        results_sha256=sha256,
        signed_at=at,
    )
    dispositions_repo.add(session, signature)
    # the audit chain's head as the signer saw it: a later cut or re-chain is seen against it
    record_anchor(session=session, kind="disposition_signature", record_id=signature.id)


def _view(session: Session, d: Disposition, current: str | None = None) -> DispositionView:
    sigs = dispositions_repo.signatures_of(session, d.id)
    dut = duts_repo.get(session, d.dut_id) if d.dut_id is not None else None
    return DispositionView(
        disposition=d,
        dut_serial=dut.serial_number if dut else None,
        signatures=tuple(sigs),
        current_sha256=current
        or covered_results_sha256(session=session, lot_id=d.lot_id, dut_id=d.dut_id),
    )


def create_disposition(
    *,
    session: Session,
    lot_id: int,
    dut_id: int | None,
    decision: Decision,
    reason: str,
    meaning: Meaning,
    signer: User,
    password: str,
    required_signatures: int,
    authors: Iterable[int] = (),
    now: datetime | None = None,
) -> DispositionView:
    """Accept or reject lot ``lot_id`` (or its DUT ``dut_id``) and sign it at once.

    Raises
    ------
    NotFound
        No such lot, or the DUT is not of it.
    InvalidInput
        An empty reason.
    Forbidden
        A wrong password, or the signer is an author of the covered results (four eyes).
    """
    existing_lot(session, lot_id)
    if not reason.strip():
        raise InvalidInput("a disposition states its reason", field="reason")
    _check_signer(signer, password, authors)
    sha = covered_results_sha256(session=session, lot_id=lot_id, dut_id=dut_id)
    at = now or datetime.now(UTC)
    d = Disposition(
        lot_id=lot_id,
        dut_id=dut_id,
        decision=decision,
        reason=reason.strip(),
        results_sha256=sha,
        required_signatures=required_signatures,
        created_by_id=signer.id,
        created_at=at,
    )
    dispositions_repo.add(session, d)
    _sign(session, d, signer, meaning, sha, at)
    return _view(session, d, sha)


def add_signature(
    *,
    session: Session,
    disposition_id: int,
    meaning: Meaning,
    signer: User,
    password: str,
    authors: Iterable[int] = (),
    now: datetime | None = None,
) -> DispositionView:
    """The next signature of a disposition that needs two.

    Raises
    ------
    NotFound
        No such disposition.
    Conflict
        It is signed already, stale (the results changed since), or this user signed it.
    Forbidden
        A wrong password, or the signer is an author of the covered results (four eyes).
    """
    d = dispositions_repo.get(session, disposition_id)
    if d is None:
        raise NotFound(f"disposition {disposition_id} not found", field="disposition_id")
    view = _view(session, d)
    if view.state == "stale":
        raise Conflict(
            f"disposition {d.id} is stale: the results changed since it was signed; "
            "sign a new disposition",
            field="disposition_id",
        )
    if view.state == "signed":
        raise Conflict(f"disposition {d.id} is signed and cannot change", field="disposition_id")
    if any(s.user_id == signer.id for s in view.signatures):
        raise Conflict(
            f"{signer.username} signed disposition {d.id} already: the second signature is "
            "another person's (four eyes)",
            field="disposition_id",
        )
    _check_signer(signer, password, authors)
    _sign(session, d, signer, meaning, view.current_sha256, now or datetime.now(UTC))
    return _view(session, d, view.current_sha256)


def list_dispositions(*, session: Session, lot_id: int) -> list[DispositionView]:
    """The dispositions of a lot (and its DUTs), oldest first, with their state now.

    Raises
    ------
    NotFound
        No such lot.
    """
    existing_lot(session, lot_id)
    return [_view(session, d) for d in dispositions_repo.for_lot(session, lot_id)]


def covered_run_ids(*, session: Session, lot_id: int, dut_id: int | None = None) -> set[int]:
    """Every run of the DUTs a disposition of the lot (or DUT) covers: whoever uploaded or
    re-analysed any of them is an author of the results judged."""
    return {
        r.id
        for dut in _covered_duts(session, lot_id, dut_id)
        for r in runs_repo.list_runs(session, dut_id=dut.id, limit=100_000)[0]
    }


def result_authors(*, session: Session, lot_id: int, dut_id: int | None = None) -> set[int]:
    """The users who uploaded or re-analysed a run whose results a disposition of the lot
    (or DUT) covers: they may not sign it (four eyes)."""
    runs = covered_run_ids(session=session, lot_id=lot_id, dut_id=dut_id)
    return dispositions_repo.run_authors(session, runs)


def result_authors_of(*, session: Session, disposition_id: int) -> set[int]:
    """:func:`result_authors` of an existing disposition (none when it does not exist)."""
    d = dispositions_repo.get(session, disposition_id)
    if d is None:
        return set()
    return result_authors(session=session, lot_id=d.lot_id, dut_id=d.dut_id)
