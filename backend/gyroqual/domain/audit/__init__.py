"""The audit trail: every change of a qualification record, who made it, when and
why, in an append-only hash chain. See :mod:`.trail` (writer), :mod:`.registry` (which
tables), :mod:`.chain` (hash), :mod:`.service` (browse, export, verify)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from sqlalchemy.orm import Session

from gyroqual.domain.audit.trail import REASON, install


@contextmanager
def because(session: Session, reason: str | None) -> Iterator[None]:
    """Changes made inside the block are recorded with ``reason`` (limit change, re-analysis,
    verdict override, deletion). Flushes on entry and exit, so only these changes take it."""
    session.flush()
    previous = session.info.get(REASON)
    session.info[REASON] = reason.strip() if reason else None
    try:
        yield
        session.flush()
    finally:
        session.info[REASON] = previous


__all__ = ["because", "install"]
