import { describe, expect, it } from "vitest";
import { RUN_KINDS } from "../api/runs";
import { CONDITION_TYPES } from "../routes/plans/planForm";
import { CONDITION_INFO } from "./conditions";
import { formFields, KIND_CONDITIONS } from "./kindConditions";

describe("upload form: the conditions of each run kind", () => {
  it("covers every run kind with typed, labelled Conditions fields", () => {
    for (const { kind } of RUN_KINDS) {
      expect(KIND_CONDITIONS[kind].length).toBeGreaterThan(0);
      for (const f of KIND_CONDITIONS[kind]) {
        expect(CONDITION_TYPES[f], `${kind}: ${f} typed`).toBeDefined();
        expect(CONDITION_INFO[f], `${kind}: ${f} labelled`).toBeDefined();
      }
    }
  });
  it("keeps the kind's fields first and adds what the plan states besides", () => {
    // a plan measurement may state a field its kind does not read (here sample_rate_hz)
    const f = formFields("resolution", { t_base_degc: 25, resolution_filter_s: 1, sample_rate_hz: 100 });
    expect(f.slice(0, 4)).toEqual(["t_base_degc", "rates_dps", "resolution_filter_s", "settle_time_s"]);
    expect(f).toContain("sample_rate_hz");
    expect(f.slice(-2)).toEqual(["humidity_pct", "air_pressure_kpa"]);
    expect(new Set(f).size).toBe(f.length);
  });
});
