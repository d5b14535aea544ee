"""``gyroqual verify-audit``: recompute the audit trail's hash chain."""

from __future__ import annotations

import argparse

from gyroqual.domain.audit.service import verify_chain
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.settings import get_settings


def _verify(args: argparse.Namespace) -> int:
    url = args.database_url or get_settings().database_url
    engine = make_engine(url)
    try:
        with make_session_factory(engine)() as session:
            check = verify_chain(session=session)
    finally:
        engine.dispose()
    if check.ok:
        print(f"verify-audit: {check.entries} entries, chain intact (last hash {check.last_hash})")
        return 0
    print(
        f"verify-audit: chain broken at entry {check.broken_id}: {check.problem} "
        f"({check.entries} entries before it hold)"
    )
    return 1


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "verify-audit",
        help="recompute the audit trail's hash chain; exit 1 naming the first broken entry",
    )
    p.add_argument("--database-url", default=None, help="default: GYROQUAL_DATABASE_URL")
    p.set_defaults(func=_verify)
