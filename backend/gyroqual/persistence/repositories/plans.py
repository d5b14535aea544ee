"""Queries on ``test_plans`` and ``plan_measurements``."""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from sqlalchemy import func, select
from sqlalchemy.orm import Session, selectinload

from gyroqual.persistence.models import PlanMeasurement, TestPlan
from gyroqual.persistence.repositories._paging import page


def get(session: Session, plan_id: int, *, with_measurements: bool = True) -> TestPlan | None:
    stmt = select(TestPlan).where(TestPlan.id == plan_id)
    if with_measurements:
        stmt = stmt.options(selectinload(TestPlan.measurements))
    return session.scalars(stmt).one_or_none()


def get_many(session: Session, ids: Iterable[int]) -> Sequence[TestPlan]:
    """Plans by id, without their measurements."""
    wanted = sorted(set(ids))
    if not wanted:
        return []
    return session.scalars(select(TestPlan).where(TestPlan.id.in_(wanted))).all()


def list_all(
    session: Session,
    *,
    model_id: int | None = None,
    include_deleted: bool = False,
    limit: int = 50,
    offset: int = 0,
) -> tuple[Sequence[TestPlan], int]:
    """A page of plans (soft-deleted ones only with ``include_deleted``)."""
    stmt = select(TestPlan).options(selectinload(TestPlan.measurements))
    if not include_deleted:
        stmt = stmt.where(TestPlan.deleted_at.is_(None))
    if model_id is not None:
        stmt = stmt.where(TestPlan.model_id == model_id)
    stmt = stmt.order_by(TestPlan.model_id, TestPlan.name, TestPlan.version, TestPlan.id)
    return page(session, stmt, limit=limit, offset=offset)


def latest_version(session: Session, *, model_id: int, name: str) -> int:
    """The highest version of plan ``name`` for the model, 0 when there is none."""
    stmt = select(func.max(TestPlan.version)).where(
        TestPlan.model_id == model_id, TestPlan.name == name
    )
    return int(session.scalar(stmt) or 0)


def find_latest(session: Session, *, model_id: int, name: str) -> TestPlan | None:
    stmt = (
        select(TestPlan)
        .where(TestPlan.model_id == model_id, TestPlan.name == name)
        .options(selectinload(TestPlan.measurements))
        .order_by(TestPlan.version.desc())
        .limit(1)
    )
    return session.scalars(stmt).first()


def get_measurement(session: Session, measurement_id: int) -> PlanMeasurement | None:
    return session.get(PlanMeasurement, measurement_id)


def measurements_of_kind(session: Session, *, plan_id: int, kind: str) -> Sequence[PlanMeasurement]:
    stmt = select(PlanMeasurement).where(
        PlanMeasurement.plan_id == plan_id, PlanMeasurement.kind == kind
    )
    return session.scalars(stmt.order_by(PlanMeasurement.ordinal)).all()


def add(session: Session, plan: TestPlan) -> TestPlan:
    session.add(plan)
    session.flush()
    return plan
