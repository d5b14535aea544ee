"""Who may call which route: authentication, roles and CSRF.

Every router declares its default with ``dependencies=[router_access(write=...)]``: reading
(GET, HEAD, OPTIONS) is open to every signed-in role, the auditor included, and changing to
the roles named (admin always among them). A route that needs something else says so with
``dependencies=[allow(...)]`` or ``dependencies=[PUBLIC]``. The API router itself carries
:data:`DEFAULT_ACCESS` (read: signed in, write: admin), so a route added later without a
declaration of its own is still covered. Of the :class:`Access` dependencies of a route the
last (the most specific) decides; the others step aside.

Credentials: the session cookie of a browser login, or ``Authorization: Bearer <token>`` of a
station token on the routes that accept one (uploading runs). A state-changing request with
the session cookie must echo the session's CSRF token in ``X-CSRF-Token`` (the token is also
in the readable ``gyroqual_csrf`` cookie and in ``GET /auth/me``). The authenticated user or
token is put on the request's unit of work with :func:`gyroqual.domain.actor.act_as`, so the
audit trail records who acted.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Annotated, Any

import fastapi.routing
from fastapi import Depends, Request
from fastapi.params import Depends as DependsParam
from fastapi.routing import APIRoute

from gyroqual.api.deps import SessionDep
from gyroqual.domain.actor import Actor, act_as
from gyroqual.domain.auth import service
from gyroqual.domain.auth.roles import ALL_ROLES, SIGNED_IN, Role, roles
from gyroqual.domain.errors import Forbidden, Unauthorized
from gyroqual.persistence.db import unit_of_work
from gyroqual.persistence.models import AuthSession, StationToken, User

SESSION_COOKIE = "gyroqual_session"
CSRF_COOKIE = "gyroqual_csrf"
CSRF_HEADER = "X-CSRF-Token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


@dataclass(frozen=True, eq=False)
class Access:
    """The roles that may read (safe methods) and write (the others) a route.

    ``None`` is public (no credentials needed); ``station_token`` lets a station token in.
    ``fallback`` (the API router's default) decides for routes that declare nothing.
    """

    read: frozenset[Role] | None
    write: frozenset[Role] | None
    station_token: bool = False
    fallback: bool = False

    def allowed(self, method: str) -> frozenset[Role] | None:
        return self.read if method.upper() in SAFE_METHODS else self.write

    def __call__(self, request: Request, session: SessionDep) -> None:
        decider = effective_access(request.scope.get("route"))
        if decider is None and self.fallback:
            decider = self
        if decider is not self:
            return  # a more specific declaration decides
        allowed = self.allowed(request.method)
        if allowed is None:
            return
        authorization = request.headers.get("authorization", "")
        if authorization[:7].lower() == "bearer ":
            self._token(request, session, authorization[7:].strip())
            return
        user, auth_session = _signed_in(request, session)
        if user.role not in allowed:
            raise Forbidden(
                f"the {user.role} role may not {request.method} this route; it needs "
                f"{' or '.join(r for r in ALL_ROLES if r in allowed)}",
                role=user.role,
            )
        if request.method.upper() not in SAFE_METHODS and not service.csrf_matches(
            auth_session, request.headers.get(CSRF_HEADER)
        ):
            raise Forbidden(
                f"missing or wrong {CSRF_HEADER} header (the value of the {CSRF_COOKIE} cookie)",
                field=CSRF_HEADER,
            )
        act_as(session, Actor("user", user.id, user.username, user.role))

    def _token(self, request: Request, session: SessionDep, secret: str) -> None:
        if not self.station_token:
            raise Forbidden(
                "a station token may only upload runs; sign in for anything else",
                field="Authorization",
            )
        # the last-use stamp commits at once, before the request's transaction begins
        with unit_of_work(request.app.state.session_factory) as stamping:
            service.stamp_token_use(session=stamping, secret=secret)
        token = service.resolve_token(session=session, secret=secret)
        request.state.station_token = token
        act_as(session, Actor("token", token.id, token.name, "station"))


def _signed_in(request: Request, session: SessionDep) -> tuple[User, AuthSession]:
    secret = request.cookies.get(SESSION_COOKIE)
    if not secret:
        raise Unauthorized("sign in first (POST /api/v1/auth/login)")
    found = service.resolve_session(session=session, secret=secret)
    if found is None:
        raise Unauthorized("the session has expired or ended: sign in again")
    request.state.user, request.state.auth_session = found
    return found


def effective_access(route: Any) -> Access | None:
    """The last :class:`Access` among the route's dependencies (router's, then its own)."""
    found = None
    for dep in getattr(route, "dependencies", ()):
        if isinstance(dep, DependsParam) and isinstance(dep.dependency, Access):
            found = dep.dependency
    return found


def router_access(*, write: Iterable[Role] | Role) -> DependsParam:
    """A router's default: every signed-in role reads, ``write`` (and admin) change."""
    named = (write,) if isinstance(write, str) else tuple(write)
    return Depends(Access(read=SIGNED_IN, write=roles(*named)))  # type: ignore[arg-type]


