"""Keyed audit chain: ``audit_entries.chain_version``, ``audit_anchors``, no REPLACE on SQLite.

Entries written so far were chained with unkeyed SHA-256 (``chain_version`` 1, the column's
server default); the writer chains every new entry with HMAC-SHA256 under the audit key
(``chain_version`` 2). The switch is anchored: a ``kind = 'switch'`` row records the head the
chain had here (entry count and last hash), so ``gyroqual verify-audit`` checks entries up to
it with the unkeyed rule and every later one keyed (an unkeyed entry after it is refused).

``audit_anchors`` is append-only like the trail. On SQLite, an INSERT of an id or hash that
exists is refused on both tables: ``INSERT OR REPLACE`` deletes the old row without firing
DELETE triggers, and an UPSERT would rewrite it.

Revision ID: 0017_audit_mac
Revises: 0016_job_queue
Create Date: 2026-12-20 03:40:00
"""

from collections.abc import Sequence
from datetime import UTC, datetime

import sqlalchemy as sa
from alembic import op

revision: str = "0017_audit_mac"
down_revision: str | None = "0016_job_queue"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

GENESIS_HASH = "0" * 64

PG_APPEND_ONLY = """
CREATE FUNCTION audit_anchors_append_only() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    RAISE EXCEPTION 'audit_anchors is append-only: % refused', TG_OP
        USING ERRCODE = 'insufficient_privilege';
END
$$;
CREATE TRIGGER audit_anchors_no_update_delete BEFORE UPDATE OR DELETE ON audit_anchors
    FOR EACH ROW EXECUTE FUNCTION audit_anchors_append_only();
CREATE TRIGGER audit_anchors_no_truncate BEFORE TRUNCATE ON audit_anchors
    FOR EACH STATEMENT EXECUTE FUNCTION audit_anchors_append_only();
"""

SQLITE_APPEND_ONLY = (
    "CREATE TRIGGER audit_entries_no_replace BEFORE INSERT ON audit_entries "
    "WHEN EXISTS (SELECT 1 FROM audit_entries WHERE id = NEW.id OR hash = NEW.hash) "
    "BEGIN SELECT RAISE(ABORT, 'audit_entries is append-only: REPLACE refused'); END",
    "CREATE TRIGGER audit_anchors_no_update BEFORE UPDATE ON audit_anchors "
    "BEGIN SELECT RAISE(ABORT, 'audit_anchors is append-only: UPDATE refused'); END",
    "CREATE TRIGGER audit_anchors_no_delete BEFORE DELETE ON audit_anchors "
    "BEGIN SELECT RAISE(ABORT, 'audit_anchors is append-only: DELETE refused'); END",
    "CREATE TRIGGER audit_anchors_no_replace BEFORE INSERT ON audit_anchors "
    "WHEN EXISTS (SELECT 1 FROM audit_anchors WHERE id = NEW.id) "
    "BEGIN SELECT RAISE(ABORT, 'audit_anchors is append-only: REPLACE refused'); END",
)


def upgrade() -> None:
    # ADD COLUMN with a constant default rewrites no row (no UPDATE trigger fires, no table copy)
    op.add_column(
        "audit_entries",
        sa.Column("chain_version", sa.SmallInteger(), server_default="1", nullable=False),
    )
    anchors = op.create_table(
        "audit_anchors",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("kind", sa.String(length=32), nullable=False),
        sa.Column("record_id", sa.Integer(), nullable=True),
        sa.Column("entries", sa.BigInteger().with_variant(sa.Integer(), "sqlite"), nullable=False),
        sa.Column("head", sa.String(length=64), nullable=False),
        sa.CheckConstraint(
            "kind IN ('switch', 'disposition_signature', 'stored_report')",
            name=op.f("ck_audit_anchors_kind"),
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_audit_anchors")),
    )
    if op.get_bind().dialect.name == "postgresql":
        op.execute(PG_APPEND_ONLY)
    else:
        for stmt in SQLITE_APPEND_ONLY:
            op.execute(stmt)
    conn = op.get_bind()
    head = conn.execute(
        sa.text("SELECT id, hash FROM audit_entries ORDER BY id DESC LIMIT 1")
    ).first()
    op.bulk_insert(
        anchors,
        [
            {
                "at": datetime.now(UTC),
                "kind": "switch",
                "record_id": None,
                "entries": int(head[0]) if head else 0,
                "head": str(head[1]) if head else GENESIS_HASH,
            }
        ],
    )


def downgrade() -> None:
    if op.get_bind().dialect.name == "postgresql":
        op.execute("DROP TRIGGER audit_anchors_no_truncate ON audit_anchors")
        op.execute("DROP TRIGGER audit_anchors_no_update_delete ON audit_anchors")
        op.execute("DROP FUNCTION audit_anchors_append_only()")
    else:
        op.execute("DROP TRIGGER audit_entries_no_replace")
    op.drop_table("audit_anchors")
    op.drop_column("audit_entries", "chain_version")
