"""The ``meta`` JSON of a run upload (REST ``meta`` part, CLI ``--meta`` file)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from gyroqual.analysis.conditions import ConditionError, Conditions, Device, OutputUnit
from gyroqual.limits import MAX_ITEMS, Code, DbId, Name, Notes, Reason
from gyroqual.runfiles.kinds import RunKind

#: Validates a conditions object against the dataclass (types, then its __post_init__ checks).
conditions_adapter: TypeAdapter[Conditions] = TypeAdapter(Conditions)


#: The member tags pydantic puts in the location of an ``id or name`` union's errors.
_UNION_TAGS = frozenset({"int", "str", "constrained-int", "constrained-str"})
#: A union member's type mismatch: noise beside the other member's real complaint.
_MEMBER_TYPE_ERRORS = frozenset({"int_type", "int_parsing", "string_type"})


def error_loc(error: Mapping[str, Any]) -> tuple[str | int, ...]:
    """The location of one pydantic error, down to the condition a range check refused
    (``conditions.latitude_deg``, not ``conditions``), without union member tags
    (``campaign``, not ``campaign.constrained-int``)."""
    loc = tuple(p for p in error["loc"] if p not in _UNION_TAGS)
    cause = (error.get("ctx") or {}).get("error")
    if isinstance(cause, ConditionError):
        return (*loc, cause.field)
    return loc


def field_name(loc: tuple[str | int, ...], root: str = "meta") -> str:
    """``meta.equipment[1]``, ``meta.conditions.latitude_deg``."""
    return root + "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in loc)


def meaningful_errors(errors: list[Any]) -> list[tuple[tuple[str | int, ...], str]]:
    """``(location, message)`` of each error, dropping a union member's type mismatch where
    the other member said what is wrong (2**63 as a campaign: "at most 2147483647", not
    also "not a string")."""
    located = [(error_loc(e), e) for e in errors]
    real = {loc for loc, e in located if e["type"] not in _MEMBER_TYPE_ERRORS}
    out: list[tuple[tuple[str | int, ...], str]] = []
    for loc, e in located:
        if e["type"] in _MEMBER_TYPE_ERRORS and loc in real:
            continue
        if (loc, str(e["msg"])) not in out:
            out.append((loc, str(e["msg"])))
    return out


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
    dut: Code = Field(min_length=1, description="DUT serial number")
    kind: RunKind
    campaign: DbId | Code | None = Field(default=None, description="campaign id or code")
    output_unit: OutputUnit = "dps"
    scale_factor: float | None = Field(
        default=None, description="output_unit per deg/s, to convert V or LSB output to deg/s"
    )
    conditions: Conditions = Field(default_factory=Conditions)
    equipment: list[DbId | Code] = Field(default_factory=list, max_length=MAX_ITEMS)
    notes: Notes = ""
    profile: Name | None = Field(default=None, description="name of a saved import profile")
    station: DbId | Name | None = Field(
        default=None, description="station id or name (where the profile is looked up)"
    )
    plan_measurement: DbId | None = Field(
        default=None, description="plan measurement id this run records (else from campaign)"
    )
    device: DeviceFacts | None = None
    attempt_reason: Reason | None = None

    def to_device(self, **overrides: Any) -> Device:
        facts = self.device.model_dump() if self.device else {}
        facts.update(overrides)
        return Device(
            output_unit=self.output_unit,
            scale_factor=self.scale_factor,
            scale_factor_source="meta" if self.scale_factor is not None else None,
            **facts,
        )
