"""``UtcDatetime``: a timestamp answered with its UTC offset on both backends.

PostgreSQL returns ``timestamptz`` values aware; SQLite stores them as text without an
offset and returns them naive (they are UTC: ``CURRENT_TIMESTAMP`` and the application both
write UTC). Output schemas use this type so that every API timestamp carries ``Z``/``+00:00``.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated

from pydantic import AfterValidator


def as_utc(value: datetime) -> datetime:
    """``value`` with tzinfo UTC when it is naive, else converted to UTC."""
    return value.replace(tzinfo=UTC) if value.tzinfo is None else value.astimezone(UTC)


UtcDatetime = Annotated[datetime, AfterValidator(as_utc)]
