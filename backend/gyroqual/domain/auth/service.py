"""Accounts, browser sessions and station tokens.

Secrets (session cookies, station tokens) are 256 random bits; only their SHA-256 is stored.
Passwords are Argon2id. Failed logins of a user name are counted in ``login_throttle``: from
``login_max_failures`` in a row the name is locked for ``login_lockout_s``, doubled with each
further failure (at most a day), and a good password is refused while it is locked.
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from sqlalchemy.orm import Session

from gyroqual.domain.auth.passwords import (
    dummy_hash,
    hash_password,
    needs_rehash,
    verify_password,
)
from gyroqual.domain.auth.roles import ALL_ROLES, Role
from gyroqual.domain.auth.schemas import TokenCreate, UserCreate, UserUpdate
from gyroqual.domain.errors import (
    Conflict,
    DomainError,
    InvalidInput,
    NotFound,
    TooManyRequests,
    Unauthorized,
)
from gyroqual.domain.timestamps import as_utc
from gyroqual.persistence.models import AuthSession, LoginThrottle, StationToken, User
from gyroqual.persistence.repositories import stations as stations_repo
from gyroqual.persistence.repositories import users as users_repo
from gyroqual.settings import Settings

TOKEN_PREFIX = "gqs_"
MAX_LOCKOUT_S = 24 * 3600
BAD_LOGIN = "wrong user name or password"


def _now() -> datetime:
    return datetime.now(UTC)


def _sha256(secret: str) -> str:
    return hashlib.sha256(secret.encode()).hexdigest()


# --- accounts ---------------------------------------------------------------------------


def create_user(*, session: Session, data: UserCreate) -> User:
    """A new account; the password is stored as its Argon2id hash only."""
    if data.role not in ALL_ROLES:
        raise InvalidInput(f"unknown role {data.role!r}", field="role")
    if users_repo.by_username(session, data.username):
        raise Conflict(f"user {data.username!r} exists already", field="username")
    user = User(
        username=data.username,
        role=data.role,
        full_name=data.full_name,
        password_hash=hash_password(data.password),
    )
    users_repo.add(session, user)
    return user


def get_user(*, session: Session, user_id: int) -> User:
    user = users_repo.get(session, user_id)
    if user is None:
        raise NotFound(f"user {user_id} not found", field="user_id")
    return user


def list_users(*, session: Session, limit: int, offset: int) -> tuple[Sequence[User], int]:
    return users_repo.list_all(session, limit=limit, offset=offset)


def update_user(*, session: Session, user_id: int, data: UserUpdate, by: User | None) -> User:
    """Change a user's role or name, or disable it (which ends its sessions)."""
    user = get_user(session=session, user_id=user_id)
    if by is not None and by.id == user.id and (data.disabled or data.role not in (None, by.role)):
        raise InvalidInput("an admin cannot disable or demote itself", field="role")
    if data.role is not None:
        user.role = data.role
    if data.full_name is not None:
        user.full_name = data.full_name
    if data.disabled is not None:
        now = _now()
        user.disabled_at = now if data.disabled else None
        if data.disabled:
            users_repo.end_sessions_of(session, user.id, now)
    session.flush()
    return user


# --- login and sessions -----------------------------------------------------------------


@dataclass(frozen=True)
class SignedIn:
    """A new browser session: ``secret`` goes in the session cookie, never stored."""

    user: User
    auth_session: AuthSession
    secret: str


@dataclass(frozen=True)
class LoginOutcome:
    """Either ``signed_in`` or ``error``; the failure count is recorded in both cases, so
    the caller commits a failed login too (and answers ``error``)."""

    signed_in: SignedIn | None = None
    error: DomainError | None = None


def login(
    *,
    session: Session,
    settings: Settings,
    username: str,
    password: str,
    now: datetime | None = None,
) -> LoginOutcome:
    """Check a user name and password, with back-off: see the module docstring."""
    now = now or _now()
    throttle = users_repo.throttle(session, username)
    if throttle is not None and throttle.locked_until is not None:
        locked_until = as_utc(throttle.locked_until)
        if locked_until > now:
            wait_s = int((locked_until - now).total_seconds()) + 1
            return LoginOutcome(
                error=TooManyRequests(
                    f"too many failed logins for {username!r}: try again in {wait_s} s",
                    retry_after_s=wait_s,
                    field="username",
                )
            )
    user = users_repo.by_username(session, username)
    good = verify_password(user.password_hash if user else dummy_hash(), password)
    if user is None or not good or user.disabled_at is not None:
        _record_failure(session, settings, username, throttle, now)
        return LoginOutcome(error=Unauthorized(BAD_LOGIN, field="password"))
    if throttle is not None:
        throttle.failures = 0
        throttle.locked_until = None
    if needs_rehash(user.password_hash):
        user.password_hash = hash_password(password)
    user.last_login_at = now
    return LoginOutcome(signed_in=start_session(session=session, settings=settings, user=user))


