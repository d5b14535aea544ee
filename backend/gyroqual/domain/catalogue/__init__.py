"""The IEC 62047-20 item catalogue (Tables 2, 3, 4): package data, loaded by :mod:`.items`."""

from gyroqual.domain.catalogue.items import (
    IecItem,
    LimitDefinition,
    definitions,
    get_item,
    items,
    items_for_kind,
    mandatory_items,
    missing_items,
)

__all__ = [
    "IecItem",
    "LimitDefinition",
    "definitions",
    "get_item",
    "items",
    "items_for_kind",
    "mandatory_items",
    "missing_items",
]
