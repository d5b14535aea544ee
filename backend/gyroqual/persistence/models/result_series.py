"""``result_series``: the plot series of one run analysis version (``analysis.results.Series``).

Stored beside the results of the same ``version`` so a figure shows the curve the verdict
used (Allan curve, Bode, sweep points, temperature loop...). ``data`` is
``Series.to_json()``: columns as lists (NaN as null), units, meta.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import DateTime, ForeignKey, Integer, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._types import JSONType


class ResultSeriesRow(Base):
    """One named series of one analysis version of a run."""

    __tablename__ = "result_series"
    __table_args__ = (UniqueConstraint("run_id", "name", "version"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(64))
    version: Mapped[int] = mapped_column(Integer, default=1)
    algorithm_version: Mapped[str] = mapped_column(String(32))
    data: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    superseded_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), nullable=True)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
