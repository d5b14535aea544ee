"""``gyroqual migrate``: bring the database schema to the newest Alembic revision."""

from __future__ import annotations

import argparse

from gyroqual.persistence.migrate import upgrade_head
from gyroqual.settings import get_settings


def _migrate(args: argparse.Namespace) -> int:
    url = args.database_url or get_settings().database_url
    upgrade_head(url)
    print(f"migrated {url.split('@')[-1]}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("migrate", help="upgrade the database schema to head")
    p.add_argument("--database-url", default=None)
    p.set_defaults(func=_migrate)
