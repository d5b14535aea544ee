"""``import_profiles``: a station's saved mapping of its own export onto the run-file columns.

``profile`` holds the fields of ``runfiles.profile.ImportProfile`` (delimiter, decimal,
renames, scale, offset, ignore) as JSON; names are unique among a station's live
(not soft-deleted) profiles.
"""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import DateTime, ForeignKey, Index, Integer, String, func, text
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base
from gyroqual.persistence.models._soft_delete import SoftDeletable
from gyroqual.persistence.models._types import JSONType


class ImportProfileRow(SoftDeletable, Base):
    __tablename__ = "import_profiles"
    # names are unique among a station's live profiles (a deleted one keeps its name)
    __table_args__ = (
        Index(
            "uq_import_profiles_station_id_name",
            "station_id",
            "name",
            unique=True,
            postgresql_where=text("deleted_at IS NULL"),
            sqlite_where=text("deleted_at IS NULL"),
        ),
    )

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
