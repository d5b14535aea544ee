"""Which tables the audit trail records: one line per record type.

Every create, update and delete of a row of a registered class writes an audit entry. A
helper adding a table that bears on qualification (users, tokens, dispositions...) adds one
``audited(...)`` line below. ``digest`` columns are recorded as their SHA-256 and size
instead of their value (big blobs such as series arrays), ``redact`` columns as
``"[redacted]"`` (secrets such as password or token hashes); ``ignore`` columns are not
recorded at all (bookkeeping such as a run's analysis progress): a change of only those
writes no entry.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import inspect
from sqlalchemy.orm import Mapper

from gyroqual.persistence.models import (
    Campaign,
    DatasheetLimit,
    Disposition,
    DispositionSignature,
    Dut,
    Equipment,
    GyroModel,
    ImportProfileRow,
    Lot,
    PlanMeasurement,
    ResultRow,
    ResultSeriesRow,
    Run,
    RunEquipment,
    Station,
    StationToken,
    StoredReport,
    TestPlan,
    User,
    VerdictOverride,
    VerdictRow,
)


@dataclass(frozen=True)
class AuditedType:
    """How one mapped class is recorded: ``record_type`` (its table), its column attribute
    keys, the keys of its primary key, and the keys recorded as digest or redacted."""

    record_type: str
    keys: tuple[str, ...]
    pk_keys: tuple[str, ...]
    digest: frozenset[str] = field(default_factory=frozenset)
    redact: frozenset[str] = field(default_factory=frozenset)


#: mapped class -> how it is recorded
AUDITED: dict[type, AuditedType] = {}


def audited(
    cls: type,
    *,
    digest: tuple[str, ...] = (),
    redact: tuple[str, ...] = (),
    ignore: tuple[str, ...] = (),
) -> None:
    """Record every change of ``cls``'s rows in the audit trail."""
    mapper: Mapper[Any] = inspect(cls)
    every = tuple(p.key for p in mapper.column_attrs)
    keys = tuple(k for k in every if k not in ignore)
    pk_keys = tuple(mapper.get_property_by_column(c).key for c in mapper.primary_key)
    unknown = (set(digest) | set(redact) | set(ignore)) - set(every)
    if unknown:
        raise ValueError(f"audited({cls.__name__}): no such columns {sorted(unknown)}")
    AUDITED[cls] = AuditedType(
        record_type=str(mapper.local_table.name),  # type: ignore[attr-defined]
        keys=keys,
        pk_keys=pk_keys,
        digest=frozenset(digest),
        redact=frozenset(redact),
    )


audited(GyroModel)
audited(DatasheetLimit)
audited(Lot)
audited(Dut)
audited(Station)
audited(Equipment)
audited(TestPlan)
audited(PlanMeasurement)
audited(Campaign)
audited(ImportProfileRow)
audited(
    Run,
    ignore=("progress", "updated_at", "lease_token", "lease_expires_at", "analysis_starts"),
)
audited(RunEquipment)
audited(ResultRow)
audited(ResultSeriesRow, digest=("data",))
audited(VerdictRow)
audited(VerdictOverride)
audited(User, redact=("password_hash",), ignore=("last_login_at",))
audited(StationToken, redact=("secret_sha256",), ignore=("last_used_at",))
audited(Disposition)
audited(DispositionSignature)
audited(StoredReport)
# Not audited: run_channels (the parsed samples of a run; the raw file's SHA-256 is on the
# run's entry), login sessions and throttles (not qualification records) and audit_entries.


def record_types() -> list[str]:
    """The record types the trail holds, sorted (for filters)."""
    return sorted(t.record_type for t in AUDITED.values())
