"""``gyroqual report --lot CODE -o FILE.pdf``: a lot's qualification report (issue 6).

Writes the PDF (its JSON attached, its SHA-256 on every page) and, with ``--json``, the same
JSON document beside it; prints the SHA-256. An unknown lot code exits 2.
"""

from __future__ import annotations

import argparse
import getpass
import json
from pathlib import Path

from gyroqual.cli import CliError
from gyroqual.domain.errors import NotFound
from gyroqual.domain.reports.pdf import render_pdf
from gyroqual.domain.reports.service import find_lot_id, lot_report, report_document
from gyroqual.persistence.db import make_engine, make_session_factory, unit_of_work
from gyroqual.settings import get_settings


def _report(args: argparse.Namespace) -> int:
    settings = get_settings()
    engine = make_engine(args.database_url or settings.database_url)
    try:
        with unit_of_work(make_session_factory(engine)) as session:
            try:
                lot_id = find_lot_id(session=session, lot_code=args.lot)
            except NotFound as exc:
                raise CliError(exc.detail) from None
            report = lot_report(
                session=session,
                lot_id=lot_id,
                rule=args.decision_rule or settings.decision_rule,
                generated_by=args.generated_by or f"{getpass.getuser()} (gyroqual report)",
            )
            document = report_document(report)
            pdf = render_pdf(report, document=document)
    finally:
        engine.dispose()
    out = Path(args.output)
    try:
        out.write_bytes(pdf)
        if args.json:
            Path(args.json).write_text(json.dumps(document, indent=1), encoding="utf-8")
    except OSError as exc:
        raise CliError(f"cannot write {exc.filename}: {exc.strerror}") from None
    print(f"{out}: lot {report.lot.lot_code}, {len(pdf)} bytes, SHA-256 {document['sha256']}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser("report", help="write a lot's qualification report (PDF, optional JSON)")
    p.add_argument("--lot", required=True, help="lot code, e.g. STIM300-L2612")
    p.add_argument("-o", "--output", required=True, help="the PDF file to write")
    p.add_argument("--json", default=None, help="also write the JSON document here")
    p.add_argument(
        "--decision-rule",
        choices=("simple", "guarded"),
        default=None,
        help="default: GYROQUAL_DECISION_RULE",
    )
    p.add_argument("--generated-by", default=None, help="name printed as the report's author")
    p.add_argument("--database-url", default=None, help="default: GYROQUAL_DATABASE_URL")
    p.set_defaults(func=_report)
