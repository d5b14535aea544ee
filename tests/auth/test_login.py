"""Browser login: Argon2id passwords, session cookie flags, expiry, CSRF, logout,
lockout after repeated failures, rate limit, and the actor put on the unit of work."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from typing import Any

from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import select, update
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.api.access import CSRF_COOKIE, CSRF_HEADER, SESSION_COOKIE
from gyroqual.domain.auth import service
from gyroqual.domain.auth.schemas import UserCreate
from gyroqual.persistence.models import AuthSession, User

PASSWORD = "a long enough password"


def _user(factory: sessionmaker[Session], username: str = "eve", role: str = "engineer") -> User:
    with factory() as s:
        user = service.create_user(
            session=s, data=UserCreate(username=username, role=role, password=PASSWORD)
        )
        s.commit()
        return user


def _login(c: TestClient, username: str = "eve", password: str = PASSWORD) -> Any:
    return c.post("/api/v1/auth/login", json={"username": username, "password": password})


def test_passwords_are_argon2id_hashes(session_factory: sessionmaker[Session]) -> None:
    user = _user(session_factory)
    assert user.password_hash.startswith("$argon2id$")
    assert PASSWORD not in user.password_hash


def test_login_sets_httponly_samesite_cookies_and_me_answers(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    r = _login(anon_client)
    assert r.status_code == 200, r.text
    cookies = r.headers.get_list("set-cookie")
    session_cookie = next(c for c in cookies if c.startswith(f"{SESSION_COOKIE}="))
    csrf_cookie = next(c for c in cookies if c.startswith(f"{CSRF_COOKIE}="))
    assert "HttpOnly" in session_cookie and "samesite=lax" in session_cookie.lower()
    assert "HttpOnly" not in csrf_cookie  # the browser app reads it
    assert "Secure" not in session_cookie  # plain http in tests, cookie_secure off
    me = anon_client.get("/api/v1/auth/me").json()
    assert (me["user"]["username"], me["user"]["role"]) == ("eve", "engineer")
    assert me["csrf_token"] == r.json()["csrf_token"]
    assert "password_hash" not in me["user"]


def test_cookie_secure_setting_marks_cookies_secure(
    app: FastAPI, session_factory: sessionmaker[Session]
) -> None:
    app.state.settings = app.state.settings.model_copy(update={"cookie_secure": True})
    _user(session_factory)
    with TestClient(app) as c:
        cookies = _login(c).headers.get_list("set-cookie")
    assert all("Secure" in c for c in cookies)


def test_wrong_password_and_unknown_user_answer_the_same_401(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    bad = _login(anon_client, password="not it at all")
    unknown = _login(anon_client, username="nobody")
    assert bad.status_code == unknown.status_code == 401
    assert bad.json()["detail"] == unknown.json()["detail"] == "wrong user name or password"
    assert SESSION_COOKIE not in bad.headers.get("set-cookie", "")


def test_state_changing_requests_need_the_csrf_header(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    token = _login(anon_client).json()["csrf_token"]
    body = {"part_number": "X1", "manufacturer": "Acme", "iec_category": 1, "output_kind": "V"}
    r = anon_client.post("/api/v1/models", json=body)
    assert r.status_code == 403 and CSRF_HEADER in r.json()["detail"]
    r = anon_client.post("/api/v1/models", json=body, headers={CSRF_HEADER: "forged"})
    assert r.status_code == 403
    r = anon_client.post("/api/v1/models", json=body, headers={CSRF_HEADER: token})
    assert r.status_code == 201, r.text
    assert anon_client.get("/api/v1/models").status_code == 200  # reading needs no token


def test_logout_ends_the_session(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    token = _login(anon_client).json()["csrf_token"]
    secret = anon_client.cookies[SESSION_COOKIE]
    r = anon_client.post("/api/v1/auth/logout", headers={CSRF_HEADER: token})
    assert r.status_code == 204
    anon_client.cookies.set(SESSION_COOKIE, secret)  # a copied cookie is dead too
    r = anon_client.get("/api/v1/auth/me")
    assert r.status_code == 401 and "sign in again" in r.json()["detail"]


def test_an_expired_session_is_refused(
    client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    assert client.get("/api/v1/lots").status_code == 200
    with session_factory() as s:
        s.execute(update(AuthSession).values(expires_at=datetime.now(UTC) - timedelta(seconds=1)))
        s.commit()
    assert client.get("/api/v1/lots").status_code == 401


def test_session_expires_after_the_configured_age(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    before = datetime.now(UTC)
    expires = datetime.fromisoformat(_login(anon_client).json()["expires_at"])
    age_s = anon_client.app.state.settings.session_max_age_s  # type: ignore[attr-defined]
    assert abs((expires - before).total_seconds() - age_s) < 60


def test_repeated_failures_lock_the_account_with_back_off(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    settings = anon_client.app.state.settings  # type: ignore[attr-defined]
    for _ in range(settings.login_max_failures):
        assert _login(anon_client, password="guess").status_code == 401
    # locked now: even the right password is refused, and the answer says for how long
    r = _login(anon_client)
    assert r.status_code == 429
    # (whole seconds left of the lock; a busy test machine may take a few of them)
    assert settings.login_lockout_s - 15 < int(r.headers["Retry-After"]) <= settings.login_lockout_s
    assert "too many failed logins" in r.json()["detail"]
    # once the lock is over, one more failure locks it twice as long
    with session_factory() as s:
        from gyroqual.persistence.models import LoginThrottle

        row = s.get(LoginThrottle, "eve")
        assert row is not None and row.failures == settings.login_max_failures
        row.locked_until = datetime.now(UTC) - timedelta(seconds=1)
        s.commit()
    assert _login(anon_client, password="guess").status_code == 401
    r = _login(anon_client)
    assert r.status_code == 429
    lockout_s = 2 * settings.login_lockout_s
    assert lockout_s - 15 < int(r.headers["Retry-After"]) <= lockout_s


def test_a_good_login_resets_the_failure_count(
    anon_client: TestClient, session_factory: sessionmaker[Session]
) -> None:
    _user(session_factory)
    settings = anon_client.app.state.settings  # type: ignore[attr-defined]
    for _ in range(settings.login_max_failures - 1):
        _login(anon_client, password="guess")
    assert _login(anon_client).status_code == 200
    for _ in range(settings.login_max_failures - 1):
        _login(anon_client, password="guess")
    assert _login(anon_client).status_code == 200


def test_login_is_rate_limited_per_client(
    app: FastAPI, session_factory: sessionmaker[Session]
) -> None:
    app.state.settings = app.state.settings.model_copy(update={"login_rate_per_min": 3})
    with TestClient(app) as c:
        answers = [_login(c, username=f"u{i}").status_code for i in range(4)]
    assert answers == [401, 401, 401, 429]


def test_disabled_user_cannot_sign_in_and_its_sessions_end(
    client: TestClient, client_as: Any, session_factory: sessionmaker[Session]
) -> None:
    op = client_as("operator")
    assert op.get("/api/v1/auth/me").status_code == 200
    with session_factory() as s:
        uid = s.scalars(select(User.id).where(User.username == "test-operator")).one()
    r = client.patch(f"/api/v1/users/{uid}", json={"disabled": True})
    assert r.status_code == 200 and r.json()["disabled_at"] is not None
    assert op.get("/api/v1/auth/me").status_code == 401


def test_the_signed_in_user_is_the_actor_of_the_unit_of_work(client_as: Any) -> None:
    """The audit trail reads ``actor_of(session)`` in a flush listener: it sees the user."""
    from sqlalchemy import event

    from gyroqual.domain.actor import actor_of

    actors = []

    def grab(session: Session, _ctx: Any, _instances: Any) -> None:
        actors.append(actor_of(session))

    event.listen(Session, "before_flush", grab)
    try:
        eng = client_as("engineer")
        body = {"part_number": "X2", "manufacturer": "Acme", "iec_category": 1, "output_kind": "V"}
        assert eng.post("/api/v1/models", json=body).status_code == 201
    finally:
        event.remove(Session, "before_flush", grab)
    assert any((a.kind, a.name, a.role) == ("user", "test-engineer", "engineer") for a in actors), (
        actors
    )
