"""The ``limit``/``offset`` query parameters every list route takes, and id parameters."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Path, Query

from gyroqual.domain.pagination import DEFAULT_LIMIT, MAX_LIMIT
from gyroqual.limits import MAX_ID, NAME_MAX, NO_NUL

#: A row id in the path / as a query filter (1 .. 2**31 - 1, see ``MAX_ID``).
IdPath = Annotated[int, Path(ge=1, le=MAX_ID)]
IdQuery = Annotated[int | None, Query(ge=1, le=MAX_ID)]
#: An IEC item in the path (``4.4.21``).
ItemPath = Annotated[
    str, Path(pattern=r"^\d+(\.\d+)+$", max_length=16, description="IEC item, e.g. 4.4.21")
]
#: A name in the path (an import profile's): no NUL, at most ``NAME_MAX`` characters.
NamePath = Annotated[str, Path(min_length=1, max_length=NAME_MAX, pattern=NO_NUL)]

#: ``include_deleted``: list soft-deleted rows too (hidden by default).
IncludeDeleted = Annotated[bool, Query(description="soft-deleted rows too (hidden by default)")]

#: Text filters: no NUL character (PostgreSQL text cannot hold one), at most 100 characters.
TEXT_FILTER = r"^[^\x00]*$"


@dataclass(frozen=True)
class PageParams:
    limit: int
    offset: int


def _page_params(
    limit: int = Query(default=DEFAULT_LIMIT, ge=1, le=MAX_LIMIT, description="page size"),
    offset: int = Query(default=0, ge=0, le=MAX_ID, description="rows to skip"),
) -> PageParams:
    return PageParams(limit=limit, offset=offset)


PageDep = Annotated[PageParams, Depends(_page_params)]
