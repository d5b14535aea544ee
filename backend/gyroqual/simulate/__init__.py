"""Virtual test bench: a parametric gyro model and drivers for the 11 procedures of clause 5.

- :mod:`gyroqual.simulate.model`: :class:`GyroParams` and the error terms (IEC 62047-20
  clause 5, IEEE 952 noise model).
- :mod:`gyroqual.simulate.procedures`: :func:`simulate` (one seeded run of a kind, with its
  canonical channels, meta JSON and truth per result key).
- :mod:`gyroqual.simulate.lot`: :func:`sample_unit` (unit-to-unit scatter of a lot).
"""

from gyroqual.simulate.lot import sample_unit
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import KINDS, SimulatedRun, simulate

__all__ = ["KINDS", "GyroParams", "SimulatedRun", "sample_unit", "simulate"]