def allow(*named: Role, station_token: bool = False) -> DependsParam:
    """A route of its own: only ``named`` (and admin), whatever the method."""
    who = roles(*named)
    return Depends(Access(read=who, write=who, station_token=station_token))


#: No credentials needed (health, login).
PUBLIC = Depends(Access(read=None, write=None))
#: Any signed-in role, whatever the method (logout, the caller's own session).
SIGNED_IN_ANY_METHOD = Depends(Access(read=SIGNED_IN, write=SIGNED_IN))
#: The API router's default for routes of a router that declares none.
DEFAULT_ACCESS = Depends(Access(read=SIGNED_IN, write=roles(), fallback=True))


def current_user(request: Request) -> User:
    """The signed-in user (after the route's Access check)."""
    user = getattr(request.state, "user", None)
    if user is None:
        raise Unauthorized("sign in first (POST /api/v1/auth/login)")
    return user  # type: ignore[no-any-return]


def current_auth_session(request: Request) -> AuthSession:
    current_user(request)
    return request.state.auth_session  # type: ignore[no-any-return]


def station_token_of(request: Request) -> StationToken | None:
    """The station token of the request, if it came with one."""
    return getattr(request.state, "station_token", None)


CurrentUser = Annotated[User, Depends(current_user)]


def _api_routes(routes: Sequence[Any]) -> Iterator[Any]:
    """Every FastAPI route with its dependencies as they apply, those of the routers that
    include it first (FastAPI >= 0.16x keeps included routers whole; earlier ones copy
    each route with the combined dependencies)."""
    iter_contexts = getattr(fastapi.routing, "iter_route_contexts", None)
    for route in iter_contexts(routes) if iter_contexts else routes:
        if isinstance(getattr(route, "original_route", route), APIRoute):
            yield route


def access_rows(routes: Sequence[Any]) -> list[tuple[str, str, Access | None]]:
    """(method, path, access) of every API route in the schema, by path then method."""
    rows = []
    for route in _api_routes(routes):
        if not route.include_in_schema:
            continue
        for method in sorted(route.methods or ()):
            rows.append((method, route.path_format, effective_access(route)))
    return sorted(rows, key=lambda r: (r[1], r[0]))


def check_every_route_declares_access(routes: Sequence[Any]) -> None:
    """Refuse to start with an API route that no :class:`Access` covers."""
    bare = [route.path_format for route in _api_routes(routes) if not effective_access(route)]
    if bare:
        raise RuntimeError(f"API routes without an access declaration: {', '.join(bare)}")


def may(access: Access | None, method: str, who: Role | None) -> bool:
    """Whether ``who`` (a role; None: no credentials) passes ``access`` for ``method``."""
    if access is None:
        return who is not None  # undeclared: never public
    allowed = access.allowed(method)
    return allowed is None or (who is not None and who in allowed)


def access_table(routes: Sequence[Any]) -> str:
    """docs/access.md: who may call each route, as Markdown."""
    head = ["Method", "Route", "anonymous", "station token", *ALL_ROLES]
    lines = [
        "# Access table",
        "",
        "Who may call each route of the API. Generated from the code by",
        "`gyroqual access-table > docs/access.md`; `tests/auth/test_access_table.py` fails",
        "when this file is stale and checks every route with every role against it.",
        "",
        "yes: allowed; no: answered 401 (no or bad credentials) or 403 (role or scope).",
        "Reading is open to every signed-in role; admin may do whatever any role may change.",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for method, path, access in access_rows(routes):
        anonymous = may(access, method, None)
        token = anonymous or (access is not None and access.station_token)
        cells = [anonymous, token, *(may(access, method, r) for r in ALL_ROLES)]
        lines.append(
            f"| {method} | `{path}` | " + " | ".join("yes" if c else "no" for c in cells) + " |"
        )
    return "\n".join(lines) + "\n"
