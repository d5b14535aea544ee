"""``station_tokens``: API tokens of test stations, scoped to uploading runs.

Only the SHA-256 of the token is stored (the token is 256 random bits, so a fast hash is
enough); ``prefix`` is its first characters, shown to tell tokens apart.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import DateTime, ForeignKey, Integer, String, func
from sqlalchemy.orm import Mapped, mapped_column

from gyroqual.persistence.db import Base

#: What a station token may do; the only scope for now.
TOKEN_SCOPES = ("upload_runs",)


class StationToken(Base):
    __tablename__ = "station_tokens"

    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    name: Mapped[str] = mapped_column(String(100))
    secret_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    prefix: Mapped[str] = mapped_column(String(16))
    scope: Mapped[str] = mapped_column(String(32), default="upload_runs")
    #: None: any station; else uploads must be of this station.
    station_id: Mapped[int | None] = mapped_column(ForeignKey("stations.id"), default=None)
    created_by_id: Mapped[int | None] = mapped_column(ForeignKey("users.id"), default=None)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    revoked_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), default=None)
    last_used_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True), default=None)
