"""Import profiles: how one station's own export maps onto the canonical run-file columns.

A profile is stored in the database (table ``import_profiles``) and named by ``meta.profile``;
the parser only sees this frozen dataclass, so the CLI can build one from a JSON file.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from gyroqual.runfiles.kinds import COLUMNS

Delimiter = Literal[",", ";", "\t"]
DecimalMark = Literal[".", ","]


@dataclass(frozen=True)
class ImportProfile:
    """Column renames, per-column scale and offset, delimiter and decimal mark of a station.

    Parameters
    ----------
    name
        Profile name (unique in the database).
    delimiter, decimal
        CSV field delimiter and decimal mark; ``None`` detects them from the file.
    renames
        File column name -> canonical column name (``{"Zeit_s": "t"}``).
    scale, offset
        Per canonical column: stored value = file value * scale + offset (``{"temp": 0.1}``
        for a logger writing tenths of a degree). ``axis`` cannot be scaled.
    ignore
        File columns to drop (otherwise an unknown column is rejected by name).
    """

    name: str = ""
    delimiter: Delimiter | None = None
    decimal: DecimalMark | None = None
    renames: Mapping[str, str] = field(default_factory=dict)
    scale: Mapping[str, float] = field(default_factory=dict)
    offset: Mapping[str, float] = field(default_factory=dict)
    ignore: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.delimiter is not None and self.delimiter not in (",", ";", "\t"):
            raise ValueError(f"delimiter must be ',', ';' or a tab, got {self.delimiter!r}")
        if self.decimal is not None and self.decimal not in (".", ","):
            raise ValueError(f"decimal must be '.' or ',', got {self.decimal!r}")
        if self.delimiter == "," and self.decimal == ",":
            raise ValueError("decimal ',' needs a delimiter other than ','")
        for source, target in self.renames.items():
            if target not in COLUMNS:
                raise ValueError(
                    f"renames: {source!r} -> {target!r}: {target!r} is not a canonical column "
                    f"({', '.join(COLUMNS)})"
                )
        for label, mapping in (("scale", self.scale), ("offset", self.offset)):
            for column, value in mapping.items():
                if column not in COLUMNS:
                    raise ValueError(f"{label}: {column!r} is not a canonical column")
                if column == "axis":
                    raise ValueError(f"{label}: the text column 'axis' cannot be scaled")
                if (
                    not isinstance(value, int | float)
                    or value != value
                    or abs(value) == float("inf")
                ):
                    raise ValueError(f"{label}[{column!r}] must be a finite number")
        for column, value in self.scale.items():
            if value == 0:
                raise ValueError(f"scale[{column!r}] must not be 0")
