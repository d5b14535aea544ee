"""Explicit unit conversion between a result's unit and a datasheet limit's unit.

Verdicts (IEC 62047-20 clause 4, Table 4 items judged with the methods of clause 5) compare
a measured value with a datasheet limit that may be written in another, compatible unit:
deg/h against deg/s (4.4.21), deg/sqrt(h) against (deg/h)/sqrt(Hz) (5.4.5.2 (29)), ppm
against % (4.4.6), (deg/s)/(m/s^2) against (deg/s)/g (4.4.16). Each unit is a dimension and
a factor to that dimension's base unit; only units of one dimension convert, by a pure factor
(no offsets). Anything else raises :class:`IncompatibleUnits`, so no value is silently
compared across dimensions (V against deg/s needs a scale factor, which is a measurement,
not a unit conversion).

The conversion between deg/sqrt(h) and (deg/s)/sqrt(Hz) is dimensional only:
1 (deg/s)/sqrt(Hz) = 1 deg/sqrt(s) = 60 deg/sqrt(h) = 3600 (deg/h)/sqrt(Hz). A one-sided
noise density of white rate noise is sqrt(2) times the ARW N (IEC 62047-20 5.4.5.1,
docs/standard-notes.md section 5); that
is a convention, not a unit, and is never applied here: the limit row's ``definition``
selects the like-with-like result instead (noise density against noise density).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Standard gravity (CGPM 1901), m/s^2 per g.
G0_M_S2 = 9.80665


class IncompatibleUnits(ValueError):
    """The two units measure different quantities (or one of them is unknown)."""


@dataclass(frozen=True)
class UnitInfo:
    """A unit: its dimension name and the factor that takes a value to the base unit."""

    dimension: str
    factor: float


_DEG_PER_RAD = 180.0 / math.pi

# dimension -> {unit spelling: factor to base}; the base unit has factor 1 and is listed first.
_TABLE: dict[str, dict[str, float]] = {
    "angular rate": {
        "deg/s": 1.0,
        "dps": 1.0,
        "°/s": 1.0,
        "deg/h": 1.0 / 3600.0,
        "°/h": 1.0 / 3600.0,
        "deg/min": 1.0 / 60.0,
        "mdeg/s": 1e-3,
        "mdps": 1e-3,
        "rad/s": _DEG_PER_RAD,
        "mrad/s": _DEG_PER_RAD * 1e-3,
        "deg/s rms": 1.0,
    },
    # angle random walk / rate noise density: deg/sqrt(s) == (deg/s)/sqrt(Hz)
    "rate noise density": {
        "deg/sqrt(s)": 1.0,
        "(deg/s)/sqrt(Hz)": 1.0,
        "deg/s/sqrt(Hz)": 1.0,
        "dps/sqrt(Hz)": 1.0,
        "(mdeg/s)/sqrt(Hz)": 1e-3,
        "mdps/sqrt(Hz)": 1e-3,
        "deg/sqrt(h)": 1.0 / 60.0,
        "°/sqrt(h)": 1.0 / 60.0,
        "(deg/h)/sqrt(Hz)": 1.0 / 3600.0,
        "deg/h/sqrt(Hz)": 1.0 / 3600.0,
        "(rad/s)/sqrt(Hz)": _DEG_PER_RAD,
        "rad/sqrt(s)": _DEG_PER_RAD,
    },
    # rate random walk: deg/s^(3/2)
    "rate random walk": {
        "(deg/s)/sqrt(s)": 1.0,
        "deg/s/sqrt(s)": 1.0,
        "deg/s/sqrt(h)": 1.0 / 60.0,
        "deg/h/sqrt(h)": 1.0 / (3600.0 * 60.0),
        "(deg/h)/sqrt(h)": 1.0 / (3600.0 * 60.0),
    },
    "ratio": {
        "1": 1.0,
        "fraction": 1.0,
        "(deg/s)/(deg/s)": 1.0,
        "%": 1e-2,
        "% of full scale": 1e-2,
        "%FS": 1e-2,
        "% FS": 1e-2,
        "ppm": 1e-6,
        "ppm FS": 1e-6,
    },
    "ratio per temperature": {
        "1/degC": 1.0,
        "1/K": 1.0,
        "%/degC": 1e-2,
        "%/K": 1e-2,
        "%/°C": 1e-2,
        "ppm/degC": 1e-6,
        "ppm/K": 1e-6,
        "ppm/°C": 1e-6,
    },
    "rate per temperature": {
        "(deg/s)/degC": 1.0,
        "deg/s/degC": 1.0,
        "(deg/s)/K": 1.0,
        "deg/s/K": 1.0,
        "°/s/°C": 1.0,
        "(deg/h)/degC": 1.0 / 3600.0,
        "deg/h/degC": 1.0 / 3600.0,
        "(deg/h)/K": 1.0 / 3600.0,
        "(mdeg/s)/degC": 1e-3,
    },
    "rate per acceleration": {
        "(deg/s)/g": 1.0,
        "deg/s/g": 1.0,
        "(deg/h)/g": 1.0 / 3600.0,
        "deg/h/g": 1.0 / 3600.0,
        "(deg/s)/(m/s^2)": G0_M_S2,
        "deg/s/(m/s^2)": G0_M_S2,
    },
    "frequency": {"Hz": 1.0, "kHz": 1e3},
    "time": {"s": 1.0, "ms": 1e-3, "us": 1e-6, "min": 60.0, "h": 3600.0},
    "level": {"dB": 1.0},
    "voltage": {"V": 1.0, "mV": 1e-3},
    "count": {"LSB": 1.0},
    "voltage scale factor": {"V/(deg/s)": 1.0, "mV/(deg/s)": 1e-3},
    "count scale factor": {"LSB/(deg/s)": 1.0},
    "angle": {"deg": 1.0, "rad": _DEG_PER_RAD, "arcsec": 1.0 / 3600.0, "mrad": _DEG_PER_RAD * 1e-3},
}

_UNITS: dict[str, UnitInfo] = {
    spelling: UnitInfo(dim, factor)
    for dim, spellings in _TABLE.items()
    for spelling, factor in spellings.items()
}


def _norm(unit: str) -> str:
    return " ".join(unit.strip().split())


def unit_info(unit: str) -> UnitInfo:
    """Dimension and factor of ``unit``; :class:`IncompatibleUnits` if the unit is unknown."""
    info = _UNITS.get(_norm(unit))
    if info is None:
        raise IncompatibleUnits(f"unknown unit {unit!r}")
    return info


def known_units() -> tuple[str, ...]:
    """Every spelling the converter accepts."""
    return tuple(_UNITS)


def compatible(a: str, b: str) -> bool:
    """True when ``a`` and ``b`` are known units of the same dimension."""
    try:
        return unit_info(a).dimension == unit_info(b).dimension
    except IncompatibleUnits:
        return False


def conversion_factor(from_unit: str, to_unit: str) -> float:
    """The factor f with value[to_unit] = f * value[from_unit].

    Raises
    ------
    IncompatibleUnits
        When a unit is unknown or the two units are of different dimensions.
    """
    a, b = unit_info(from_unit), unit_info(to_unit)
    if a.dimension != b.dimension:
        raise IncompatibleUnits(
            f"cannot convert {from_unit!r} ({a.dimension}) to {to_unit!r} ({b.dimension})"
        )
    return a.factor / b.factor


def convert(value: float, from_unit: str, to_unit: str) -> float:
    """``value`` in ``from_unit`` expressed in ``to_unit`` (see :func:`conversion_factor`)."""
    return value * conversion_factor(from_unit, to_unit)


#: Items whose rates a datasheet states in deg/h (bias, its drifts and repeatability, bias
#: instability: IEC 62047-20 Table 4 lists them in deg/s, vendors quote them in deg/h; see
#: docs/standard-notes.md section 10).
_DEG_PER_HOUR_ITEMS = frozenset(
    {"4.4.11", "4.4.12", "4.4.14", "4.4.15", "4.4.16", "4.4.17", "4.4.21"}
)
_DEG_PER_HOUR = {
    "angular rate": "deg/h",
    "rate per acceleration": "(deg/h)/g",
    "rate per temperature": "(deg/h)/degC",
}


def datasheet_unit(unit: str, item_code: str | None = None) -> str:
    """The unit a datasheet states ``item_code``'s values in: deg/h (and (deg/h)/g,
    (deg/h)/degC) for the bias items, ``unit`` itself otherwise or when it is unknown."""
    if item_code not in _DEG_PER_HOUR_ITEMS:
        return unit
    try:
        return _DEG_PER_HOUR.get(unit_info(unit).dimension, unit)
    except IncompatibleUnits:
        return unit


def number(x: float) -> str:
    """A value as a datasheet prints it: four significant digits, no exponent for everyday
    magnitudes (0.0035, 4, 262, 1.2e-05 only below 1e-4)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    return f"{x:.4g}"


def limit_text(
    lower: float | None,
    upper: float | None,
    unit: str,
    *,
    magnitude: bool = False,
    typ: float | None = None,
) -> str:
    """A limit in words, in ``unit``: "±4 deg/h" (symmetric or a magnitude bound), "≤ 0.002 %",
    "≥ 262 Hz", "-10 to 250 deg/h", "typ 0.15 deg/sqrt(h)"."""
    if upper is not None and (magnitude or (lower is not None and math.isclose(-lower, upper))):
        return f"±{number(upper)} {unit}"
    if lower is not None and upper is not None:
        return f"{number(lower)} to {number(upper)} {unit}"
    if upper is not None:
        return f"≤ {number(upper)} {unit}"
    if lower is not None:
        return f"≥ {number(lower)} {unit}"
    return f"typ {number(typ)} {unit}" if typ is not None else "no limit"
