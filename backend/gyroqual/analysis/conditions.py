"""Specified conditions of a measurement (IEC 62047-20 Tables 5 to 8, 5.4.6) and device facts.

These frozen dataclasses are the one definition of the conditions: the REST API and the CLI
validate a run's ``meta.conditions`` against :class:`Conditions` (pydantic validates a stdlib
dataclass from its annotations and then runs ``__post_init__``), the analysis reads them.
Every field is optional here; which ones a run kind needs is checked by the procedure that
uses it, with a ValueError naming the field.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

InputAxisOrientation = Literal["up", "down", "horizontal"]
GravityOrientation = Literal["parallel", "orthogonal"]
OutputUnit = Literal["V", "LSB", "dps"]
#: Tau grid of a static run's Allan series (5.4.5.2, 5.4.5.3): octave taus m = 2^k, 10 per
#: decade, or both (the default).
TauGridName = Literal["octave", "decade", "octave+decade"]


class ConditionError(ValueError):
    """A condition out of its range; ``field`` names it (``latitude_deg``), so a caller can
    point at ``meta.conditions.latitude_deg`` rather than the whole object."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(message)
        self.field = field


def _check_positive(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if value is not None and not value > 0:
            raise ConditionError(name, f"{name} must be > 0, got {value}")


def _check_non_negative(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if value is not None and value < 0:
            raise ConditionError(name, f"{name} must be >= 0, got {value}")


@dataclass(frozen=True)
class Conditions:
    """Specified conditions recorded with a run (Tables 5 to 8, 5.4.6).

    Units are in the names. ``rates_dps`` are x1..x(2n+1) of Table 5, CCW negative.
    ``settle_time_s`` is the part of each step (rate, temperature, tilt, frequency) dropped
    before averaging. ``latitude_deg``, ``input_axis`` and ``azimuth_deg`` (north = 0,
    clockwise) give the Earth-rate component of 5.3.3.1 (24).
    """

    # Table 5/7/8: reference conditions
    t_base_degc: float | None = None
    v_base_v: float | None = None
    # Table 5: scale factor
    rates_dps: tuple[float, ...] | None = None
    temperatures_degc: tuple[float, ...] | None = None
    voltages_v: tuple[float, ...] | None = None
    stability_sample_interval_s: float | None = None  # r of (10)
    stability_samples: int | None = None  # s of (10)
    # Table 6: bias
    ambient_temp_degc: float | None = None
    warmup_time_s: float | None = None
    data_length_s: float | None = None
    input_rate_dps: float | None = None
    repeats: int | None = None
    reference_time_s: float | None = None
    reference_output_band_dps: float | None = None  # start-up band of 5.3.3.9
    temp_step_degc: float | None = None
    # 5.3.4.4 e: the loop TBASE -> TMAX -> TBASE -> TMIN -> TBASE, each leg in m steps of
    # 1/m of that leg's own temperature change (so the hot and cold steps may differ)
    t_max_degc: float | None = None
    t_min_degc: float | None = None
    temp_steps_per_leg: int | None = None  # m of 5.3.4.4 e
    # chamber tolerance: a plateau whose mean is further than this from its planned level
    # is not that level (default min(1 degC, a quarter of the smallest level spacing))
    temp_tolerance_degc: float | None = None
    hold_time_s: float | None = None
    temp_ramp_degc_per_min: float | None = None
    tilt_step_deg: float | None = None
    gravity_orientation: GravityOrientation | None = None  # 5.3.4.5: input axis vs gravity
    # 5.5.5 frequency response: stepped-sine frequencies in order, or a chirp
    excitation: Literal["stepped_sine", "chirp"] | None = None
    frequencies_hz: tuple[float, ...] | None = None
    # Earth rate (5.3.3.1)
    latitude_deg: float | None = None
    input_axis: InputAxisOrientation | None = None
    azimuth_deg: float | None = None
    # Step handling and filters
    settle_time_s: float | None = None
    sample_rate_hz: float | None = None  # when a file has no `t` column
    resolution_filter_s: float | None = None  # 5.6: moving-average window stated with the result
    # 5.4.6 environment
    humidity_pct: float | None = None
    air_pressure_kpa: float | None = None
    nominal_supply_v: float | None = None
    # Allan tau-range overrides (5.4.5.2, 5.4.5.3); found automatically when absent
    arw_tau_range_s: tuple[float, float] | None = None
    bias_instability_tau_range_s: tuple[float, float] | None = None
    # Allan series tau grid (5.4.5); "octave+decade" when absent
    tau_grid: TauGridName | None = None

    def __post_init__(self) -> None:
        _check_positive(
            self,
            (
                "v_base_v",
                "stability_sample_interval_s",
                "stability_samples",
                "data_length_s",
                "repeats",
                "reference_time_s",
                "reference_output_band_dps",
                "temp_step_degc",
                "temp_steps_per_leg",
                "temp_tolerance_degc",
                "hold_time_s",
                "temp_ramp_degc_per_min",
                "sample_rate_hz",
                "resolution_filter_s",
                "nominal_supply_v",
                "air_pressure_kpa",
            ),
        )
        _check_non_negative(self, ("warmup_time_s", "settle_time_s", "humidity_pct"))
        if self.latitude_deg is not None and not -90 <= self.latitude_deg <= 90:
            raise ConditionError(
                "latitude_deg", f"latitude_deg must be within [-90, 90], got {self.latitude_deg}"
            )
        if self.humidity_pct is not None and self.humidity_pct > 100:
            raise ConditionError(
                "humidity_pct", f"humidity_pct must be <= 100, got {self.humidity_pct}"
            )
        if self.voltages_v is not None and any(v <= 0 for v in self.voltages_v):
            raise ConditionError("voltages_v", "voltages_v must all be > 0")
        for name in ("arw_tau_range_s", "bias_instability_tau_range_s"):
            rng = getattr(self, name)
            if rng is not None and not 0 < rng[0] < rng[1]:
                raise ConditionError(name, f"{name} must be (lo, hi) with 0 < lo < hi, got {rng}")
        if self.tau_grid is not None and self.tau_grid not in ("octave", "decade", "octave+decade"):
            raise ConditionError(
                "tau_grid",
                f"tau_grid must be 'octave', 'decade' or 'octave+decade', got {self.tau_grid!r}",
            )
        for name, bound, sign in (
            ("t_max_degc", self.t_base_degc, 1),
            ("t_min_degc", self.t_base_degc, -1),
        ):
            value = getattr(self, name)
            if value is not None and bound is not None and not sign * (value - bound) > 0:
                side = "above" if sign > 0 else "below"
                raise ConditionError(
                    name, f"{name} must be {side} t_base_degc ({bound}), got {value}"
                )
        if self.frequencies_hz is not None and any(f <= 0 for f in self.frequencies_hz):
            raise ConditionError("frequencies_hz", "frequencies_hz must all be > 0")
        if self.rates_dps is not None and len(self.rates_dps) < 3:
            raise ConditionError(
                "rates_dps", "rates_dps needs at least 3 rates (x1..x2n+1, n >= 1)"
            )

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


@dataclass(frozen=True)
class Device:
    """What the analysis needs to know about the device (from meta, or the model's datasheet).

    ``scale_factor`` converts output to deg/s: output_unit per deg/s (V/(deg/s), LSB/(deg/s));
    it is required for V or LSB output wherever a result is in deg/s, and never guessed.
    ``nominal_scale_factor`` is aTYP (4.4.2), ``nominal_bias`` the datasheet nominal bias in
    output units (4.4.10), ``frequency_band_hz`` the stated band (4.4.23) used for in-band noise.
    """

    output_unit: OutputUnit = "dps"
    scale_factor: float | None = None
    scale_factor_source: str | None = None  # "measured", "datasheet", "meta": recorded in inputs
    nominal_scale_factor: float | None = None
    nominal_bias: float | None = None
    ratiometric: bool = False
    measurement_range_dps: float | None = None
    frequency_band_hz: float | None = None

    def __post_init__(self) -> None:
        if self.output_unit not in ("V", "LSB", "dps"):
            raise ValueError(f"output_unit must be V, LSB or dps, got {self.output_unit!r}")
        for name in ("scale_factor", "nominal_scale_factor"):
            value = getattr(self, name)
            if value is not None and value == 0:
                raise ValueError(f"{name} must not be 0")
        _check_positive(self, ("measurement_range_dps", "frequency_band_hz"))
