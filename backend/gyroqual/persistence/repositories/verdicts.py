"""Queries on ``verdicts`` (versioned: the current verdict of a DUT item has
``superseded_at`` NULL)."""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime

from sqlalchemy import and_, case, exists, false, func, not_, or_, select
from sqlalchemy.orm import Session

from gyroqual.persistence.models import Dut, ResultRow, Run, VerdictOverride, VerdictRow
from gyroqual.persistence.repositories._versioned import supersede_rows


def current_for_dut(session: Session, *, dut_id: int) -> Sequence[VerdictRow]:
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id, VerdictRow.superseded_at.is_(None))
        .order_by(VerdictRow.item, VerdictRow.id)
    )
    return session.scalars(stmt).all()


def current_for_duts(session: Session, *, dut_ids: Iterable[int]) -> Sequence[VerdictRow]:
    ids = list(dut_ids)
    if not ids:
        return []
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id.in_(ids), VerdictRow.superseded_at.is_(None))
        .order_by(VerdictRow.dut_id, VerdictRow.item)
    )
    return session.scalars(stmt).all()


def history_for_dut(session: Session, *, dut_id: int) -> Sequence[VerdictRow]:
    """Every verdict of a DUT, current and superseded, by item, oldest first."""
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id)
        .order_by(VerdictRow.item, VerdictRow.id)
    )
    return session.scalars(stmt).all()


def history_for_item(session: Session, *, dut_id: int, item: str) -> Sequence[VerdictRow]:
    """Every verdict of one DUT item, oldest first."""
    stmt = (
        select(VerdictRow)
        .where(VerdictRow.dut_id == dut_id, VerdictRow.item == item)
        .order_by(VerdictRow.id)
    )
    return session.scalars(stmt).all()


def supersede(session: Session, *, ids: Iterable[int], at: datetime) -> int:
    """Stamp ``superseded_at`` on the rows ``ids``; the number of rows stamped."""
    return supersede_rows(session, VerdictRow, ids=ids, at=at)


def add_all(session: Session, rows: Sequence[VerdictRow]) -> Sequence[VerdictRow]:
    session.add_all(rows)
    session.flush()
    return rows


def current_with_results(
    session: Session, *, dut_ids: Iterable[int]
) -> Sequence[tuple[VerdictRow, ResultRow | None]]:
    """The current verdicts of the DUTs, each with the result version it judged (one query)."""
    ids = sorted(set(dut_ids))
    if not ids:
        return []
    stmt = (
        select(VerdictRow, ResultRow)
        .outerjoin(ResultRow, ResultRow.id == VerdictRow.result_id)
        .where(VerdictRow.dut_id.in_(ids), VerdictRow.superseded_at.is_(None))
        .order_by(VerdictRow.dut_id, VerdictRow.item)
    )
    return [(v, r) for v, r in session.execute(stmt).all()]


@dataclass(frozen=True)
class DutTally:
    """What the current verdicts of one DUT say, counted (see :func:`dut_tallies`)."""

    lot_id: int
    dut_id: int
    golden: bool
    n_fail: int
    """Items whose current verdict is fail."""
    n_mandatory_ok: int
    """Mandatory items whose current verdict is pass or marginal."""
    n_other_inconclusive: int
    """Items that are not mandatory and whose current verdict is inconclusive."""
    retested: bool
    """The DUT has a run of attempt 2 or more."""
    n_overridden: int = 0
    """Items whose current verdict has an active override (the counts above count the
    override's verdict, the effective one)."""


def dut_tallies(
    session: Session, *, lot_ids: Iterable[int], mandatory: Mapping[int, Collection[str]]
) -> Sequence[DutTally]:
    """Per DUT of the lots, its current effective verdicts (an active override's verdict,
    else the stored one) counted in one grouped query.

    ``mandatory`` maps a model id to its category's mandatory item codes.
    """
    ids = sorted(set(lot_ids))
    if not ids:
        return []
    terms = [
        and_(Dut.model_id == model_id, VerdictRow.item.in_(sorted(codes)))
        for model_id, codes in sorted(mandatory.items())
        if codes
    ]
    is_mandatory = or_(*terms) if terms else false()
    retested = exists().where(Run.dut_id == Dut.id, Run.attempt > 1)
    verdict = func.coalesce(VerdictOverride.verdict, VerdictRow.verdict)
    stmt = (
        select(
            Dut.lot_id,
            Dut.id,
            Dut.golden,
            func.count(case((verdict == "fail", 1))),
            func.count(case((and_(verdict.in_(("pass", "marginal")), is_mandatory), 1))),
            func.count(case((and_(verdict == "inconclusive", not_(is_mandatory)), 1))),
            retested,
            func.count(VerdictOverride.id),
        )
        .outerjoin(
            VerdictRow, and_(VerdictRow.dut_id == Dut.id, VerdictRow.superseded_at.is_(None))
        )
        .outerjoin(
            VerdictOverride,
            and_(
                VerdictOverride.verdict_id == VerdictRow.id, VerdictOverride.withdrawn_at.is_(None)
            ),
        )
        .where(Dut.lot_id.in_(ids))
        .group_by(Dut.lot_id, Dut.id, Dut.golden)
        .order_by(Dut.lot_id, Dut.id)
    )
    return [
        DutTally(
            int(r[0] or 0),
            int(r[1]),
            bool(r[2]),
            int(r[3]),
            int(r[4]),
            int(r[5]),
            bool(r[6]),
            int(r[7]),
        )
        for r in session.execute(stmt).all()
    ]
