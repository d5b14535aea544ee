"""Request and response shapes of accounts, sessions and station tokens."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

from gyroqual.domain.auth.passwords import MIN_PASSWORD_LENGTH
from gyroqual.domain.auth.roles import Role
from gyroqual.domain.inputs import InputModel
from gyroqual.domain.pagination import DbId
from gyroqual.domain.timestamps import UtcDatetime

USERNAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._@-]{0,63}$"


class LoginIn(InputModel):
    username: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=1024)


class UserCreate(InputModel):
    username: str = Field(pattern=USERNAME_PATTERN, max_length=64)
    role: Role
    password: str = Field(min_length=MIN_PASSWORD_LENGTH, max_length=1024)
    full_name: str = Field(default="", max_length=200)


class UserUpdate(InputModel):
    role: Role | None = None
    full_name: str | None = Field(default=None, max_length=200)
    disabled: bool | None = Field(default=None, description="disable (ends its sessions)")


class UserOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    username: str
    full_name: str
    role: Role
    created_at: UtcDatetime
    disabled_at: UtcDatetime | None
    last_login_at: UtcDatetime | None


class MeOut(BaseModel):
    """Who is signed in, what the session allows, and its CSRF token."""

    user: UserOut
    expires_at: UtcDatetime
    csrf_token: str = Field(description="send it back in the X-CSRF-Token header")


class TokenCreate(InputModel):
    name: str = Field(min_length=1, max_length=100, description="which station or script")
    station_id: DbId | None = Field(
        default=None, description="only runs of this station may be uploaded (None: any)"
    )


class TokenOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    name: str
    prefix: str = Field(description="the token's first characters, to tell tokens apart")
    scope: str
    station_id: int | None
    created_by_id: int | None
    created_at: UtcDatetime
    revoked_at: UtcDatetime | None
    last_used_at: UtcDatetime | None


class TokenCreated(TokenOut):
    token: str = Field(description="the secret, shown this once: it is stored hashed")
