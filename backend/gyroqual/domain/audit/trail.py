"""The audit trail's writer: a SQLAlchemy listener over the registered tables.

- ``after_flush`` turns the flushed objects of :data:`registry.AUDITED` classes into pending
  entries (new: every column after; dirty: the changed columns before and after; deleted:
  every column before), from the values already in memory (no per-row SELECT).
- ``do_orm_execute`` does the same for ORM bulk INSERT / UPDATE / DELETE statements on those
  classes (``supersede_rows``, ``add_equipment``): one SELECT of the matched rows before and
  one after, per statement.
- ``before_commit`` (of the outermost transaction) flushes, takes the chain
  (:func:`audit_repo.lock_chain_head`), MACs the pending entries in order under the audit key
  (:func:`gyroqual.domain.audit.chain.entry_mac`) and inserts them
  in one executemany, in the same transaction as the changes. Entries of a rolled-back
  savepoint are dropped with it.

The actor is :func:`gyroqual.domain.actor.actor_of` (set by authentication); the reason is
the one given with :func:`gyroqual.domain.audit.because` around the change.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

from sqlalchemy import event, inspect, select
from sqlalchemy.orm import ORMExecuteState, Session, SessionTransaction
from sqlalchemy.orm.state import InstanceState

from gyroqual.domain.actor import actor_of
from gyroqual.domain.audit.chain import KEYED, digest_of, entry_mac, key_of, plain
from gyroqual.domain.audit.registry import AUDITED, AuditedType
from gyroqual.persistence.repositories import audit as audit_repo

#: session.info keys
PENDING = "audit_pending"
REASON = "audit_reason"


@dataclass
class Pending:
    """An entry waiting for the commit; ``tx`` is the (innermost) transaction that flushed it."""

    tx: SessionTransaction | None
    at: datetime
    record_type: str
    record_id: str
    action: str
    before: dict[str, Any] | None
    after: dict[str, Any] | None
    reason: str | None
    actor_kind: str
    actor_id: int | None
    actor_name: str


def _value(spec: AuditedType, key: str, value: Any) -> Any:
    if value is None:
        return None
    if key in spec.redact:
        return "[redacted]"
    if key in spec.digest:
        return digest_of(value)
    return plain(value)


def _record_id(spec: AuditedType, values: dict[str, Any]) -> str:
    return ",".join(str(values.get(k)) for k in spec.pk_keys)


def _action(before: dict[str, Any] | None, after: dict[str, Any] | None) -> str:
    if after is None:
        return "delete"
    if before is None:
        return "create"
    if (
        "deleted_at" in after
        and after["deleted_at"] is not None
        and before.get("deleted_at") is None
    ):
        return "soft-delete"
    return "update"


class _Collector:
    """Pending entries of one flush or statement, stamped with one time, actor and reason."""

    def __init__(self, session: Session) -> None:
        self.session = session
        actor = actor_of(session)
        self.actor = (actor.kind, actor.id, actor.name)
        self.reason: str | None = session.info.get(REASON)
        self.at = datetime.now(UTC)
        self.tx = session.get_nested_transaction() or session.get_transaction()
        self.out: list[Pending] = session.info.setdefault(PENDING, [])

    def add(
        self,
        spec: AuditedType,
        record_id: str,
        before: dict[str, Any] | None,
        after: dict[str, Any] | None,
    ) -> None:
        kind, actor_id, name = self.actor
        self.out.append(
            Pending(
                self.tx,
                self.at,
                spec.record_type,
                record_id,
                _action(before, after),
                before,
                after,
                self.reason,
                kind,
                actor_id,
                name,
            )
        )


def _snapshot(spec: AuditedType, values: dict[str, Any]) -> dict[str, Any]:
    return {k: _value(spec, k, values[k]) for k in spec.keys if k in values}


def _changes(spec: AuditedType, state: InstanceState[Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    before: dict[str, Any] = {}
    after: dict[str, Any] = {}
    attrs = state.attrs
    for key in spec.keys:
        hist = attrs[key].history
        if not hist.has_changes():
            continue
        old = hist.deleted[0] if hist.deleted else None
        new = hist.added[0] if hist.added else None
        if old == new and type(old) is type(new):
            continue
        before[key] = _value(spec, key, old)
        after[key] = _value(spec, key, new)
    return before, after


def _after_flush(session: Session, _flush_context: Any) -> None:
    collector: _Collector | None = None
    for group, kind in ((session.new, "new"), (session.dirty, "dirty"), (session.deleted, "gone")):
        for obj in group:
            spec = AUDITED.get(type(obj))
            if spec is None:
                continue
            state = inspect(obj)
            if collector is None:
                collector = _Collector(session)
            values = state.dict
            if kind == "new":
                collector.add(spec, _record_id(spec, values), None, _snapshot(spec, values))
            elif kind == "gone":
                collector.add(spec, _record_id(spec, values), _snapshot(spec, values), None)
            else:
                before, after = _changes(spec, state)
                if after:
                    collector.add(spec, _record_id(spec, values), before, after)


def _sets_recorded(stmt: Any, keys: dict[str, str], spec: AuditedType) -> bool:
    """Whether an UPDATE sets a recorded column (True when the SET clause cannot be read)."""
    values = getattr(stmt, "_values", None)
    if not values:
        return True
    names = [getattr(k, "key", k) for k in values]
    return any(keys.get(str(n), str(n)) in spec.keys for n in names)


def _do_orm_execute(state: ORMExecuteState) -> Any:
    if not (state.is_insert or state.is_update or state.is_delete):
        return None
    mapper = state.bind_mapper
    spec = AUDITED.get(mapper.class_) if mapper is not None else None
    if spec is None or mapper is None:
        return None
    table = mapper.local_table
    keys = {c.key: mapper.get_property_by_column(c).key for c in table.c}
    if state.is_update and not _sets_recorded(state.statement, keys, spec):
        return None  # only ignored columns (a run's progress): no entry, no extra SELECT
    session = state.session
    conn = session.connection()
    cols = [c for c in table.c if keys[c.key] in spec.keys and keys[c.key] not in spec.digest]
    if not any(c.primary_key for c in cols):
        cols = [c for c in table.c if c.primary_key] + cols

    def rows(where: Any) -> dict[str, dict[str, Any]]:
        found = conn.execute(select(*cols).where(where)).mappings().all()
        snap = [{keys[k]: v for k, v in r.items()} for r in found]
        return {_record_id(spec, s): s for s in snap}

    if state.is_insert:
        result = state.invoke_statement()
        params = state.parameters
        batch: list[Any] = list(params) if isinstance(params, list) else [params or {}]
        collector = _Collector(session)
        for p in batch:
            values = {keys.get(k, k): v for k, v in p.items()}
            collector.add(spec, _record_id(spec, values), None, _snapshot(spec, values))
        return result
    where = state.statement.whereclause  # type: ignore[attr-defined]
    old = rows(where if where is not None else True)
    result = state.invoke_statement()
    new: dict[str, dict[str, Any]] = {}
    if old and state.is_update:
        pk = [c for c in table.c if c.primary_key]
        if len(pk) == 1:
            new = rows(pk[0].in_([s[keys[pk[0].key]] for s in old.values()]))
    collector = _Collector(session)
    for rid, before_row in old.items():
        if state.is_delete:
            collector.add(spec, rid, _snapshot(spec, before_row), None)
            continue
        after_row = new.get(rid, {})
        changed = [k for k in after_row if after_row[k] != before_row.get(k)]
        if changed:
            collector.add(
                spec,
                rid,
                {k: _value(spec, k, before_row.get(k)) for k in changed},
                {k: _value(spec, k, after_row[k]) for k in changed},
            )
    return result


def _before_commit(session: Session) -> None:
    if session.get_nested_transaction() is not None:
        return  # a savepoint is released: its entries wait for the outermost commit
    session.flush()  # the commit's own flush, now, so that its changes are recorded
    pending: list[Pending] = session.info.pop(PENDING, [])
    if not pending:
        return
    conn = session.connection()
    last_id, prev = audit_repo.lock_chain_head(conn)
    key = key_of(session.info)
    rows = []
    for n, p in enumerate(pending, start=last_id + 1):
        row = {
            "id": n,
            "at": p.at,
            "actor_kind": p.actor_kind,
            "actor_id": p.actor_id,
            "actor_name": p.actor_name,
            "record_type": p.record_type,
            "record_id": p.record_id,
            "action": p.action,
            "before": p.before,
            "after": p.after,
            "reason": p.reason,
            "prev_hash": prev,
            "chain_version": KEYED,
        }
        row["hash"] = prev = entry_mac(key, prev, row)
        rows.append(row)
    audit_repo.append(conn, rows)


def _within(tx: SessionTransaction | None, ended: SessionTransaction) -> bool:
    while tx is not None:
        if tx is ended:
            return True
        tx = tx.parent
    return False


def _after_soft_rollback(session: Session, previous_transaction: SessionTransaction) -> None:
    pending: list[Pending] | None = session.info.get(PENDING)
    if pending:
        pending[:] = [p for p in pending if not _within(p.tx, previous_transaction)]


def _after_transaction_end(session: Session, transaction: SessionTransaction) -> None:
    if transaction.parent is None:  # the outermost transaction: nothing may carry over
        session.info.pop(PENDING, None)


def install() -> None:
    """Listen on every :class:`Session` (idempotent)."""
    for name, fn in (
        ("after_flush", _after_flush),
        ("do_orm_execute", _do_orm_execute),
        ("before_commit", _before_commit),
        ("after_soft_rollback", _after_soft_rollback),
        ("after_transaction_end", _after_transaction_end),
    ):
        if not event.contains(Session, name, fn):
            event.listen(Session, name, fn)
