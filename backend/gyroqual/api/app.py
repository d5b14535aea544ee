"""The FastAPI application factory."""

from __future__ import annotations

from fastapi import APIRouter, FastAPI

from gyroqual import __version__
from gyroqual.api.problems import install_problem_handlers
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.settings import Settings, get_settings

API_PREFIX = "/api/v1"


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the app for ``settings`` (tests pass their own); nothing is built at import."""
    settings = settings or get_settings()
    settings.check_safe()
    app = FastAPI(
        title="gyroqual",
        version=__version__,
        description="Gyroscope qualification per IEC 62047-20",
        openapi_url=f"{API_PREFIX}/openapi.json",
        docs_url="/docs",
    )
    app.state.settings = settings
    app.state.engine = make_engine(settings.database_url)
    app.state.session_factory = make_session_factory(app.state.engine)
    install_problem_handlers(app)

    api = APIRouter(prefix=API_PREFIX)

    @api.get("/health", operation_id="health")
    def health() -> dict[str, str]:
        return {"status": "ok", "version": __version__}

    for router in _routers():
        api.include_router(router)
    app.include_router(api)
    return app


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
