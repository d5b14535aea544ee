import { describe, expect, it } from "vitest";
import { type ConditionDeviation, conditionDeviations, deviationText } from "./deviations";

describe("deviations: a run's recorded conditions against its plan", () => {
  const run = {
    flags: [
      { code: "equipment_past_due", kind: "thermal_chamber", message: "past due" },
      {
        code: "condition_deviation",
        condition: "warmup_time_s",
        label: "warm-up time",
        planned: 60,
        recorded: 30,
        unit: "s",
        tolerance: "at least the planned value (short by at most 1 %)",
        message: "…",
      },
      {
        code: "condition_deviation",
        condition: "rates_dps",
        label: "rate levels",
        planned: [-100, 0, 100],
        recorded: [-100, 0, 99],
        unit: "deg/s",
        tolerance: "as many levels as planned",
      },
    ],
  };
  it("keeps the condition deviations only, with both values", () => {
    const found = conditionDeviations(run);
    expect(found.map((d) => d.condition)).toEqual(["warmup_time_s", "rates_dps"]);
    expect(found[0]).toMatchObject({ planned: 60, recorded: 30, unit: "s" });
  });
  it("writes both values with the unit of the field", () => {
    const [warmup, rates] = conditionDeviations(run) as [ConditionDeviation, ConditionDeviation];
    expect(deviationText(warmup)).toBe("warm-up time: planned 60 s, recorded 30 s");
    expect(deviationText(rates)).toContain("recorded");
    expect(deviationText(rates)).toContain("99");
  });
  it("a run without flags has none", () => {
    expect(conditionDeviations({ flags: [] })).toEqual([]);
  });
});
