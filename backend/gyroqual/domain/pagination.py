"""The page shape of every REST list: ``items``, ``total`` (rows matching), ``limit``, ``offset``."""

from __future__ import annotations

from typing import Annotated, Generic, TypeVar

from pydantic import BaseModel, Field

T = TypeVar("T")

#: Default and largest page size of the list routes.
DEFAULT_LIMIT = 50
MAX_LIMIT = 500

#: Ids are 32-bit integer keys on PostgreSQL; a larger number is refused as bad input (422)
#: instead of reaching the database as an out-of-range parameter.
MAX_ID = 2_147_483_647
DbId = Annotated[int, Field(ge=1, le=MAX_ID)]


class Page(BaseModel, Generic[T]):
    items: list[T]
    total: int = Field(description="rows matching the filters, over all pages")
    limit: int
    offset: int
