"""Input bounds of every route (README "Input limits"): ids within the database's integer
range, free text within a length, 422 naming the field; every error answer, a 500
included, carries the security headers.

The routes are taken from the app's own OpenAPI document, so a new route is checked too.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from gyroqual.api.app import create_app
from gyroqual.api.security import HEADERS
from gyroqual.limits import MAX_ID
from gyroqual.settings import Settings


def _openapi(client: TestClient) -> dict[str, Any]:
    r = client.get("/api/v1/openapi.json")
    assert r.status_code == 200
    return r.json()  # type: ignore[no-any-return]


def _resolve(doc: dict[str, Any], schema: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in schema:
        schema = doc["components"]["schemas"][schema["$ref"].rsplit("/", 1)[1]]
    return schema


def _integer_schemas(doc: dict[str, Any], schema: dict[str, Any]) -> list[dict[str, Any]]:
    schema = _resolve(doc, schema)
    found = [schema] if schema.get("type") == "integer" else []
    for sub in schema.get("anyOf", []):
        found += _integer_schemas(doc, sub)
    return found


def _operations(doc: dict[str, Any]) -> list[tuple[str, str, dict[str, Any]]]:
    return [
        (method.upper(), path, op)
        for path, item in doc["paths"].items()
        for method, op in item.items()
        if method in ("get", "post", "put", "patch", "delete")
    ]


def test_every_integer_parameter_is_bounded_to_the_database_range(client: TestClient) -> None:
    doc = _openapi(client)
    unbounded = []
    for method, path, op in _operations(doc):
        for param in op.get("parameters", []):
            for schema in _integer_schemas(doc, param["schema"]):
                if schema.get("maximum", MAX_ID + 1) > MAX_ID:
                    unbounded.append(f"{method} {path} {param['in']} {param['name']}")
    assert unbounded == []


def _schema_places(
    doc: dict[str, Any],
    schema: dict[str, Any],
    where: str,
    seen: set[str],
    picked: Callable[[dict[str, Any]], bool],
    *,
    additional: bool,
) -> list[str]:
    """``where`` and the places below it (anyOf/oneOf/allOf, properties, items, and
    additionalProperties if ``additional``) whose schema ``picked`` picks; each $ref once."""
    if "$ref" in schema:
        name = schema["$ref"].rsplit("/", 1)[1]
        if name in seen:
            return []
        seen.add(name)
    schema = _resolve(doc, schema)
    found = [where] if picked(schema) else []

    def below(sub: dict[str, Any], at: str) -> list[str]:
        return _schema_places(doc, sub, at, seen, picked, additional=additional)

    for key in ("anyOf", "oneOf", "allOf"):
        for sub in schema.get(key, []):
            found += below(sub, where)
    for name, sub in schema.get("properties", {}).items():
        found += below(sub, f"{where}.{name}")
    if isinstance(schema.get("items"), dict):
        found += below(schema["items"], f"{where}[]")
    if additional and isinstance(schema.get("additionalProperties"), dict):
        found += below(schema["additionalProperties"], where)
    return found


def _unbounded_integers(
    doc: dict[str, Any], schema: dict[str, Any], where: str, seen: set[str]
) -> list[str]:
    def picked(s: dict[str, Any]) -> bool:
        return s.get("type") == "integer" and "enum" not in s and "maximum" not in s

    return _schema_places(doc, schema, where, seen, picked, additional=False)


def test_every_integer_of_a_request_body_is_bounded(client: TestClient) -> None:
    # an unbounded integer reaches PostgreSQL and fails there ("integer out of range": 500)
    doc = _openapi(client)
    unbounded = []
    for method, path, op in _operations(doc):
        for media in op.get("requestBody", {}).get("content", {}).values():
            if "schema" in media:
                unbounded += _unbounded_integers(doc, media["schema"], f"{method} {path}", set())
    assert unbounded == []


def _path_with(path: str, value: str) -> str:
    out = path
    for part in path.split("/"):
        if part.startswith("{") and part.endswith("}"):
            name = part[1:-1]
            out = out.replace(part, value if name.endswith("_id") else "4.4.20")
    return out


@pytest.mark.parametrize("big", [2**31, 2**63, 10**30])
def test_every_id_in_a_path_past_the_range_is_422_naming_it(client: TestClient, big: int) -> None:
    doc = _openapi(client)
    wrong = []
    for method, path, op in _operations(doc):
        ids = [p["name"] for p in op.get("parameters", []) if p["in"] == "path"]
        ids = [n for n in ids if n.endswith("_id")]
        if not ids:
            continue
        body = {} if method in ("POST", "PUT", "PATCH") else None
        r = client.request(method, _path_with(path, str(big)), json=body)
        named = r.json().get("field") if r.status_code == 422 else None
        if r.status_code != 422 or named not in {f"path.{n}" for n in ids}:
            wrong.append(f"{method} {path}: {r.status_code} {named}")
    assert wrong == []


@pytest.mark.parametrize(
    ("url", "field"),
    [
        ("/api/v1/runs?dut=9223372036854775808", "query.dut"),
        ("/api/v1/runs?campaign=1000000000000000000000000000000", "query.campaign"),
        ("/api/v1/runs/9223372036854775808/file", "path.run_id"),
        ("/api/v1/runs/2147483648/data", "path.run_id"),
        ("/api/v1/stations/9223372036854775808/profiles", "path.station_id"),
        ("/api/v1/stations/1/profiles/%00", "path.name"),
    ],
)
def test_named_routes_refuse_out_of_range_input(client: TestClient, url: str, field: str) -> None:
    r = client.get(url)
    assert r.status_code == 422, r.text
    assert r.json()["field"] == field


def _strings_without_max_length(
    doc: dict[str, Any], schema: dict[str, Any], where: str, seen: set[str]
) -> list[str]:
    def picked(s: dict[str, Any]) -> bool:
        plain = "enum" not in s and "format" not in s
        return s.get("type") == "string" and plain and "maxLength" not in s

    return _schema_places(doc, schema, where, seen, picked, additional=True)


def test_every_free_text_field_of_a_request_has_a_length_limit(client: TestClient) -> None:
    doc = _openapi(client)
    unbounded = []
    for method, path, op in _operations(doc):
        for param in op.get("parameters", []):
            unbounded += _strings_without_max_length(
                doc, param["schema"], f"{method} {path} {param['in']}.{param['name']}", set()
            )
        for media in op.get("requestBody", {}).get("content", {}).values():
            if "schema" in media:
                unbounded += _strings_without_max_length(
                    doc, media["schema"], f"{method} {path} body", set()
                )
    assert unbounded == []


@pytest.mark.parametrize(
    ("url", "body", "field"),
    [
        (
            "/api/v1/models",
            {
                "part_number": "P",
                "manufacturer": "M",
                "iec_category": 1,
                "output_kind": "dps",
                "notes": "x" * (5 << 20),
            },
            "body.notes",
        ),
        ("/api/v1/stations", {"name": "s", "notes": "x" * 10_001}, "body.notes"),
    ],
)
def test_long_text_is_refused_naming_the_field(
    client: TestClient, url: str, body: dict[str, Any], field: str
) -> None:
    r = client.post(url, json=body)
    assert r.status_code == 422, r.text[:300]
    assert r.json()["field"] == field
    assert len(r.text) < 10_000  # the refused text is not echoed back


# -- security headers on every error answer ----------------------------------------------


def _has_security_headers(r: Any) -> bool:
    return all(r.headers.get(k) == v for k, v in HEADERS.items()) and (
        "content-security-policy" in r.headers
    )


def test_a_500_carries_the_security_headers(settings: Settings, session_factory: Any) -> None:
    app = create_app(settings, frontend_dist=None)
    app.state.session_factory = session_factory

    def fails() -> None:
        raise RuntimeError("a bug")

    app.add_api_route("/api/v1/_fails", fails)
    with TestClient(app, raise_server_exceptions=False) as c:
        r = c.get("/api/v1/_fails")
    assert r.status_code == 500
    assert "a bug" not in r.text
    assert _has_security_headers(r)


def test_starlette_404_and_405_carry_the_security_headers(anon_client: TestClient) -> None:
    for r in (anon_client.get("/api/v1/no-such-route"), anon_client.delete("/api/v1/health")):
        assert r.status_code in (404, 405)
        assert _has_security_headers(r)


def test_a_nul_byte_in_a_static_path_is_404(
    settings: Settings, session_factory: Any, tmp_path: Path
) -> None:
    dist = tmp_path / "dist"
    dist.mkdir()
    (dist / "index.html").write_text("<!doctype html><title>gyroqual</title>")
    app = create_app(settings, frontend_dist=dist)
    app.state.session_factory = session_factory
    with TestClient(app, raise_server_exceptions=False) as c:
        for url in ("/%00", "/assets/%00.js", "/lots/%00"):
            r = c.get(url)
            assert r.status_code == 404, (url, r.status_code)
            assert _has_security_headers(r)


def test_a_disposition_naming_a_dut_past_the_range_is_422(client: TestClient) -> None:
    body = {"decision": "accept", "reason": "r", "meaning": "approved", "password": "p"}
    r = client.post("/api/v1/lots/1/dispositions", json={**body, "dut_id": 2**63})
    assert r.status_code == 422, r.text
    assert r.json()["field"] == "body.dut_id"
