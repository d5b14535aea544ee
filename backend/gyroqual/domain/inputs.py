"""``InputModel``: the base of every request body of the platform resources.

Unknown fields are refused (``extra="forbid"``) and no text may hold a NUL character:
PostgreSQL text cannot store one, so it would fail in the database instead of being named
as bad input.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, field_validator


class InputModel(BaseModel):
    model_config = ConfigDict(extra="forbid")

    @field_validator("*", mode="after")
    @classmethod
    def _no_nul(cls, value: Any) -> Any:
        if isinstance(value, str) and "\x00" in value:
            raise ValueError("text must not contain a NUL character")
        return value
