"""The ``meta`` JSON of a run upload (REST ``meta`` part, CLI ``--meta`` file)."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from gyroqual.analysis.conditions import Conditions, Device, OutputUnit
from gyroqual.runfiles.kinds import RunKind

#: Validates a conditions object against the dataclass (types, then its __post_init__ checks).
conditions_adapter: TypeAdapter[Conditions] = TypeAdapter(Conditions)


class DeviceFacts(BaseModel):
    """Device facts for the CLI; the platform fills them from the DUT's model datasheet."""

    model_config = ConfigDict(extra="forbid")
    nominal_scale_factor: float | None = None
    nominal_bias: float | None = None
    ratiometric: bool = False
    measurement_range_dps: Annotated[float, Field(gt=0)] | None = None
    frequency_band_hz: Annotated[float, Field(gt=0)] | None = None


class RunMeta(BaseModel):
    """What a station says about a run file."""

    model_config = ConfigDict(extra="forbid")
    dut: str = Field(min_length=1, description="DUT serial number")
    kind: RunKind
    campaign: int | str | None = Field(default=None, description="campaign id or code")
    output_unit: OutputUnit = "dps"
    scale_factor: float | None = Field(
        default=None, description="output_unit per deg/s, to convert V or LSB output to deg/s"
    )
    conditions: Conditions = Field(default_factory=Conditions)
    equipment: list[int | str] = Field(default_factory=list)
    notes: str = ""
    profile: str | None = Field(default=None, description="name of a saved import profile")
    station: int | str | None = Field(
        default=None, description="station id or name (where the profile is looked up)"
    )
    plan_measurement: int | None = Field(
        default=None, description="plan measurement id this run records (else from campaign)"
    )
    device: DeviceFacts | None = None
    attempt_reason: str | None = None

    def to_device(self, **overrides: Any) -> Device:
        facts = self.device.model_dump() if self.device else {}
        facts.update(overrides)
        return Device(
            output_unit=self.output_unit,
            scale_factor=self.scale_factor,
            scale_factor_source="meta" if self.scale_factor is not None else None,
            **facts,
        )
