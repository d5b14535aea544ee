"""Compressed transfers: JSON answers and the bundle's assets over 1 kB come back gzipped
when the client accepts gzip, and decompress to exactly the bytes sent without it; answers
that are compressed already (PDF, zip, parquet) are sent as they are."""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import pytest
from fastapi import FastAPI, Response
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.api.app import create_app
from gyroqual.api.compression import MINIMUM_SIZE_BYTES
from gyroqual.settings import Settings

GZIP = {"Accept-Encoding": "gzip"}
IDENTITY = {"Accept-Encoding": "identity"}
# A script well over the 1 kB threshold, as a bundle's chunk is.
SCRIPT = b"export const traces = ['scatter', 'bar'];\n" * 200


def _raw(client: TestClient, path: str, headers: dict[str, str]) -> tuple[dict[str, str], bytes]:
    """The answer's headers and its bytes as they came over the wire (not decoded)."""
    with client.stream("GET", path, headers=headers) as r:
        assert r.status_code == 200, path
        return dict(r.headers), b"".join(r.iter_raw())


@pytest.fixture
def dist(tmp_path: Path) -> Path:
    """A bundle as ``make frontend`` leaves it: each text file with its ``.gz`` twin."""
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><div id=root>gyroqual</div>")
    (dist / "assets" / "app-abc123.js").write_bytes(SCRIPT)
    (dist / "assets" / "app-abc123.js.gz").write_bytes(gzip.compress(SCRIPT, 9))
    return dist


@pytest.fixture
def gz_app(settings: Settings, session_factory: sessionmaker[Session], dist: Path) -> FastAPI:
    application = create_app(settings, frontend_dist=dist)
    application.state.session_factory = session_factory
    return application


def test_json_answer_is_gzipped_and_decompresses_to_the_same_bytes(gz_app: FastAPI) -> None:
    with TestClient(gz_app) as client:
        plain_headers, plain = _raw(client, "/api/v1/openapi.json", IDENTITY)
        headers, body = _raw(client, "/api/v1/openapi.json", GZIP)
    assert len(plain) > MINIMUM_SIZE_BYTES
    assert "content-encoding" not in plain_headers
    assert headers["content-encoding"] == "gzip"
    assert "Accept-Encoding" in headers["vary"]
    assert gzip.decompress(body) == plain
    assert len(body) < len(plain) / 3  # JSON of repeated keys: gzip saves well over 2/3


def test_small_json_answer_is_sent_as_is(gz_app: FastAPI) -> None:
    with TestClient(gz_app) as client:
        headers, body = _raw(client, "/api/v1/health", GZIP)
    assert len(body) < MINIMUM_SIZE_BYTES
    assert "content-encoding" not in headers


def test_asset_is_sent_precompressed_with_its_own_etag(gz_app: FastAPI, dist: Path) -> None:
    # one ETag per representation: a cache never serves the gzipped bytes as the plain ones
    with TestClient(gz_app) as client:
        plain_headers, plain = _raw(client, "/assets/app-abc123.js", IDENTITY)
        headers, body = _raw(client, "/assets/app-abc123.js", GZIP)
    assert plain == SCRIPT
    assert "content-encoding" not in plain_headers
    assert headers["content-encoding"] == "gzip"
    # the twin written by the build, sent as it is on disk (not compressed a second time)
    assert body == (dist / "assets" / "app-abc123.js.gz").read_bytes()
    assert gzip.decompress(body) == SCRIPT
    assert headers["content-type"].startswith(plain_headers["content-type"].split(";")[0])
    assert headers["content-length"] == str(len(body))
    assert headers["etag"] != plain_headers["etag"]
    assert "immutable" in headers["cache-control"]
    assert "Accept-Encoding" in headers["vary"]


def test_compressed_downloads_are_not_compressed_again(
    settings: Settings, session_factory: sessionmaker[Session]
) -> None:
    application = create_app(settings, frontend_dist=None)
    application.state.session_factory = session_factory
    # bytes gzip would shrink (a real PDF's streams are deflated already): still sent as is
    pdf = b"%PDF-1.7\n" + b"0" * 4096
    blob = os.urandom(16) * 256

    @application.get("/probe.pdf")
    def probe_pdf() -> Response:
        return Response(pdf, media_type="application/pdf")

    @application.get("/probe.zip")
    def probe_zip() -> Response:
        return Response(blob, media_type="application/zip")

    @application.get("/probe.parquet")
    def probe_parquet() -> Response:
        return Response(blob, media_type="application/vnd.apache.parquet")

    with TestClient(application) as client:
        for path, sent in (("/probe.pdf", pdf), ("/probe.zip", blob), ("/probe.parquet", blob)):
            headers, body = _raw(client, path, GZIP)
            assert "content-encoding" not in headers, path
            assert body == sent, path
