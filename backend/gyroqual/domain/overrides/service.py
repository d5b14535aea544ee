"""Verdict overrides: a recorded decision, with its reason, that replaces one computed verdict.

A material review board sometimes decides that an item verdict the engine computed is wrong
for a reason the data cannot show (a fail caused by a fixture fault documented in an NCR, an
inconclusive item accepted on engineering judgement). A reviewer (or admin) records that
decision with a reason and the password again (as for a signature):

- an override names the *current* verdict row of (DUT, item) and never edits it; one active
  override per (DUT, item); it must decide another verdict than the computed one;
- it applies only to that verdict version: once the item is re-judged (a new result or limit
  version supersedes the row) it has ``lapsed``, and the new verdict says an earlier override
  lapsed, so the reviewer looks again;
- ``withdraw`` ends it with a reason; rows are never deleted;
- the *effective* verdict (override if active, else computed) is what the DUT verdict, the
  lot counts and final yield, the lot review, the campaign matrix and the report use; the
  computed verdict stays beside it. First-pass yield stays the computed first-attempt
  verdict: an overridden fail was not a first-pass pass.

Create and withdraw are recorded by the audit trail with their reasons. Never commits.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from typing import Literal

from sqlalchemy.orm import Session

from gyroqual.domain.audit import because
from gyroqual.domain.dispositions.service import check_password
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.verdicts import ItemVerdict
from gyroqual.persistence.models import OVERRIDE_VERDICTS, Dut, User, VerdictOverride
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import verdict_overrides as overrides_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

OverrideVerdict = Literal["pass", "marginal", "fail", "inconclusive"]
OverrideState = Literal["active", "lapsed", "withdrawn"]

#: A reason shorter than this says nothing an auditor could check (an NCR number and a word).
MIN_REASON_CHARS = 10


@dataclass(frozen=True)
class OverrideView:
    """An override and its state now (``active``, ``lapsed``: its verdict row was superseded
    by a re-judgement, ``withdrawn``)."""

    override: VerdictOverride
    state: OverrideState


def _reason(text: str | None, field: str) -> str:
    reason = (text or "").strip()
    if len(reason) < MIN_REASON_CHARS:
        raise InvalidInput(
            f"{field}: state why, in at least {MIN_REASON_CHARS} characters "
            "(e.g. the NCR number and what it found)",
            field=field,
        )
    return reason


def _dut(session: Session, dut_id: int) -> Dut:
    # (not duts.service.get_dut: that module imports the analysis, which imports this one)
    dut = duts_repo.get(session, dut_id)
    if dut is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    return dut


def _views(session: Session, rows: Sequence[VerdictOverride]) -> list[OverrideView]:
    current = {
        v.id for v in verdicts_repo.current_for_duts(session, dut_ids={r.dut_id for r in rows})
    }
    return [
        OverrideView(
            r,
            "withdrawn"
            if r.withdrawn_at is not None
            else "active"
            if r.verdict_id in current
            else "lapsed",
        )
        for r in rows
    ]


def list_overrides(*, session: Session, dut_id: int) -> list[OverrideView]:
    """Every override of a DUT, oldest first, with its state now.

    Raises
    ------
    NotFound
        No such DUT.
    """
    _dut(session, dut_id)
    return _views(session, overrides_repo.for_dut(session, dut_id=dut_id))


def overrides_of_duts(*, session: Session, dut_ids: Iterable[int]) -> list[OverrideView]:
    """Every override of the DUTs with its state (two queries), by DUT, oldest first."""
    return _views(session, overrides_repo.for_duts(session, dut_ids=dut_ids))


def active_by_item(
    *, session: Session, dut_ids: Iterable[int]
) -> dict[tuple[int, str], VerdictOverride]:
    """The active override of each (DUT id, item) of the DUTs (one query)."""
    return {(o.dut_id, o.item): o for o in overrides_repo.active_for_duts(session, dut_ids=dut_ids)}


def lapsed_by_item(views: Iterable[OverrideView]) -> dict[tuple[int, str], VerdictOverride]:
    """Per (DUT id, item) without an active override, its latest lapsed override: the item
    was re-judged since a reviewer overrode it, and should be looked at again."""
    out: dict[tuple[int, str], VerdictOverride] = {}
    active: set[tuple[int, str]] = set()
    for v in views:
        key = (v.override.dut_id, v.override.item)
        if v.state == "active":
            active.add(key)
        elif v.state == "lapsed" and (key not in out or v.override.id > out[key].id):
            out[key] = v.override
    return {k: o for k, o in out.items() if k not in active}


def describe(o: VerdictOverride) -> str:
    """``fail -> pass, overridden by <user>: <reason>``: the override beside the computed
    verdict, as the pages and the report print it."""
    return f"{o.original_verdict} -> {o.verdict}, overridden by {o.created_by_name}: {o.reason}"


def apply_overrides(
    ivs: Sequence[ItemVerdict], overrides: Mapping[str, VerdictOverride]
) -> list[ItemVerdict]:
    """The effective item verdicts: each item with an active override (by item) takes the
    override's verdict, keeping the computed one in ``computed_verdict``; the reason says
    who overrode it and why, then the computed reason.

    An override applies only to the judgement it was made on: an item whose verdict computed
    now is not the override's ``original_verdict`` (another decision rule) keeps it.
    """
    out = []
    for iv in ivs:
        o = overrides.get(iv.item)
        if o is None or o.original_verdict != iv.verdict:
            out.append(iv)
            continue
        out.append(
            replace(
                iv,
                verdict=o.verdict,  # type: ignore[arg-type]
                computed_verdict=iv.verdict,
                override_id=o.id,
                reason=f"{describe(o)} (computed: {iv.reason})",
            )
        )
    return out


def create_override(
    *,
    session: Session,
    dut_id: int,
    item: str,
    verdict: OverrideVerdict,
    reason: str,
    user: User,
    password: str,
    now: datetime | None = None,
) -> OverrideView:
    """Override the current verdict of DUT ``dut_id``'s item ``item`` (see module doc).

    Raises
    ------
    InvalidInput
        The reason is missing or too short, the verdict unknown or the computed one.
    Forbidden
        The password is not the user's.
    NotFound
        No such DUT, or no current verdict of the item.
    Conflict
        An active override of the item exists, or the item was not measured.
    """
    why = _reason(reason, "reason")
    if verdict not in OVERRIDE_VERDICTS:
        raise InvalidInput(
            f"verdict {verdict!r}: one of {', '.join(OVERRIDE_VERDICTS)}", field="verdict"
        )
    check_password(user, password)
    dut = _dut(session, dut_id)
    row = next(
        (v for v in verdicts_repo.current_for_dut(session, dut_id=dut_id) if v.item == item),
        None,
    )
    if row is None:
        raise NotFound(
            f"DUT {dut.serial_number} has no current verdict of item {item}", field="item"
        )
    if row.verdict == "not_measured":
        raise Conflict(
            f"item {item} of DUT {dut.serial_number} was not measured: measure it; no decision "
            "makes it measured",
            field="item",
        )
    active = active_by_item(session=session, dut_ids=[dut_id]).get((dut_id, item))
    if active is not None:
        raise Conflict(
            f"item {item} of DUT {dut.serial_number} has an active override ({active.id}: "
            f"{describe(active)}): withdraw it first",
            field="item",
            override_id=active.id,
        )
    if verdict == row.verdict:
        raise InvalidInput(
            f"item {item} of DUT {dut.serial_number} is computed {row.verdict} already: an "
            "override decides another verdict",
            field="verdict",
        )
    o = VerdictOverride(
        verdict_id=row.id,
        dut_id=dut_id,
        item=item,
        original_verdict=row.verdict,
        verdict=verdict,
        reason=why,
        created_by_id=user.id,
        created_by_name=user.full_name or user.username,
        created_at=now or datetime.now(UTC),
    )
    with because(session, why):
        overrides_repo.add(session, o)
    return OverrideView(o, "active")


def withdraw_override(
    *,
    session: Session,
    override_id: int,
    reason: str,
    user: User,
    now: datetime | None = None,
) -> OverrideView:
    """Withdraw override ``override_id`` with a reason: the computed verdict applies again.

    Raises
    ------
    NotFound
        No such override.
    InvalidInput
        The reason is missing or too short.
    Conflict
        It is withdrawn already.
    """
    o = overrides_repo.get(session, override_id)
    if o is None:
        raise NotFound(f"verdict override {override_id} not found", field="override_id")
    why = _reason(reason, "reason")
    if o.withdrawn_at is not None:
        raise Conflict(f"verdict override {override_id} was withdrawn already", field="override_id")
    with because(session, why):
        o.withdrawn_at = now or datetime.now(UTC)
        o.withdrawn_by_id = user.id
        o.withdrawn_by_name = user.full_name or user.username
        o.withdraw_reason = why
    return _views(session, [o])[0]
