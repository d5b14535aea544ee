"""Split a record into plateaus of a stepped control channel (rate, temperature, tilt, supply).

Private helper of the clause 5 procedures: the tables and chambers of 5.1.4, 5.3.4 and 5.6.4
hold a set value for a while, then step; each plateau is averaged after its settling part.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Plateau:
    """Samples ``start:stop`` of the record where the control channel holds ``level``.

    ``settled_start`` is the first sample after the settling time; the steady part used for
    averaging is ``settled_start:stop``.
    """

    start: int
    stop: int
    settled_start: int
    level: float

    @property
    def steady(self) -> slice:
        return slice(self.settled_start, self.stop)

    @property
    def n_steady(self) -> int:
        return self.stop - self.settled_start


def find_plateaus(
    level: np.ndarray,
    *,
    t_s: np.ndarray | None = None,
    settle_time_s: float = 0.0,
    tolerance: float | None = None,
    min_samples: int = 2,
) -> tuple[Plateau, ...]:
    """Plateaus of a stepped channel, in time order.

    Parameters
    ----------
    level : the control channel (``rate`` in deg/s, ``temp`` in degC, ``tilt`` in deg, ...).
    t_s : sample times in s; needed when ``settle_time_s > 0``.
    settle_time_s : time dropped at the start of each plateau before averaging.
    tolerance : two neighbouring samples belong to one plateau when they differ by at most
        this; default 1e-6 of the channel's full span (set values are exact on a table,
        measured temperatures are not: pass the chamber's stability there).
    min_samples : plateaus with fewer steady samples are dropped (transitions of a ramp).

    Returns
    -------
    Plateaus with ``level`` the median of the steady part.

    Raises
    ------
    ValueError if ``level`` is empty or not finite, or ``t_s`` is missing or of another length.
    """
    level = np.asarray(level, dtype=float)
    if level.ndim != 1 or level.size == 0:
        raise ValueError("level must be a non-empty 1-D array")
    if not np.all(np.isfinite(level)):
        raise ValueError("level must be finite")
    if settle_time_s < 0:
        raise ValueError(f"settle_time_s must be >= 0, got {settle_time_s}")
    if settle_time_s > 0:
        if t_s is None:
            raise ValueError("t_s is required when settle_time_s > 0")
        t_s = np.asarray(t_s, dtype=float)
        if t_s.shape != level.shape:
            raise ValueError("t_s and level differ in length")
    if tolerance is None:
        span = float(np.ptp(level))
        tolerance = 1e-6 * span if span > 0 else 0.0
    breaks = np.flatnonzero(np.abs(np.diff(level)) > tolerance) + 1
    edges = np.concatenate(([0], breaks, [level.size]))
    plateaus = []
    for start, stop in itertools.pairwise(edges):
        settled = int(start)
        if settle_time_s > 0 and t_s is not None:
            settled = int(np.searchsorted(t_s, t_s[start] + settle_time_s, side="left"))
        if stop - settled >= min_samples:
            plateaus.append(
                Plateau(int(start), int(stop), settled, float(np.median(level[settled:stop])))
            )
    return tuple(plateaus)
