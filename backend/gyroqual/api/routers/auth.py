"""``/auth``: browser login, logout and who is signed in.

The session secret is sent in an HttpOnly, SameSite=Lax cookie (Secure with the
``cookie_secure`` setting or over https); its CSRF token in a readable cookie that the browser
app echoes in ``X-CSRF-Token``.
"""

from __future__ import annotations

from datetime import UTC

from fastapi import APIRouter, Request, Response, status
from fastapi.responses import JSONResponse

from gyroqual.api.access import (
    CSRF_COOKIE,
    PUBLIC,
    SESSION_COOKIE,
    SIGNED_IN_ANY_METHOD,
    current_auth_session,
    current_user,
)
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.problems import problem_of
from gyroqual.api.ratelimit import rate_limited
from gyroqual.domain.auth import service
from gyroqual.domain.auth.schemas import LoginIn, MeOut, UserOut
from gyroqual.domain.timestamps import as_utc
from gyroqual.persistence.models import AuthSession, User

router = APIRouter(prefix="/auth", tags=["auth"], dependencies=[SIGNED_IN_ANY_METHOD])


def _me(user: User, auth_session: AuthSession) -> MeOut:
    return MeOut(
        user=UserOut.model_validate(user),
        expires_at=auth_session.expires_at,
        csrf_token=auth_session.csrf_token,
    )


@router.post(
    "/login",
    operation_id="login",
    dependencies=[PUBLIC, rate_limited("login")],
    responses={
        401: {"description": "wrong user name or password"},
        429: {"description": "too many attempts (rate limit or lockout); see Retry-After"},
    },
)
def login(request: Request, session: SessionDep, settings: SettingsDep, body: LoginIn) -> MeOut:
    """Sign in: sets the session cookie (HttpOnly) and the CSRF cookie."""
    outcome = service.login(
        session=session, settings=settings, username=body.username, password=body.password
    )
    if outcome.signed_in is None:
        assert outcome.error is not None
        # answered, not raised: the request's unit of work commits the failure count
        return problem_of(outcome.error)  # type: ignore[return-value]
    signed = outcome.signed_in
    me = _me(signed.user, signed.auth_session)
    response = JSONResponse(me.model_dump(mode="json"))
    secure = settings.cookie_secure or request.url.scheme == "https"
    expires = as_utc(signed.auth_session.expires_at).astimezone(UTC)
    for name, value, http_only in (
        (SESSION_COOKIE, signed.secret, True),
        (CSRF_COOKIE, signed.auth_session.csrf_token, False),
    ):
        response.set_cookie(
            name,
            value,
            max_age=settings.session_max_age_s,
            expires=expires,
            path="/",
            secure=secure,
            httponly=http_only,
            samesite="lax",
        )
    return response  # type: ignore[return-value]


@router.post("/logout", operation_id="logout", status_code=status.HTTP_204_NO_CONTENT)
def logout(request: Request, session: SessionDep) -> Response:
    """End the session and clear its cookies."""
    service.end_session(session=session, auth_session=current_auth_session(request))
    response = Response(status_code=status.HTTP_204_NO_CONTENT)
    for name in (SESSION_COOKIE, CSRF_COOKIE):
        response.delete_cookie(name, path="/")
    return response


@router.get("/me", operation_id="get_me")
def me(request: Request) -> MeOut:
    """The signed-in user, when the session expires, and its CSRF token."""
    return _me(current_user(request), current_auth_session(request))
