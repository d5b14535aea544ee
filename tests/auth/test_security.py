"""Security headers on every answer and no internals in error answers."""

from __future__ import annotations

from pathlib import Path

from fastapi.testclient import TestClient
from sqlalchemy import text
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.api.app import create_app
from gyroqual.api.security import CONTENT_SECURITY_POLICY
from gyroqual.settings import Settings


def test_pages_and_api_answers_carry_the_security_headers(
    settings: Settings, session_factory: sessionmaker[Session], tmp_path: Path
) -> None:
    dist = tmp_path / "dist"
    dist.mkdir()
    (dist / "index.html").write_text("<!doctype html><div id=root></div>")
    application = create_app(settings, frontend_dist=dist)
    application.state.session_factory = session_factory
    with TestClient(application) as c:
        for path in ("/", "/lots/3", "/api/v1/health", "/api/v1/lots"):
            r = c.get(path)
            assert r.headers["content-security-policy"] == CONTENT_SECURITY_POLICY, path
            assert r.headers["x-content-type-options"] == "nosniff"
            assert r.headers["x-frame-options"] == "DENY"
            assert r.headers["referrer-policy"] == "same-origin"
    csp = dict(d.split(" ", 1) for d in CONTENT_SECURITY_POLICY.split("; "))
    assert csp["script-src"] == "'self'"  # no inline script, no eval
    assert csp["frame-ancestors"] == "'none'" and csp["object-src"] == "'none'"


def test_unexpected_errors_show_no_stack_trace_or_sql(
    settings: Settings, session_factory: sessionmaker[Session]
) -> None:
    app = create_app(settings, frontend_dist=None)  # no SPA fallback in front of the probes
    app.state.session_factory = session_factory

    @app.get("/boom/sql", include_in_schema=False)
    def sql_error() -> None:
        with app.state.session_factory() as s:
            s.execute(text("SELECT secret_column FROM no_such_table"))

    @app.get("/boom/python", include_in_schema=False)
    def python_error() -> None:
        raise RuntimeError("internal detail /work/secret/path.py line 42")

    with TestClient(app, raise_server_exceptions=False) as c:
        for path in ("/boom/sql", "/boom/python"):
            r = c.get(path)
            assert r.status_code == 500, path
            assert r.headers["content-type"].startswith("application/problem+json")
            body = r.text
            assert r.json()["detail"] == "An unexpected error occurred."
            for leak in ("Traceback", "SELECT", "no_such_table", "secret", "line 42", ".py"):
                assert leak not in body, (path, leak)
