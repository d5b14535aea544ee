"""Result types shared by every measurement family of clause 5.

A :class:`Result` is one characteristic of Table 4 (or a characteristic beyond the
standard, labelled so in its clause), with the unit, IEC item, clause and the inputs that
produced it. A result that the data cannot support is returned with ``status ==
"inconclusive"``, ``value`` possibly ``None`` and a ``reason``; it is never a silent number.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

#: The fixed unit vocabulary of results. Nothing else may appear in ``Result.unit``.
Unit = Literal[
    "deg/s",
    "deg/h",
    "deg/sqrt(h)",
    "deg/h/sqrt(h)",
    "%",
    "%/degC",
    "V/(deg/s)",
    "LSB/(deg/s)",
    "V",
    "LSB",
    "(deg/s)/degC",
    "(deg/s)/g",
    "Hz",
    "dB",
    "s",
    # Extensions of the list: an angle (quantisation noise Q, IEEE 952) and the
    # dimensionless scale factor of a device whose output is already in deg/s.
    "deg",
    "(deg/s)/(deg/s)",
    # Noise density of 5.4.5.1 (square root of the one-sided PSD, docs/standard-notes.md section 5).
    "(deg/s)/sqrt(Hz)",
]
UNITS: tuple[str, ...] = Unit.__args__  # type: ignore[attr-defined]

Status = Literal["ok", "inconclusive"]

#: An optional progress callback of a long analysis: called with the fraction done, 0..1,
#: non-decreasing, in steps (per family, per block of taus); 1.0 last.
Progress = Callable[[float], None]


def report(progress: Progress | None, fraction: float) -> None:
    """Call ``progress`` (when given) with ``fraction`` clipped to 0..1."""
    if progress is not None:
        progress(min(max(float(fraction), 0.0), 1.0))


def part(progress: Progress | None, lo: float, hi: float) -> Progress | None:
    """A callback for one step of a longer analysis: its 0..1 mapped onto ``lo``..``hi``."""
    if progress is None:
        return None
    return lambda f: report(progress, lo + (hi - lo) * min(max(f, 0.0), 1.0))


@dataclass(frozen=True)
class Result:
    """One computed characteristic.

    ``key`` is the stable result key (a public contract: extended, never renamed), ``item``
    the IEC item code of Table 4
    (``"4.4.20"``; ``""`` for beyond-the-standard results), ``clause`` the measuring clause
    (``"5.4.5.2"``, or ``"IEEE 952 C"`` for beyond-the-standard methods). ``uncertainty`` is
    a standard uncertainty in ``unit`` unless ``inputs["uncertainty_kind"]`` says otherwise
    (for example an Allan confidence interval). ``inputs`` holds the conditions and choices
    that produced the value (tau range, steps used, formula used); it must be JSON-serialisable.
    ``qualifier`` distinguishes several results of one key in one run (the held rate of
    ``scale_factor_stability``, say ``"x=100 deg/s"``).
    """

    key: str
    item: str
    clause: str
    value: float | None
    unit: Unit
    uncertainty: float | None = None
    inputs: Mapping[str, Any] = field(default_factory=dict)
    status: Status = "ok"
    reason: str | None = None
    qualifier: str | None = None

    def __post_init__(self) -> None:
        if self.unit not in UNITS:
            raise ValueError(f"unit {self.unit!r} is not in the result unit vocabulary")
        if self.status == "ok" and (self.value is None or not np.isfinite(self.value)):
            raise ValueError(f"result {self.key!r}: an ok result needs a finite value")
        if self.status == "inconclusive" and not self.reason:
            raise ValueError(f"result {self.key!r}: an inconclusive result needs a reason")


@dataclass(frozen=True)
class Series:
    """A named set of equal-length columns for a plot, with a unit per column.

    ``columns`` maps a column name (``"tau_s"``, ``"adev_dps"``, ``"f_hz"``) to a 1-D array;
    ``units`` maps the same names to unit strings (free text here: series units may be
    outside the result vocabulary, e.g. ``"(deg/s)^2/Hz"``).
    """

    name: str
    columns: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        lengths = {len(v) for v in self.columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"series {self.name!r}: columns differ in length {sorted(lengths)}")
        missing = set(self.columns) - set(self.units)
        if missing:
            raise ValueError(f"series {self.name!r}: no unit for columns {sorted(missing)}")

    def to_json(self) -> dict[str, Any]:
        """Plain lists, NaN as None, for JSON output."""
        return {
            "name": self.name,
            "columns": {
                k: [None if not np.isfinite(x) else float(x) for x in np.asarray(v, dtype=float)]
                for k, v in self.columns.items()
            },
            "units": dict(self.units),
            "meta": dict(self.meta),
        }


@dataclass(frozen=True)
class RunAnalysis:
    """Everything computed from one run: its results and its plot series."""

    kind: str
    results: tuple[Result, ...]
    series: Mapping[str, Series]
    algorithm_version: str

    def result(self, key: str, qualifier: str | None = None) -> Result:
        """The result with ``key`` (and ``qualifier`` when given); KeyError if absent."""
        for r in self.results:
            if r.key == key and (qualifier is None or r.qualifier == qualifier):
                return r
        raise KeyError(key)