def _record_failure(
    session: Session,
    settings: Settings,
    username: str,
    throttle: LoginThrottle | None,
    now: datetime,
) -> None:
    if throttle is None:
        throttle = LoginThrottle(username=username[:64], failures=0)
        users_repo.add(session, throttle)
    throttle.failures += 1
    over = throttle.failures - settings.login_max_failures
    if over >= 0:
        lock_s = min(settings.login_lockout_s * 2 ** min(over, 20), MAX_LOCKOUT_S)
        throttle.locked_until = now + timedelta(seconds=lock_s)
    session.flush()


def start_session(
    *, session: Session, settings: Settings, user: User, now: datetime | None = None
) -> SignedIn:
    """A new server-side session of ``user``, expiring ``session_max_age_s`` from now."""
    now = now or _now()
    secret = secrets.token_urlsafe(32)
    row = AuthSession(
        secret_sha256=_sha256(secret),
        user_id=user.id,
        csrf_token=secrets.token_urlsafe(32),
        expires_at=now + timedelta(seconds=settings.session_max_age_s),
    )
    users_repo.add(session, row)
    return SignedIn(user, row, secret)


def resolve_session(
    *, session: Session, secret: str, now: datetime | None = None
) -> tuple[User, AuthSession] | None:
    """The user and session of a cookie ``secret``; None if unknown, ended or expired, or
    if the user is disabled."""
    row = users_repo.session_by_secret(session, _sha256(secret))
    if row is None or row.ended_at is not None or as_utc(row.expires_at) <= (now or _now()):
        return None
    user = users_repo.get(session, row.user_id)
    if user is None or user.disabled_at is not None:
        return None
    return user, row


def end_session(*, session: Session, auth_session: AuthSession) -> None:
    auth_session.ended_at = _now()
    session.flush()


def csrf_matches(auth_session: AuthSession, presented: str | None) -> bool:
    return presented is not None and hmac.compare_digest(auth_session.csrf_token, presented)


# --- station tokens ---------------------------------------------------------------------


def create_token(
    *, session: Session, data: TokenCreate, created_by: User | None
) -> tuple[StationToken, str]:
    """A new station token and its secret (to be shown once; only its hash is stored)."""
    if data.station_id is not None and stations_repo.get(session, data.station_id) is None:
        raise InvalidInput(f"station {data.station_id} not found", field="station_id")
    secret = TOKEN_PREFIX + secrets.token_urlsafe(32)
    row = StationToken(
        name=data.name,
        secret_sha256=_sha256(secret),
        prefix=secret[:12],
        scope="upload_runs",
        station_id=data.station_id,
        created_by_id=created_by.id if created_by else None,
    )
    users_repo.add(session, row)
    return row, secret


def list_tokens(*, session: Session, limit: int, offset: int) -> tuple[Sequence[StationToken], int]:
    return users_repo.list_tokens(session, limit=limit, offset=offset)


def revoke_token(*, session: Session, token_id: int) -> StationToken:
    row = users_repo.get_token(session, token_id)
    if row is None:
        raise NotFound(f"token {token_id} not found", field="token_id")
    if row.revoked_at is None:
        row.revoked_at = _now()
        session.flush()
    return row


#: ``last_used_at`` of a station token is stamped at most this often (seconds).
TOKEN_STAMP_EVERY_S = 60


def resolve_token(*, session: Session, secret: str) -> StationToken:
    """The live token of a Bearer ``secret``; else Unauthorized. Reads only: the last-use
    stamp is :func:`stamp_token_use`, in a transaction of its own."""
    row = users_repo.token_by_secret(session, _sha256(secret))
    if row is None or row.revoked_at is not None:
        raise Unauthorized("unknown or revoked station token", field="Authorization")
    return row


def stamp_token_use(*, session: Session, secret: str, now: datetime | None = None) -> None:
    """Stamp the token's ``last_used_at`` unless it was stamped in the last
    :data:`TOKEN_STAMP_EVERY_S` seconds. The caller commits it on its own, at once: a stamp
    inside a request's transaction would lock the token's row until the request ends, and
    every other upload with the token would wait for it."""
    now = now or _now()
    users_repo.stamp_token_used(
        session,
        _sha256(secret),
        now=now,
        older_than=now - timedelta(seconds=TOKEN_STAMP_EVERY_S),
    )


def role_of(user: User) -> Role:
    return user.role  # type: ignore[return-value]
