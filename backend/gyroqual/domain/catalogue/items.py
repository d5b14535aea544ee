"""Load the IEC item catalogue (``iec_items.csv``) and the limit-definition vocabulary.

The catalogue restates IEC 62047-20 Tables 2, 3 and 4 (read as docs/standard-notes.md
section 1 says): per item
its code, name, table, which of min/typ/max it uses (``spec``), the mark per category
(M mandatory, o optional, n unnecessary; Table 1 categories 1 consumer, 2 industrial,
3 aerospace), unit, measuring clause, the result keys of the analysis that measure it and
the run kinds that produce those results. It is data, edited as CSV, not code.

``limit_definitions.csv`` is the vocabulary of ``datasheet_limits.definition``: where
vendors state one item in different ways (4.4.21 bias instability as the Allan minimum / 0.664
of IEC 5.4.5.3 or as the raw minimum; 4.4.20 ARW from the Allan curve at tau = 1 s or as a
noise density; 4.4.6 linearity in % of full scale or absolute), the definition names which
and which result key a limit so defined is compared with.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cache
from importlib import resources
from typing import Any, Literal

from gyroqual.runfiles.kinds import RunKind

Mark = Literal["M", "o", "n"]
Spec = Literal["min", "typ", "max"]
MARKS: tuple[Mark, ...] = ("M", "o", "n")
SPECS: tuple[Spec, ...] = ("min", "typ", "max")


@dataclass(frozen=True)
class IecItem:
    """One item of IEC 62047-20 Table 2, 3 or 4 (clause 4)."""

    code: str
    name: str
    table: int
    spec: tuple[Spec, ...]
    marks: tuple[Mark, Mark, Mark]
    unit: str
    clause: str
    result_keys: tuple[str, ...]
    run_kinds: tuple[RunKind, ...]
    needs: tuple[str, ...]
    applies_to: Literal["all", "analogue"]
    note: str

    def mark(self, category: int) -> Mark:
        """The mark of category 1, 2 or 3 (Table 1)."""
        if category not in (1, 2, 3):
            raise ValueError(f"category must be 1, 2 or 3, got {category!r}")
        return self.marks[category - 1]

    def applies(self, output_kind: str | None) -> bool:
        """False for an analogue-only item (4.4.13) on a digital or deg/s output part."""
        return self.applies_to == "all" or output_kind in (None, "V")

    def is_mandatory(self, category: int, output_kind: str | None = None) -> bool:
        return self.mark(category) == "M" and self.applies(output_kind)

    @property
    def measurable(self) -> bool:
        """True when a run kind of clause 5 measures the item (else a datasheet statement)."""
        return bool(self.run_kinds)


@dataclass(frozen=True)
class LimitDefinition:
    """One value of ``datasheet_limits.definition`` for an item."""

    item_code: str
    definition: str
    result_keys: tuple[str, ...]
    unit: str
    description: str


def _rows(name: str) -> list[dict[str, str]]:
    text = resources.files(__package__).joinpath(name).read_text(encoding="utf-8")
    return list(csv.DictReader(io.StringIO(text)))


def _split(cell: str) -> tuple[str, ...]:
    return tuple(cell.split())


def _item(row: dict[str, str], line: int) -> IecItem:
    where = f"iec_items.csv line {line} ({row.get('code')})"
    marks = (row["cat1"], row["cat2"], row["cat3"])
    if any(m not in MARKS for m in marks):
        raise ValueError(f"{where}: marks must be M, o or n, got {marks}")
    spec = _split(row["spec"])
    if any(s not in SPECS for s in spec):
        raise ValueError(f"{where}: spec must be among min typ max, got {row['spec']!r}")
    try:
        kinds = tuple(RunKind(k) for k in _split(row["run_kinds"]))
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None
    if row["applies_to"] not in ("all", "analogue"):
        raise ValueError(f"{where}: applies_to must be all or analogue")
    return IecItem(
        code=row["code"],
        name=row["name"],
        table=int(row["table"]),
        spec=spec,  # type: ignore[arg-type]
        marks=marks,  # type: ignore[arg-type]
        unit=row["unit"],
        clause=row["clause"],
        result_keys=_split(row["result_keys"]),
        run_kinds=kinds,
        needs=_split(row["needs"]),
        applies_to=row["applies_to"],  # type: ignore[arg-type]
        note=row["note"],
    )


@cache
def _catalogue() -> dict[str, IecItem]:
    out: dict[str, IecItem] = {}
    for line, row in enumerate(_rows("iec_items.csv"), start=2):
        item = _item(row, line)
        if item.code in out:
            raise ValueError(f"iec_items.csv line {line}: duplicate code {item.code}")
        out[item.code] = item
    return out


@cache
def _definitions() -> tuple[LimitDefinition, ...]:
    cat = _catalogue()
    out = []
    for line, row in enumerate(_rows("limit_definitions.csv"), start=2):
        if row["item_code"] not in cat:
            raise ValueError(f"limit_definitions.csv line {line}: unknown item {row['item_code']}")
        out.append(
            LimitDefinition(
                item_code=row["item_code"],
                definition=row["definition"],
                result_keys=_split(row["result_key"]),
                unit=row["unit"],
                description=row["description"],
            )
        )
    return tuple(out)


def items() -> tuple[IecItem, ...]:
    """Every catalogue item in table order."""
    return tuple(_catalogue().values())


def get_item(code: str) -> IecItem | None:
    """The item of ``code`` (e.g. ``"4.4.20"``), or None if the catalogue has no such item."""
    return _catalogue().get(code)


def mandatory_items(category: int, output_kind: str | None = None) -> tuple[IecItem, ...]:
    """Items marked M for ``category``; analogue-only items dropped for V-less output kinds."""
    return tuple(i for i in items() if i.is_mandatory(category, output_kind))


def items_for_kind(kind: RunKind | str) -> tuple[IecItem, ...]:
    """Items a run of ``kind`` measures."""
    k = RunKind(kind)
    return tuple(i for i in items() if k in i.run_kinds)


def definitions(item_code: str | None = None) -> tuple[LimitDefinition, ...]:
    """The definition vocabulary, all or for one item."""
    return tuple(d for d in _definitions() if item_code is None or d.item_code == item_code)


def missing_items(
    *,
    category: int,
    output_kind: str | None,
    measurements: Iterable[tuple[str, Mapping[str, Any]]],
) -> tuple[IecItem, ...]:
    """Mandatory, measurable items that no measurement of a plan can produce.

    ``measurements`` are (run kind, conditions dict) pairs. An item is produced when one
    measurement has one of its run kinds and sets every condition the item ``needs`` (the
    multi-run items 4.4.4 and 4.4.5 need the temperatures / voltages of Table 5). Items
    without a measuring method (Tables 2, 3 and 4.4.1) are datasheet statements and are not
    asked of a plan.
    """
    plan = [(RunKind(k), dict(c)) for k, c in measurements]
    missing = []
    for item in mandatory_items(category, output_kind):
        if not item.measurable:
            continue
        if not any(
            kind in item.run_kinds and all(cond.get(n) not in (None, [], ()) for n in item.needs)
            for kind, cond in plan
        ):
            missing.append(item)
    return tuple(missing)
