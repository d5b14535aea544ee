"""The page shape of every REST list: ``items``, ``total`` (rows matching), ``limit``, ``offset``."""

from __future__ import annotations

from typing import Generic, TypeVar

from pydantic import BaseModel, Field

from gyroqual.limits import MAX_ID, DbId

T = TypeVar("T")

#: Default and largest page size of the list routes.
DEFAULT_LIMIT = 50
MAX_LIMIT = 500

#: Ids are 32-bit integer keys on PostgreSQL (``gyroqual.limits``).
__all__ = ["DEFAULT_LIMIT", "MAX_ID", "MAX_LIMIT", "DbId", "Page"]


class Page(BaseModel, Generic[T]):
    items: list[T]
    total: int = Field(description="rows matching the filters, over all pages")
    limit: int
    offset: int
