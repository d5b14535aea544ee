"""FastAPI serves the built frontend at / with an SPA fallback, API paths untouched."""

from __future__ import annotations

from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.api.app import create_app
from gyroqual.settings import Settings


def _dist(tmp_path: Path) -> Path:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><div id=root>gyroqual</div>")
    (dist / "assets" / "app-abc123.js").write_text("console.log('gyroqual')")
    (tmp_path / "secret.txt").write_text("outside the bundle")
    return dist


@pytest.fixture
def spa_app(settings: Settings, session_factory: sessionmaker[Session], tmp_path: Path) -> FastAPI:
    """The app serving a small bundle built in tmp_path (whatever frontend/dist holds)."""
    application = create_app(settings, frontend_dist=_dist(tmp_path))
    application.state.session_factory = session_factory
    return application


def test_deep_link_gets_index_and_assets_are_served(spa_app: FastAPI) -> None:
    with TestClient(spa_app) as client:
        for path in ("/", "/lots/3", "/models/1/limits?category=3"):
            r = client.get(path)
            assert r.status_code == 200, path
            assert "gyroqual</div>" in r.text, path
            assert r.headers["cache-control"] == "no-cache"
        r = client.get("/assets/app-abc123.js")
        assert r.status_code == 200
        assert r.text == "console.log('gyroqual')"
        assert "immutable" in r.headers["cache-control"]


def test_api_paths_are_not_swallowed_by_the_fallback(spa_app: FastAPI) -> None:
    with TestClient(spa_app) as client:
        assert client.get("/api/v1/health").json()["status"] == "ok"
        r = client.get("/api/v1/no-such-thing")
        assert r.status_code == 404
        assert r.headers["content-type"].startswith("application/problem+json")
        assert client.get("/api/v1/openapi.json").json()["info"]["title"] == "gyroqual"


def test_no_file_outside_the_bundle(spa_app: FastAPI) -> None:
    with TestClient(spa_app) as client:
        r = client.get("/%2e%2e/secret.txt")
        assert "outside the bundle" not in r.text
        r = client.get("/assets/../../secret.txt")
        assert "outside the bundle" not in r.text


def test_without_a_bundle_only_the_api_answers(
    settings: Settings, session_factory: sessionmaker[Session]
) -> None:
    application = create_app(settings, frontend_dist=None)
    application.state.session_factory = session_factory
    with TestClient(application) as client:
        r = client.get("/lots/3")
        assert r.status_code == 404
        assert r.headers["content-type"].startswith("application/problem+json")
