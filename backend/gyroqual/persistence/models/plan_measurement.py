"""``plan_measurements``: one measurement of a test plan: run kind and Tables 5-8 conditions."""

from __future__ import annotations

from typing import Any

from sqlalchemy import CheckConstraint, ForeignKey, Integer, String, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._types import JSONType
from gyroqual.runfiles.kinds import RunKind

_KINDS_SQL = ", ".join(f"'{k.value}'" for k in RunKind)


class PlanMeasurement(Base):
    """``conditions`` is a JSON object validated by ``runfiles.meta.conditions_adapter``."""

    __tablename__ = "plan_measurements"
    __table_args__ = (
        UniqueConstraint("plan_id", "ordinal"),
        CheckConstraint(f"kind IN ({_KINDS_SQL})", name="kind"),
        CheckConstraint("repeats >= 1", name="repeats"),
    )

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    plan_id: Mapped[int] = mapped_column(
        ForeignKey("test_plans.id", ondelete="CASCADE"), index=True
    )
    ordinal: Mapped[int] = mapped_column(Integer)
    kind: Mapped[str] = mapped_column(String(32))
    label: Mapped[str] = mapped_column(String(200), default="")
    conditions: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    repeats: Mapped[int] = mapped_column(Integer, default=1)
