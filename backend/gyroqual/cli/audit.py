"""``gyroqual verify-audit``: recompute the audit trail's chain and check it against its
anchors (the heads recorded by signatures and stored reports, and those of evidence bundles
given with ``--bundle``)."""

from __future__ import annotations

import argparse
import json
import zipfile

from gyroqual.cli import CliError
from gyroqual.domain.audit.service import Anchor, verify_chain
from gyroqual.domain.reports.bundle import AUDIT_HEAD
from gyroqual.persistence.db import make_engine, make_session_factory
from gyroqual.settings import get_settings


def _bundle_anchor(path: str) -> Anchor:
    with zipfile.ZipFile(path) as zf:
        head = json.loads(zf.read(AUDIT_HEAD))
    return Anchor(int(head["entries"]), str(head["head"]), f"evidence bundle {path}")


def _verify(args: argparse.Namespace) -> int:
    settings = get_settings()
    try:
        key = settings.audit_mac_key()
    except RuntimeError as exc:  # deployment without GYROQUAL_AUDIT_KEY
        raise CliError(str(exc)) from None
    url = args.database_url or settings.database_url
    extra = [_bundle_anchor(p) for p in args.bundle or ()]
    engine = make_engine(url)
    try:
        with make_session_factory(engine)() as session:
            check = verify_chain(session=session, key=key, extra=extra)
    finally:
        engine.dispose()
    if check.ok:
        print(
            f"verify-audit: {check.entries} entries, chain intact, {check.anchors} anchors hold "
            f"(last hash {check.last_hash})"
        )
        if check.anchored_to < check.entries:
            print(
                f"verify-audit: entries {check.anchored_to + 1} to {check.entries} are after the "
                "last anchor: a cut there would not be seen until a signature, a stored report "
                "or a bundle records the head"
            )
        return 0
    print(
        f"verify-audit: chain broken at entry {check.broken_id}: {check.problem} "
        f"({check.entries} entries before it hold)"
    )
    return 1


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "verify-audit",
        help="recompute the audit trail's chain (keyed: GYROQUAL_AUDIT_KEY) and check it "
        "against its anchors; exit 1 naming the first broken entry",
    )
    p.add_argument("--database-url", default=None, help="default: GYROQUAL_DATABASE_URL")
    p.add_argument(
        "--bundle",
        action="append",
        metavar="ZIP",
        help="an evidence bundle whose recorded chain head is checked too (repeatable)",
    )
    p.set_defaults(func=_verify)
