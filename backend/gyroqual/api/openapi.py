"""The OpenAPI document: security schemes per route, and the answers every route can give.

Security (as docs/access.md says who may call what): a browser session is the
``gyroqual_session`` cookie, and a request that changes data also sends ``X-CSRF-Token``
(both an ``apiKey``: OpenAPI has no cookie scheme of its own); a station uploads with
``Authorization: Bearer <station token>``. Each operation lists what it accepts: nothing
(public), the cookie (reading), the cookie and the CSRF header together (changing), or, where
a station token is let in, that instead.

Answers: every error is ``application/problem+json`` (RFC 9457, ``api.problems``), so each
documented error status gets that media type and the ``Problem`` schema (FastAPI would
document its own 422 shape, which this API never sends). The statuses any route can answer
are added where they apply: 401 and 403 (credentials and role, CSRF), 404 (an id in the path
or the body that names nothing), 400 (a body that cannot be parsed), 409 (a duplicate or a
record in the wrong state, on routes that take a body), 422 (bad input); the rate-limited
routes document their 429.
"""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from gyroqual.api.access import CSRF_HEADER, SAFE_METHODS, SESSION_COOKIE, access_rows

SESSION = "sessionCookie"
CSRF = "csrfHeader"
STATION_TOKEN = "stationToken"

SECURITY_SCHEMES: dict[str, Any] = {
    SESSION: {
        "type": "apiKey",
        "in": "cookie",
        "name": SESSION_COOKIE,
        "description": "the session of a browser login (POST /api/v1/auth/login sets it)",
    },
    CSRF: {
        "type": "apiKey",
        "in": "header",
        "name": CSRF_HEADER,
        "description": "the session's CSRF token (the gyroqual_csrf cookie, or GET "
        "/api/v1/auth/me), on every request that changes data",
    },
    STATION_TOKEN: {
        "type": "http",
        "scheme": "bearer",
        "description": "a station token (POST /api/v1/tokens), accepted for uploading runs",
    },
}

PROBLEM_SCHEMA: dict[str, Any] = {
    "title": "Problem",
    "type": "object",
    "description": "RFC 9457 problem details; bad input also names field, file, row, column",
    "required": ["type", "title", "status", "detail"],
    "properties": {
        "type": {"type": "string"},
        "title": {"type": "string"},
        "status": {"type": "integer"},
        "detail": {"type": "string"},
        "field": {"type": "string"},
        "file": {"type": "string"},
        "row": {"type": "integer"},
        "column": {"type": "string"},
        "errors": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {"field": {"type": "string"}, "message": {"type": "string"}},
            },
        },
    },
    "additionalProperties": True,
}

_PROBLEM_CONTENT = {
    "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
}

_GENERIC = {
    "400": "the body cannot be parsed (not JSON, or not UTF-8)",
    "401": "not signed in, the session ended, or a bad station token",
    "403": "the role or the token may not do this, or the CSRF header is missing or wrong",
    "404": "no such record (named in the path or the body)",
    "409": "a conflict with what is stored (a duplicate name or code, a record in the wrong "
    "state for this change)",
    "422": "bad input; names the field (and file, row, column for a run file)",
}


def security_of(method: str, access: Any) -> list[dict[str, list[str]]]:
    """The operation's ``security``: alternatives, each a set of schemes sent together."""
    allowed = access.allowed(method) if access is not None else ()
    if access is not None and allowed is None:
        return []  # public
    signed_in: dict[str, list[str]] = (
        {SESSION: []} if method.upper() in SAFE_METHODS else {SESSION: [], CSRF: []}
    )
    alternatives: list[dict[str, list[str]]] = [signed_in]
    if access is not None and access.station_token:
        alternatives.append({STATION_TOKEN: []})
    return alternatives


def build_openapi(app: FastAPI) -> dict[str, Any]:
    """FastAPI's document, with security schemes and the problem+json error answers."""
    doc = get_openapi(
        title=app.title,
        version=app.version,
        description=app.description,
        routes=app.routes,
    )
    components = doc.setdefault("components", {})
    components.setdefault("securitySchemes", {}).update(SECURITY_SCHEMES)
    schemas = components.setdefault("schemas", {})
    schemas["Problem"] = PROBLEM_SCHEMA
    access = {(m, p): a for m, p, a in access_rows(app.routes)}
    for path, item in doc.get("paths", {}).items():
        for method, op in item.items():
            if method.upper() not in {"GET", "POST", "PUT", "PATCH", "DELETE"}:
                continue
            found = access.get((method.upper(), path))
            op["security"] = security_of(method, found)
            responses = op.setdefault("responses", {})
            wanted = []
            if op["security"]:
                wanted += ["401", "403"]
            if "{" in path or op.get("requestBody"):
                wanted += ["404"]
            if op.get("requestBody"):
                wanted += ["400", "409"]
            if op.get("parameters") or op.get("requestBody"):
                wanted += ["422"]
            for code in wanted:
                responses.setdefault(code, {"description": _GENERIC[code]})
            for code, answer in responses.items():
                if code[:1] in ("4", "5"):
                    if code == "422" and answer.get("description") == "Validation Error":
                        answer["description"] = _GENERIC["422"]
                    answer["content"] = dict(_PROBLEM_CONTENT)
    # FastAPI's own 422 shapes are never sent (api.problems answers problem+json)
    for unused in ("HTTPValidationError", "ValidationError"):
        schemas.pop(unused, None)
    return doc


def install_openapi(app: FastAPI) -> None:
    """Serve :func:`build_openapi` (built once, on the first request for it)."""

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = build_openapi(app)
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
