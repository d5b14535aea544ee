"""Cells of the CSV exports (``audit.csv``, ``report.csv``), safe to open in a spreadsheet.

A spreadsheet evaluates a cell that begins with ``=``, ``+``, ``-``, ``@``, a tab or a
carriage return as a formula (OWASP "CSV Injection"), so a DUT serial, a name or a reason
typed as ``=HYPERLINK(...)`` would run when a reviewer opens the export. Every *text* cell
that begins with one of those, or with ``'`` itself, gets one ``'`` in front; numbers are
written as numbers (``-0.25`` stays a negative number). The rule is reversible: drop one
leading ``'`` from a text cell to get the stored value (``docs/exports.md``).
"""

from __future__ import annotations

#: first characters a spreadsheet may read as the start of a formula (and the escape itself)
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r", "'")


def text_cell(value: str | None) -> str:
    """``value`` as a CSV text cell: ``'`` prefixed when it begins with a formula start."""
    if not value:
        return ""
    return "'" + value if value.startswith(FORMULA_STARTS) else value


def number_cell(value: float | int | None) -> str:
    """A number as its shortest exact text (``repr``), ``""`` for none; never escaped."""
    return "" if value is None else repr(value)
