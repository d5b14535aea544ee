"""Earth-rate component along the input axis (IEC 62047-20 5.3.3.1 (24), with its erratum).

Private helper of the bias family. The standard prints ``4.178e-3 * cos(lat)`` for a
vertical input axis and ``4.178e-3 * sin(lat) * cos(az)`` for a horizontal one; sine and
cosine are swapped (docs/standard-notes.md section 4, erratum to (24)). With ``lat`` the geodetic
latitude, the Earth's rotation vector has the local components ``OMEGA * cos(lat)`` towards
north and ``OMEGA * sin(lat)`` towards the zenith, so the physical components are:

- input axis up: ``+OMEGA * sin(lat)``
- input axis down: ``-OMEGA * sin(lat)``
- input axis horizontal at azimuth ``az`` (north = 0, clockwise): ``OMEGA * cos(lat) * cos(az)``

The product uses the physical formula and keeps the printed one beside it so that the
report can state the deviation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from gyroqual.analysis.conditions import InputAxisOrientation

#: Earth's sidereal rotation rate (WGS 84), rad/s.
OMEGA_E_RAD_S = 7.292115e-5
#: The same in deg/s (4.178074e-3 deg/s = 15.041 deg/h).
OMEGA_E_DPS = math.degrees(OMEGA_E_RAD_S)
#: The constant the standard prints in (24), deg/s.
STANDARD_OMEGA_DPS = 4.178e-3


@dataclass(frozen=True)
class EarthRate:
    """The Earth-rate component along the input axis, with the formula that gave it.

    ``value_dps`` is the physical component (deg/s) and ``formula`` names it;
    ``standard_value_dps`` and ``standard_formula`` are what the standard's printed (24)
    would have given, for the report's deviation note.
    """

    value_dps: float
    formula: str
    standard_value_dps: float
    standard_formula: str
    latitude_deg: float
    input_axis: InputAxisOrientation
    azimuth_deg: float | None

    def as_inputs(self) -> dict[str, Any]:
        """JSON-serialisable record for ``Result.inputs``."""
        return {
            "earth_rate_dps": self.value_dps,
            "earth_rate_formula": self.formula,
            "earth_rate_standard_formula": self.standard_formula,
            "earth_rate_standard_value_dps": self.standard_value_dps,
            "latitude_deg": self.latitude_deg,
            "input_axis": self.input_axis,
            "azimuth_deg": self.azimuth_deg,
        }


def earth_rate_component(
    *,
    latitude_deg: float,
    input_axis: InputAxisOrientation,
    azimuth_deg: float | None = None,
) -> EarthRate:
    """Earth-rate component along the gyro input axis (IEC 62047-20 5.3.3.1 (24), erratum).

    Parameters
    ----------
    latitude_deg : geodetic latitude of the test site, deg, within [-90, 90].
    input_axis : ``"up"``, ``"down"`` or ``"horizontal"``.
    azimuth_deg : direction of a horizontal input axis, deg, north = 0, clockwise (east =
        90). Required for ``"horizontal"``, ignored otherwise.

    Returns
    -------
    EarthRate
        The physical component in deg/s and, for the deviation note, the standard's printed
        formula and its value (vertical: ``4.178e-3 cos(lat)`` for up, its negative for down;
        horizontal: ``4.178e-3 sin(lat) cos(az)``).

    Raises
    ------
    ValueError
        naming ``latitude_deg`` (not finite or outside [-90, 90]), ``input_axis`` (not one of
        the three) or ``azimuth_deg`` (missing or not finite for a horizontal axis).
    """
    if not math.isfinite(latitude_deg) or not -90.0 <= latitude_deg <= 90.0:
        raise ValueError(f"latitude_deg must be within [-90, 90], got {latitude_deg}")
    lat = math.radians(latitude_deg)
    if input_axis in ("up", "down"):
        sign = 1.0 if input_axis == "up" else -1.0
        s = "" if input_axis == "up" else "-"
        return EarthRate(
            value_dps=sign * OMEGA_E_DPS * math.sin(lat),
            formula=f"{s}OMEGA*sin(lat), OMEGA = 7.292115e-5 rad/s = 4.178074e-3 deg/s",
            standard_value_dps=sign * STANDARD_OMEGA_DPS * math.cos(lat),
            standard_formula=f"{s}4.178e-3*cos(lat) (as printed in (24), sine and cosine swapped)",
            latitude_deg=float(latitude_deg),
            input_axis=input_axis,
            azimuth_deg=None,
        )
    if input_axis == "horizontal":
        if azimuth_deg is None or not math.isfinite(azimuth_deg):
            raise ValueError(
                f"azimuth_deg is required (finite, north = 0) for a horizontal input axis, "
                f"got {azimuth_deg}"
            )
        az = math.radians(azimuth_deg)
        return EarthRate(
            value_dps=OMEGA_E_DPS * math.cos(lat) * math.cos(az),
            formula="OMEGA*cos(lat)*cos(az), OMEGA = 7.292115e-5 rad/s = 4.178074e-3 deg/s",
            standard_value_dps=STANDARD_OMEGA_DPS * math.sin(lat) * math.cos(az),
            standard_formula="4.178e-3*sin(lat)*cos(az) (as printed in (24), sine and cosine swapped)",
            latitude_deg=float(latitude_deg),
            input_axis=input_axis,
            azimuth_deg=float(azimuth_deg),
        )
    raise ValueError(f"input_axis must be 'up', 'down' or 'horizontal', got {input_axis!r}")
