"""Browse, export and verify the audit trail."""

from __future__ import annotations

import csv
import io
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy.orm import Session

from gyroqual.domain.audit.chain import HASHED_FIELDS, canonical_json, entry_hash, utc_text
from gyroqual.domain.audit.registry import record_types
from gyroqual.domain.csv_cells import text_cell
from gyroqual.persistence.models import GENESIS_HASH, AuditEntry
from gyroqual.persistence.repositories import audit as audit_repo


@dataclass(frozen=True)
class AuditFilter:
    """Entries of one record type (and id), by one actor (name), in ``[since, until)``."""

    record_type: str | None = None
    record_id: str | None = None
    actor: str | None = None
    since: datetime | None = None
    until: datetime | None = None
    action: str | None = None

    def as_kwargs(self) -> dict[str, Any]:
        return {
            "record_type": self.record_type,
            "record_id": self.record_id,
            "actor": self.actor,
            "since": self.since,
            "until": self.until,
            "action": self.action,
        }


def list_entries(
    *, session: Session, filters: AuditFilter, limit: int, offset: int
) -> tuple[list[AuditEntry], int]:
    """One page of matching entries, newest first, and how many match."""
    rows, total = audit_repo.search(session, limit=limit, offset=offset, **filters.as_kwargs())
    return list(rows), total


def facets(*, session: Session) -> tuple[list[str], list[str]]:
    """The record types the trail records and the actor names found in it."""
    return record_types(), audit_repo.actor_names(session)


#: the columns of the CSV export: the hashed fields, then the chain links
CSV_COLUMNS = (*HASHED_FIELDS, "prev_hash", "hash")


def csv_lines(*, session: Session, filters: AuditFilter) -> Iterator[str]:
    """The matching entries as CSV (header first, oldest entry first), one line at a time;
    ``before`` / ``after`` as canonical JSON, ``at`` in UTC. Text cells are neutralised against
    formula injection (:func:`gyroqual.domain.csv_cells.text_cell`: one ``'`` before a cell
    that begins with ``=``, ``+``, ``-``, ``@``, tab, CR or ``'``); ``id`` and ``actor_id``
    stay numbers."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")

    def line(values: list[Any]) -> str:
        buf.seek(0)
        buf.truncate()
        writer.writerow(values)
        return buf.getvalue()

    yield line(list(CSV_COLUMNS))
    for row in audit_repo.iter_matching(session, **filters.as_kwargs()):
        values: list[Any] = []
        for col in CSV_COLUMNS:
            v = getattr(row, col)
            if col in ("id", "actor_id"):
                values.append("" if v is None else v)  # numbers: never escaped
            elif col == "at":
                values.append(utc_text(v))
            elif col in ("before", "after"):
                values.append(text_cell(None if v is None else canonical_json(v)))
            else:
                values.append(text_cell(v))
        yield line(values)


@dataclass(frozen=True)
class ChainCheck:
    """Outcome of :func:`verify_chain`: ``broken_id`` is the first entry that does not hold."""

    entries: int
    last_hash: str
    broken_id: int | None = None
    problem: str | None = None

    @property
    def ok(self) -> bool:
        return self.broken_id is None


def verify_chain(*, session: Session) -> ChainCheck:
    """Recompute every entry's hash from its content and its predecessor's hash, oldest first.

    The first entry that fails is reported: a changed entry (its hash no longer matches its
    content), a removed or inserted one (ids not consecutive, or ``prev_hash`` not the
    previous entry's hash).
    """
    prev = GENESIS_HASH
    expected_id = 1
    n = 0
    for row in audit_repo.iter_matching(session):
        entry = row._asdict()
        if entry["id"] != expected_id:
            return ChainCheck(
                n, prev, entry["id"], f"entry {expected_id} is missing (next is {entry['id']})"
            )
        if entry["prev_hash"] != prev:
            return ChainCheck(
                n, prev, entry["id"], "prev_hash is not the hash of the entry before it"
            )
        if entry_hash(prev, entry) != entry["hash"]:
            return ChainCheck(
                n, prev, entry["id"], "hash does not match the entry's content (changed)"
            )
        prev = entry["hash"]
        expected_id += 1
        n += 1
    return ChainCheck(n, prev)
