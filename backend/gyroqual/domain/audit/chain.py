"""The audit chain's hash: SHA-256 of the previous entry's hash followed by the
entry's canonical JSON, so changing, removing or reordering an entry breaks every later link.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
from datetime import UTC, date, datetime
from decimal import Decimal
from enum import Enum
from typing import Any

#: the entry fields the hash covers, besides ``prev_hash``
HASHED_FIELDS = (
    "id",
    "at",
    "actor_kind",
    "actor_id",
    "actor_name",
    "record_type",
    "record_id",
    "action",
    "before",
    "after",
    "reason",
)


def plain(value: Any) -> Any:
    """``value`` as plain JSON (str, int, finite float, bool, None, lists, dicts with str keys):
    dates as ISO 8601, non-finite floats and decimals as strings, bytes as their digest."""
    if value is None or isinstance(value, (bool, int, str)):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    if isinstance(value, datetime):
        return value.isoformat()
    if isinstance(value, date):
        return value.isoformat()
    if isinstance(value, Enum):
        return plain(value.value)
    if isinstance(value, (bytes, bytearray, memoryview)):
        data = bytes(value)
        return {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, Decimal):
        return str(value)
    return str(value)


def canonical_json(value: Any) -> str:
    """Sorted keys, no spaces, UTF-8 text: the same value always gives the same string."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def digest_of(value: Any) -> dict[str, Any]:
    """A big value as its SHA-256 and size (of its canonical JSON, or of its bytes)."""
    if isinstance(value, (bytes, bytearray, memoryview)):
        return plain(value)  # type: ignore[no-any-return]
    # json.dumps straight away (no plain() walk over a long array); NaN is written as NaN
    data = json.dumps(value, sort_keys=True, separators=(",", ":"), default=str).encode()
    return {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}


def utc_text(at: datetime) -> str:
    """``at`` as UTC ISO 8601 with microseconds (a naive time is UTC, as SQLite returns it)."""
    if at.tzinfo is None:
        at = at.replace(tzinfo=UTC)
    return at.astimezone(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")


def entry_hash(prev_hash: str, entry: dict[str, Any]) -> str:
    """The hash of ``entry`` (a mapping holding :data:`HASHED_FIELDS`) after ``prev_hash``."""
    body = {k: entry[k] for k in HASHED_FIELDS}
    body["at"] = utc_text(entry["at"])
    return hashlib.sha256((prev_hash + canonical_json(body)).encode()).hexdigest()


UNKEYED = 1
KEYED = 2

#: ``Session.info`` key of the MAC key a session's entries are chained with (set by the
#: app's session factory, :func:`gyroqual.persistence.db.make_session_factory`)
SESSION_KEY = "audit_key"


def default_key() -> bytes:
    """The MAC key of this process's settings (``GYROQUAL_AUDIT_KEY``, or the embedded demo's
    derived one): the key of sessions whose factory names none (the worker's)."""
    from gyroqual.settings import get_settings

    return get_settings().audit_mac_key()


def key_of(info: dict[str, Any]) -> bytes:
    """The MAC key of a session (its ``info``), else :func:`default_key`."""
    key = info.get(SESSION_KEY)
    return key if isinstance(key, bytes) and key else default_key()


def entry_mac(key: bytes, prev_hash: str, entry: dict[str, Any]) -> str:
    """HMAC-SHA256 under ``key`` of ``prev_hash`` followed by the canonical JSON of
    ``entry``'s :data:`HASHED_FIELDS` (as :func:`entry_hash` hashes them)."""
    body = {k: entry[k] for k in HASHED_FIELDS}
    body["at"] = utc_text(entry["at"])
    message = (prev_hash + canonical_json(body)).encode()
    return hmac.new(key, message, hashlib.sha256).hexdigest()
