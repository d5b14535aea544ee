"""Browse, export and verify the audit trail."""

from __future__ import annotations

import csv
import hmac
import io
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

from sqlalchemy.orm import Session

from gyroqual.domain.audit.chain import (
    HASHED_FIELDS,
    KEYED,
    UNKEYED,
    canonical_json,
    default_key,
    entry_hash,
    entry_mac,
    utc_text,
)
from gyroqual.domain.audit.registry import record_types
from gyroqual.domain.csv_cells import text_cell
from gyroqual.persistence.models import ANCHOR_KINDS, GENESIS_HASH, AuditAnchor, AuditEntry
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


#: the columns of the CSV export: the hashed fields, then the chain links and their rule
CSV_COLUMNS = (*HASHED_FIELDS, "prev_hash", "hash", "chain_version")


def csv_lines(*, session: Session, filters: AuditFilter) -> Iterator[str]:
    """The matching entries as CSV (header first, oldest entry first), one line at a time;
    ``before`` / ``after`` as canonical JSON, ``at`` in UTC. Text cells are neutralised against
    formula injection (:func:`gyroqual.domain.csv_cells.text_cell`: one ``'`` before a cell
    that begins with ``=``, ``+``, ``-``, ``@``, tab, CR or ``'``); ``id``, ``actor_id`` and
    ``chain_version`` stay numbers."""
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
            if col in ("id", "actor_id", "chain_version"):
                values.append("" if v is None else v)  # numbers: never escaped
            elif col == "at":
                values.append(utc_text(v))
            elif col in ("before", "after"):
                values.append(text_cell(None if v is None else canonical_json(v)))
            else:
                values.append(text_cell(v))
        yield line(values)


@dataclass(frozen=True)
class ChainHead:
    """The chain's head as an anchor records it: ``entries`` entries, the last one's hash."""

    entries: int
    head: str

    def as_json(self) -> dict[str, Any]:
        return {"entries": self.entries, "head": self.head}


def chain_head(*, session: Session) -> ChainHead:
    """The head of the committed chain (what a record made now can rely on)."""
    entries, head = audit_repo.head(session)
    return ChainHead(entries, head)


def record_anchor(*, session: Session, kind: str, record_id: int | None) -> ChainHead:
    """Record the chain's head for a signature or a stored report (``kind``, see
    :data:`gyroqual.persistence.models.ANCHOR_KINDS`) and return it."""
    if kind not in ANCHOR_KINDS or kind == "switch":
        raise ValueError(f"kind: not an anchor kind a record makes: {kind!r}")
    at = chain_head(session=session)
    audit_repo.add_anchor(
        session,
        AuditAnchor(
            at=datetime.now(UTC), kind=kind, record_id=record_id, entries=at.entries, head=at.head
        ),
    )
    return at


@dataclass(frozen=True)
class Anchor:
    """A head to check the chain against: an ``audit_anchors`` row or an evidence bundle's."""

    entries: int
    head: str
    source: str


@dataclass(frozen=True)
class ChainCheck:
    """Outcome of :func:`verify_chain`: ``broken_id`` is the first entry that does not hold."""

    entries: int
    last_hash: str
    broken_id: int | None = None
    problem: str | None = None
    anchors: int = 0
    anchored_to: int = 0
    """The last entry an anchor covers: a cut after it would not be seen."""

    @property
    def ok(self) -> bool:
        return self.broken_id is None


def _anchors_of(session: Session) -> tuple[ChainHead | None, list[Anchor]]:
    switch: ChainHead | None = None
    out = []
    for a in audit_repo.anchors(session):
        if a.kind == "switch":
            switch = switch or ChainHead(a.entries, a.head)
            continue
        out.append(Anchor(a.entries, a.head, f"{a.kind.replace('_', ' ')} {a.record_id}"))
    return switch, out


def verify_chain(
    *, session: Session, key: bytes | None = None, extra: Sequence[Anchor] = ()
) -> ChainCheck:
    """Recompute every entry's link from its content and its predecessor's, oldest first, then
    check the chain against its anchors (``audit_anchors`` and ``extra``, e.g. an evidence
    bundle's ``audit-head.json``).

    Entries up to the switch anchor are checked with the unkeyed rule, every later one with
    the MAC under ``key`` (default: this process's settings' audit key); an unkeyed entry after the
    switch is refused. The first entry that fails is reported: a changed entry (its link no
    longer matches its content: rewritten, or re-chained without the key), a removed or
    inserted one (ids not consecutive, or ``prev_hash`` not the previous entry's hash), and
    entries cut off the end (an anchor recorded more entries than there are) or re-chained
    with the key (an anchor's head differs).
    """
    key = key or default_key()
    switch, anchors = _anchors_of(session)
    keyed_after = switch.entries if switch is not None else 0
    anchors = sorted([*anchors, *extra], key=lambda a: a.entries)
    wanted = {a.entries for a in anchors}
    seen: dict[int, str] = {0: GENESIS_HASH}
    prev = GENESIS_HASH
    expected_id = 1
    n = 0
    broken: ChainCheck | None = None
    for row in audit_repo.iter_matching(session):
        entry = row._asdict()
        entry_id = entry["id"]
        if entry_id != expected_id:
            broken = ChainCheck(
                n, prev, entry_id, f"entry {expected_id} is missing (next is {entry_id})"
            )
            break
        if entry["prev_hash"] != prev:
            broken = ChainCheck(
                n, prev, entry_id, "prev_hash is not the hash of the entry before it"
            )
            break
        version = entry.get("chain_version") or UNKEYED
        if entry_id <= keyed_after:
            if version != UNKEYED or entry_hash(prev, entry) != entry["hash"]:
                broken = ChainCheck(
                    n, prev, entry_id, "hash does not match the entry's content (changed)"
                )
                break
            if entry_id == keyed_after and switch is not None and entry["hash"] != switch.head:
                broken = ChainCheck(
                    n,
                    prev,
                    entry_id,
                    "the unkeyed entries before the keyed chain were changed and re-chained "
                    f"(entry {entry_id} is not the head recorded at the switch)",
                )
                break
        elif version != KEYED:
            broken = ChainCheck(
                n,
                prev,
                entry_id,
                f"entry is chained without the key (version {version}) after the keyed chain "
                f"began at entry {keyed_after + 1}: re-chained",
            )
            break
        elif not hmac.compare_digest(entry_mac(key, prev, entry), entry["hash"]):
            broken = ChainCheck(
                n,
                prev,
                entry_id,
                "hash (MAC) does not match the entry's content (changed, or re-chained without the "
                "audit key)",
            )
            break
        prev = entry["hash"]
        if entry_id in wanted:
            seen[entry_id] = prev
        expected_id += 1
        n += 1
    if broken is not None:
        return ChainCheck(
            broken.entries, broken.last_hash, broken.broken_id, broken.problem, len(anchors)
        )
    held = 0
    for a in anchors:
        if a.entries > n:
            return ChainCheck(
                n,
                prev,
                n + 1,
                f"entries {n + 1} to {a.entries} are missing: {a.source} recorded "
                f"{a.entries} entries (cut off)",
                len(anchors),
            )
        if seen.get(a.entries) != a.head:
            return ChainCheck(
                n,
                prev,
                held + 1,
                f"entry {a.entries} is not the head {a.source} recorded: an entry from "
                f"{held + 1} to {a.entries} was rewritten and re-chained",
                len(anchors),
            )
        held = a.entries
    return ChainCheck(n, prev, anchors=len(anchors), anchored_to=held)
