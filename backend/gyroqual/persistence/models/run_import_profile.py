"""``import_profiles``: a station's saved mapping of its own export onto the run-file columns.

``profile`` holds the fields of ``runfiles.profile.ImportProfile`` (delimiter, decimal,
renames, scale, offset, ignore) as JSON; names are unique per station.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import DateTime, ForeignKey, Integer, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._types import JSONType


class ImportProfileRow(Base):
    __tablename__ = "import_profiles"
    __table_args__ = (UniqueConstraint("station_id", "name"),)

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    station_id: Mapped[int] = mapped_column(
        ForeignKey("stations.id", ondelete="CASCADE"), index=True
    )
    name: Mapped[str] = mapped_column(String(100))
    profile: Mapped[dict[str, Any]] = mapped_column(JSONType, default=dict)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), server_default=func.now(), onupdate=func.now()
    )
