"""Application settings, read from the environment with the ``GYROQUAL_`` prefix."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field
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
    secret_key: str = Field(default="embedded-demo-not-secret", description="session signing")
    decision_rule: Literal["simple", "guarded"] = Field(
        default="simple", description="ISO 14253-1 acceptance: simple or guarded"
    )
    task_time_limit_s: int = Field(default=3600, description="hard time limit per analysis task")
    task_visibility_timeout_s: int | None = Field(
        default=None,
        description="Redis redelivery of an unacknowledged task (default: 2x the time limit)",
    )
    analyze_on_accept: bool = Field(
        default=True, description="enqueue analyze_run for every accepted upload"
    )

    @property
    def tasks_in_process(self) -> bool:
        return self.mode == "embedded"

    def check_safe(self) -> None:
        """Refuse unsafe settings outside the embedded demo."""
        if self.mode == "deployment" and self.secret_key == "embedded-demo-not-secret":
            raise RuntimeError("GYROQUAL_SECRET_KEY must be set in deployment mode")


@lru_cache
def get_settings() -> Settings:
    return Settings()
