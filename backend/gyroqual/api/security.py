"""Security headers on every answer: a Content-Security-Policy that allows what the
browser bundle and plotly.js need and nothing more, no sniffing, no framing, no referrer to
other sites.

The bundle (Vite) is scripts and styles from this origin only; plotly.js sets ``style``
attributes and injects its own ``<style>`` rules at run time, hence ``'unsafe-inline'`` for
styles (never for scripts), and draws images as ``data:`` URLs (``img-src``). The
interactive API documentation at /docs loads Swagger UI from a CDN, so /docs gets none of the
CSP (it is a page of the server's own, not of the app).
"""

from __future__ import annotations

from fastapi import FastAPI
from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

CONTENT_SECURITY_POLICY = "; ".join(
    [
        "default-src 'none'",
        "script-src 'self'",
        "style-src 'self' 'unsafe-inline'",
        "img-src 'self' data: blob:",
        "font-src 'self' data:",
        "connect-src 'self'",
        "manifest-src 'self'",
        "base-uri 'none'",
        "form-action 'self'",
        "frame-ancestors 'none'",
        "object-src 'none'",
    ]
)

HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "X-Frame-Options": "DENY",
    "Referrer-Policy": "same-origin",
    "Cross-Origin-Opener-Policy": "same-origin",
    "Permissions-Policy": "camera=(), microphone=(), geolocation=(), payment=(), usb=()",
}

#: Pages served by FastAPI itself (Swagger UI, ReDoc), which load their scripts from a CDN.
_DOC_PATHS = ("/docs", "/redoc")


def set_security_headers(headers: MutableHeaders, *, path: str, https: bool) -> None:
    """The headers every answer carries (an earlier value of the same name wins)."""
    for name, value in HEADERS.items():
        headers.setdefault(name, value)
    if not path.startswith(_DOC_PATHS):
        headers.setdefault("Content-Security-Policy", CONTENT_SECURITY_POLICY)
    if https:
        headers.setdefault("Strict-Transport-Security", "max-age=31536000")


class SecurityHeaders:
    """Pure ASGI middleware (no buffering: uploads and downloads stream through untouched)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope.get("path", "")
        https = scope.get("scheme") == "https"

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                set_security_headers(MutableHeaders(scope=message), path=path, https=https)
            await send(message)

        await self.app(scope, receive, send_with_headers)


def install_security_headers(app: FastAPI) -> None:
    """Every answer gets the headers: this middleware for the answers of the routes and of
    Starlette's own 404/405; the 500 answer of an unexpected exception is built outside the
    middleware stack (Starlette's ServerErrorMiddleware), so ``api.problems`` sets them on
    it with :func:`set_security_headers`."""
    app.add_middleware(SecurityHeaders)
