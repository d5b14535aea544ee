import { describe, expect, it } from "vitest";
import { ApiError } from "../../api/problem";
import {
  buildPlanBody,
  conditionText,
  draftFromPlan,
  fieldErrorsOf,
  normalizeField,
  type PlanDraft,
  parseCondition,
} from "./planForm";

describe("parseCondition: typed inputs of the Tables 5-8 conditions", () => {
  it("numbers, whole numbers, lists, tau ranges and choices", () => {
    expect(parseCondition("hold_time_s", " 60 ")).toEqual({ value: 60 });
    expect(parseCondition("t_base_degc", "-40.5")).toEqual({ value: -40.5 });
    expect(parseCondition("stability_samples", "100")).toEqual({ value: 100 });
    expect(parseCondition("stability_samples", "2.5")).toEqual({ error: 'not a whole number: "2.5"' });
    expect(parseCondition("frequencies_hz", "1, 5 ,10;20")).toEqual({ value: [1, 5, 10, 20] });
    expect(parseCondition("arw_tau_range_s", "0.1, 10")).toEqual({ value: [0.1, 10] });
    expect(parseCondition("arw_tau_range_s", "0.1")).toEqual({ error: "two numbers: lo, hi" });
    expect(parseCondition("rates_dps", "-10, 10")).toEqual({ error: "at least 3 values" });
    expect(parseCondition("gravity_orientation", "orthogonal")).toEqual({ value: "orthogonal" });
    expect(parseCondition("excitation", "sine")).toEqual({ error: "one of stepped_sine, chirp" });
  });
  it("refuses what is not a number, in words", () => {
    expect(parseCondition("hold_time_s", "60 s")).toEqual({ error: 'not a number: "60 s"' });
    expect(parseCondition("hold_time_s", "")).toEqual({ error: "enter a value (or remove the condition)" });
    expect(parseCondition("temperatures_degc", "-40, x")).toEqual({
      error: 'not a number: "x" (separate values with commas)',
    });
    expect(parseCondition("hold_time_s", "1e3")).toEqual({ value: 1000 });
  });
});

const plan = {
  id: 3,
  name: "qual",
  model_id: 2,
  version: 1,
  notes: "n",
  created_at: null,
  missing_items: [],
  measurements: [
    {
      id: 9,
      ordinal: 1,
      kind: "rate_sweep",
      label: "sweep",
      repeats: 1,
      conditions: { settle_time_s: 1, rates_dps: [-100, 0, 100], t_base_degc: 25 },
    },
  ],
};

describe("draft and body", () => {
  it("a plan's draft lists its conditions in the standard's order and back to the same body", () => {
    const d = draftFromPlan(plan);
    expect(d.measurements[0]?.conditions.map((c) => c.field)).toEqual(["t_base_degc", "rates_dps", "settle_time_s"]);
    expect(d.measurements[0]?.conditions[1]?.text).toBe("-100, 0, 100");
    expect(buildPlanBody(d)).toEqual({
      body: {
        name: "qual",
        model_id: 2,
        notes: "n",
        measurements: [
          {
            kind: "rate_sweep",
            label: "sweep",
            repeats: 1,
            conditions: { t_base_degc: 25, rates_dps: [-100, 0, 100], settle_time_s: 1 },
          },
        ],
      },
      errors: {},
    });
    expect(conditionText(null)).toBe("");
  });
  it("names each input that is not a value by its API path", () => {
    const d: PlanDraft = draftFromPlan(plan);
    d.name = " ";
    d.measurements[0]!.repeats = "two";
    d.measurements[0]!.conditions[0]!.text = "warm";
    expect(buildPlanBody(d)).toEqual({
      body: null,
      errors: {
        name: "a plan needs a name",
        "measurements[0].repeats": "a whole number of runs",
        "measurements[0].conditions.t_base_degc": 'not a number: "warm"',
      },
    });
  });
});

describe("API errors placed at their input", () => {
  it("a domain error names the condition (POST /plans, InvalidInput)", () => {
    const err = new ApiError(422, {
      title: "Invalid input",
      status: 422,
      detail: "measurements[1].conditions.hold_time_s: hold_time_s must be > 0, got -5.0",
      field: "measurements[1].conditions.hold_time_s",
    });
    expect(fieldErrorsOf(err)).toEqual({
      "measurements[1].conditions.hold_time_s": "hold_time_s must be > 0, got -5.0",
    });
  });
  it("a request validation error lists body paths", () => {
    const err = new ApiError(422, {
      title: "Invalid input",
      detail: "…",
      field: "body.measurements.0.repeats",
      errors: [
        { field: "body.measurements.0.repeats", message: "Input should be greater than or equal to 1" },
        { field: "body.name", message: "String should have at least 1 character" },
      ],
    });
    expect(fieldErrorsOf(err)).toEqual({
      "measurements[0].repeats": "Input should be greater than or equal to 1",
      name: "String should have at least 1 character",
    });
    expect(normalizeField("body.measurements.12.conditions")).toBe("measurements[12].conditions");
    expect(fieldErrorsOf(new Error("network"))).toEqual({});
  });
});
