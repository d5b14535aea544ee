"""The OpenAPI document declares how each route is authenticated (docs/access.md): the
session cookie for reading, the cookie with the ``X-CSRF-Token`` header for changing, a
Bearer station token where one is let in, nothing on public routes; and every error answer
is documented as ``application/problem+json``."""

from __future__ import annotations

from typing import Any

from fastapi.testclient import TestClient

from gyroqual.api.access import CSRF_HEADER, SESSION_COOKIE, access_rows


def _doc(client: TestClient) -> dict[str, Any]:
    return client.get("/api/v1/openapi.json").json()  # type: ignore[no-any-return]


def test_security_schemes_are_declared(anon_client: TestClient) -> None:
    schemes = _doc(anon_client)["components"]["securitySchemes"]
    assert schemes["sessionCookie"] == {
        "type": "apiKey",
        "in": "cookie",
        "name": SESSION_COOKIE,
        "description": schemes["sessionCookie"]["description"],
    }
    assert schemes["csrfHeader"]["type"] == "apiKey"
    assert schemes["csrfHeader"]["in"] == "header"
    assert schemes["csrfHeader"]["name"] == CSRF_HEADER
    assert schemes["stationToken"]["type"] == "http"
    assert schemes["stationToken"]["scheme"] == "bearer"


def test_every_operation_declares_what_the_access_table_says(anon_client: TestClient) -> None:
    doc = _doc(anon_client)
    rows = access_rows(anon_client.app.routes)  # type: ignore[attr-defined]
    assert rows
    for method, path, access in rows:
        security = doc["paths"][path][method.lower()]["security"]
        allowed = access.allowed(method) if access is not None else frozenset()
        if allowed is None:
            assert security == [], (method, path)
            continue
        if method in ("GET", "HEAD", "OPTIONS"):
            assert {"sessionCookie": []} in security, (method, path)
        else:
            assert {"sessionCookie": [], "csrfHeader": []} in security, (method, path)
        token = {"stationToken": []} in security
        assert token == bool(access is not None and access.station_token), (method, path)


def test_public_and_station_routes(anon_client: TestClient) -> None:
    paths = _doc(anon_client)["paths"]
    assert paths["/api/v1/health"]["get"]["security"] == []
    assert paths["/api/v1/auth/login"]["post"]["security"] == []
    assert {"stationToken": []} in paths["/api/v1/runs"]["post"]["security"]
    assert {"stationToken": []} not in paths["/api/v1/runs"]["get"]["security"]


def test_every_error_answer_is_documented_as_problem_json(anon_client: TestClient) -> None:
    doc = _doc(anon_client)
    assert "HTTPValidationError" not in doc["components"]["schemas"]
    for path, item in doc["paths"].items():
        for method, op in item.items():
            for code, answer in op["responses"].items():
                if code.startswith(("4", "5")):
                    assert list(answer["content"]) == ["application/problem+json"], (
                        method,
                        path,
                        code,
                    )
            if op["security"]:
                assert {"401", "403"} <= set(op["responses"]), (method, path)
