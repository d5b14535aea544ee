"""``/catalogue``: the IEC 62047-20 item catalogue (Tables 2-4), limit definitions and run kinds."""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, Query

from gyroqual.api.access import router_access
from gyroqual.domain.catalogue import definitions, items, mandatory_items
from gyroqual.domain.catalogue.schemas import CatalogueItemOut, LimitDefinitionOut, RunKindOut
from gyroqual.runfiles.kinds import KINDS

router = APIRouter(prefix="/catalogue", tags=["catalogue"], dependencies=[router_access(write=())])


@router.get("/items", operation_id="list_catalogue_items")
def list_catalogue_items(
    category: int | None = Query(
        default=None, ge=1, le=3, description="with it, only the items mandatory for that category"
    ),
    output_kind: Literal["V", "LSB", "dps"] | None = Query(
        default=None, description="drops analogue-only items (4.4.13) for LSB/dps output"
    ),
    table: int | None = Query(default=None, ge=2, le=4, description="IEC table 2, 3 or 4"),
) -> list[CatalogueItemOut]:
    found = mandatory_items(category, output_kind) if category is not None else items()
    return [CatalogueItemOut.of(i) for i in found if table is None or i.table == table]


@router.get("/definitions", operation_id="list_limit_definitions")
def list_limit_definitions(
    item_code: str | None = Query(default=None, max_length=16, description="IEC item"),
) -> list[LimitDefinitionOut]:
    return [LimitDefinitionOut.of(d) for d in definitions(item_code)]


@router.get("/run-kinds", operation_id="list_run_kinds")
def list_run_kinds() -> list[RunKindOut]:
    """The run kinds (clause 5 procedures) with the columns a run file of each must and may
    hold (docs/run-files.md): the registry the parser and the analysis read."""
    return [RunKindOut.of(spec) for spec in KINDS.values()]
