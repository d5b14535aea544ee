"""The FastAPI application factory."""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import APIRouter, FastAPI, HTTPException
from fastapi.responses import FileResponse

from gyroqual import __version__
from gyroqual.api.access import DEFAULT_ACCESS, PUBLIC, check_every_route_declares_access
from gyroqual.api.problems import install_problem_handlers
from gyroqual.api.ratelimit import RateLimiter
from gyroqual.api.security import install_security_headers
from gyroqual.domain.jobs import install_enqueue, requeue_runs
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.settings import Settings, get_settings

API_PREFIX = "/api/v1"
# The built browser bundle (``make frontend``); served at / when it exists.
FRONTEND_DIST = Path(__file__).resolve().parents[3] / "frontend" / "dist"


def create_app(
    settings: Settings | None = None, *, frontend_dist: Path | None = FRONTEND_DIST
) -> FastAPI:
    """Build the app for ``settings`` (tests pass their own); nothing is built at import.

    ``frontend_dist`` is the built browser bundle served at / (None: API only).
    """
    settings = settings or get_settings()
    settings.check_safe()

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        if settings.tasks_in_process and settings.analyze_on_accept:
            # embedded: runs a crash left received, queued or analyzing are analysed again
            requeue_runs(factory=app.state.session_factory, enqueue=app.state.enqueue_analysis)
        yield

    app = FastAPI(
        title="gyroqual",
        version=__version__,
        description="Gyroscope qualification per IEC 62047-20",
        openapi_url=f"{API_PREFIX}/openapi.json",
        docs_url="/docs",
        lifespan=lifespan,
    )
    app.state.settings = settings
    app.state.engine = make_engine(settings.database_url)
    app.state.session_factory = make_session_factory(app.state.engine)
    app.state.rate_limiter = RateLimiter()
    install_problem_handlers(app)
    install_security_headers(app)
    # accepted uploads are analysed (queued, or in-process); re-analyses use the same queue
    app.state.enqueue_analysis = install_enqueue(settings)

    # Every route needs a signed-in user unless it says otherwise (gyroqual.api.access).
    api = APIRouter(prefix=API_PREFIX, dependencies=[DEFAULT_ACCESS])

    @api.get("/health", operation_id="health", dependencies=[PUBLIC])
    def health() -> dict[str, str]:
        return {"status": "ok", "version": __version__}

    for router in _routers():
        api.include_router(router)
    app.include_router(api)
    check_every_route_declares_access(app.routes)
    if frontend_dist is not None and frontend_dist.is_dir():
        mount_frontend(app, frontend_dist)
    return app


def mount_frontend(app: FastAPI, dist: Path) -> None:
    """Serve the single-page app in ``dist`` at /, after every other route.

    A file of the bundle is sent as is (hashed assets cached for good); any other path outside
    /api gets ``index.html``, so a deep link such as /lots/3 survives a reload.
    """
    root = dist.resolve()
    index = root / "index.html"

    @app.get("/{path:path}", include_in_schema=False)
    def spa(path: str) -> FileResponse:
        if path == "api" or path.startswith("api/"):
            raise HTTPException(status_code=404, detail="Not Found")
        target = (root / path).resolve()
        if path and target.is_file() and target.is_relative_to(root):
            cache = (
                "public, max-age=31536000, immutable" if path.startswith("assets/") else "no-cache"
            )
            return FileResponse(target, headers={"Cache-Control": cache})
        return FileResponse(index, headers={"Cache-Control": "no-cache"})


def _routers() -> list[APIRouter]:
    """Every domain router; each module under api/routers exposes ``router``."""
    import importlib
    import pkgutil

    from gyroqual.api import routers as pkg

    found = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"{pkg.__name__}.{info.name}")
        if hasattr(module, "router"):
            found.append(module.router)
    return found
