"""Application settings, read from the environment with the ``GYROQUAL_`` prefix."""

from __future__ import annotations

import hashlib
import hmac
import os
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    """One settings object; see README "Settings" for every field."""

    model_config = SettingsConfigDict(env_prefix="GYROQUAL_", env_file=None, extra="ignore")

    mode: Literal["embedded", "deployment"] = Field(
        default="embedded",
        description="embedded: SQLite under var/, tasks in-process; deployment: PostgreSQL, Celery",
    )
    database_url: str = Field(
        default="sqlite:///var/gyroqual.db",
        description="SQLAlchemy URL; postgresql+psycopg://... in deployment",
    )
    broker_url: str = Field(default="redis://127.0.0.1:6379/0", description="Celery broker")
    data_dir: Path = Field(default=Path("var/data"), description="raw run files (by SHA-256)")
    max_upload_bytes: int = Field(default=2 * 1024**3, description="upload size limit")
    max_decompressed_bytes: int | None = Field(
        default=None,
        ge=1,
        description="limit on a run file's data decompressed (gzip bytes, Parquet pages' "
        "uncompressed size); default: max_upload_bytes",
    )
    secret_key: str = Field(default="embedded-demo-not-secret", description="session signing")
    audit_key: str | None = Field(
        default=None,
        description="HMAC-SHA256 key of the audit chain (kept out of the database); required "
        "in deployment mode; embedded mode derives one from the secret key",
    )
    decision_rule: Literal["simple", "guarded"] = Field(
        default="simple", description="ISO 14253-1 acceptance: simple or guarded"
    )
    condition_tolerances: dict[str, float] = Field(
        default_factory=dict,
        description="run conditions against the plan (ISO/IEC 17025 7.8.2.1): condition -> the "
        "allowed difference in its unit, replacing the default tolerance (docs/run-files.md)",
    )
    task_time_limit_s: int = Field(default=3600, description="hard time limit per analysis task")
    task_visibility_timeout_s: int | None = Field(
        default=None,
        description="Redis redelivery of an unacknowledged task (default: 2x the time limit)",
    )
    analyze_on_accept: bool = Field(
        default=True, description="enqueue analyze_run for every accepted upload"
    )
    lease_s: float = Field(
        default=60.0,
        gt=0,
        description="an analysis's lease; a run analyzing past it (a killed worker) is queued again",
    )
    heartbeat_s: float = Field(
        default=15.0, gt=0, description="how often a running analysis renews its lease"
    )
    sweep_every_s: float = Field(
        default=30.0, gt=0, description="how often the dispatcher re-queues expired leases"
    )
    dispatch_poll_s: float = Field(
        default=1.0, gt=0, description="how often the dispatcher looks for due jobs"
    )
    dispatch_retry_max_s: float = Field(
        default=30.0, gt=0, description="longest wait between failed sends of a job"
    )
    job_resend_s: float = Field(
        default=120.0,
        gt=0,
        description="a sent job no task started is sent again after this (doubling, at most 1 h)",
    )
    dispatch_in_app: bool = Field(
        default=True, description="the API process runs a dispatcher thread"
    )
    task_retry_base_s: float = Field(
        default=2.0, gt=0, description="first delay of a task retried after a database error"
    )
    task_retry_max_delay_s: float = Field(
        default=120.0, gt=0, description="longest delay between two retries of a task"
    )
    task_retry_total_s: float = Field(
        default=900.0, ge=0, description="a task retries database errors for this long in all"
    )
    session_max_age_s: int = Field(
        default=8 * 3600, ge=60, description="a browser session expires this long after login"
    )
    cookie_secure: bool = Field(
        default=False,
        description="mark the session cookies Secure (set it when served over TLS; requests "
        "that arrive over https get Secure cookies anyway)",
    )
    login_max_failures: int = Field(
        default=5, ge=1, description="failed logins in a row before an account is locked"
    )
    login_lockout_s: int = Field(
        default=60, ge=1, description="first lockout; doubles with each further failure"
    )
    login_rate_per_min: int = Field(
        default=10, ge=1, description="login attempts per minute from one client address"
    )
    rate_limit_url: str | None = Field(
        default=None,
        description="Redis URL of the rate-limit counts shared by the API processes in "
        "deployment mode (default: broker_url); embedded mode counts in process memory",
    )
    upload_rate_per_min: int = Field(
        default=120,
        ge=1,
        description="run uploads per minute from one client address or validated token",
    )
    upload_stall_timeout_s: float = Field(
        default=30.0,
        gt=0,
        description="an upload whose body sends no bytes this long is answered 408",
    )
    max_concurrent_uploads: int = Field(
        default=64, ge=1, description="uploads one API process receives at once (503 past it)"
    )
    max_concurrent_uploads_per_token: int = Field(
        default=8,
        ge=1,
        description="uploads of one station token or client received at once (429 past it)",
    )
    ready_min_free_bytes: int = Field(
        default=100 * 1024**2,
        ge=0,
        description="GET /ready fails when the data directory has less free space",
    )
    api_workers: int = Field(
        default=0,
        ge=0,
        description="API processes of make serve and docker-compose (0: one per core)",
    )
    disposition_signatures: Literal[1, 2] = Field(
        default=1, description="signatures a lot or DUT disposition needs to be signed (1 or 2)"
    )

    @property
    def api_processes(self) -> int:
        """API worker processes of ``make serve`` and docker-compose (``api_workers``, else
        one per core). Each is stateless: sessions, lockouts, runs and jobs live in the
        database and the broker, so any process answers any request."""
        return self.api_workers or os.cpu_count() or 1

    @property
    def decompressed_limit_bytes(self) -> int:
        """The decompressed-size limit in force (``max_decompressed_bytes``, else the upload
        limit: a file's data may not pass the upload limit however they are packed)."""
        if self.max_decompressed_bytes is not None:
            return self.max_decompressed_bytes
        return self.max_upload_bytes

    @property
    def tasks_in_process(self) -> bool:
        return self.mode == "embedded"

    def audit_mac_key(self) -> bytes:
        """The audit chain's MAC key: ``audit_key``, else (embedded demo) one derived from the
        secret key, as the session signing uses it. In deployment mode there is no default: a
        process without ``GYROQUAL_AUDIT_KEY`` (a dispatcher, a CLI command) refuses to write or
        verify entries rather than chain them under a key no other process has."""
        if self.audit_key:
            return self.audit_key.encode()
        if self.mode == "deployment":
            raise RuntimeError(
                "GYROQUAL_AUDIT_KEY must be set in deployment mode (the audit chain's MAC key)"
            )
        return hmac.new(self.secret_key.encode(), b"gyroqual audit chain", hashlib.sha256).digest()

    @field_validator("condition_tolerances")
    @classmethod
    def _known_conditions(cls, value: dict[str, float]) -> dict[str, float]:
        from gyroqual.domain.plans.deviations import tolerances_from

        tolerances_from(value)  # raises ValueError naming an unknown condition or bad width
        return value

    def check_safe(self) -> None:
        """Refuse unsafe settings outside the embedded demo."""
        if self.mode == "deployment" and self.secret_key == "embedded-demo-not-secret":
            raise RuntimeError("GYROQUAL_SECRET_KEY must be set in deployment mode")
        if self.mode == "deployment" and not self.audit_key:
            raise RuntimeError(
                "GYROQUAL_AUDIT_KEY must be set in deployment mode (the audit chain's MAC key)"
            )


@lru_cache
def get_settings() -> Settings:
    return Settings()
