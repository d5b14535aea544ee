"""Queries on ``users``, ``auth_sessions``, ``login_throttle`` and ``station_tokens``."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime

from sqlalchemy import select, update
from sqlalchemy.orm import Session

from gyroqual.persistence.models import AuthSession, LoginThrottle, StationToken, User
from gyroqual.persistence.repositories._paging import page


def get(session: Session, user_id: int) -> User | None:
    return session.get(User, user_id)


def by_username(session: Session, username: str) -> User | None:
    return session.scalars(select(User).where(User.username == username)).one_or_none()


def list_all(session: Session, *, limit: int = 50, offset: int = 0) -> tuple[Sequence[User], int]:
    return page(session, select(User).order_by(User.username), limit=limit, offset=offset)


def add(session: Session, row: User | AuthSession | StationToken | LoginThrottle) -> None:
    session.add(row)
    session.flush()


def session_by_secret(session: Session, secret_sha256: str) -> AuthSession | None:
    return session.scalars(
        select(AuthSession).where(AuthSession.secret_sha256 == secret_sha256)
    ).one_or_none()


def end_sessions_of(session: Session, user_id: int, now: datetime) -> None:
    session.execute(
        update(AuthSession)
        .where(AuthSession.user_id == user_id, AuthSession.ended_at.is_(None))
        .values(ended_at=now)
    )


def throttle(session: Session, username: str) -> LoginThrottle | None:
    return session.get(LoginThrottle, username)


def token_by_secret(session: Session, secret_sha256: str) -> StationToken | None:
    return session.scalars(
        select(StationToken).where(StationToken.secret_sha256 == secret_sha256)
    ).one_or_none()


def stamp_token_used(
    session: Session, secret_sha256: str, *, now: datetime, older_than: datetime
) -> None:
    """Set the live token's ``last_used_at`` to ``now`` unless it was stamped after
    ``older_than`` (then nothing is written and no row is locked)."""
    session.execute(
        update(StationToken)
        .where(
            StationToken.secret_sha256 == secret_sha256,
            StationToken.revoked_at.is_(None),
            (StationToken.last_used_at.is_(None)) | (StationToken.last_used_at < older_than),
        )
        .values(last_used_at=now)
    )


def get_token(session: Session, token_id: int) -> StationToken | None:
    return session.get(StationToken, token_id)


def list_tokens(
    session: Session, *, limit: int = 50, offset: int = 0
) -> tuple[Sequence[StationToken], int]:
    return page(session, select(StationToken).order_by(StationToken.id), limit=limit, offset=offset)
