/**
 * The plan form: a draft of a test plan whose measurements carry the specified conditions of
 * IEC 62047-20 Tables 5 to 8 as typed inputs (numbers with their unit, lists, tau ranges,
 * choices), the request body POST /api/v1/plans takes, and the API's problem+json errors
 * mapped back to the input they name (`measurements[2].conditions.hold_time_s`).
 *
 * The types follow backend/gyroqual/analysis/conditions.py (Conditions); the range checks
 * (> 0, latitude within +/-90 deg, ...) are the API's, shown where it names the field.
 */

import type { Schemas } from "../../api/client";
import { ApiError } from "../../api/problem";
import { RUN_KINDS, type RunKind } from "../../api/runs";
import { CONDITION_INFO } from "../../lib/conditions";

export type ConditionType =
  | { type: "number" }
  | { type: "integer" }
  | { type: "numbers"; min?: number }
  | { type: "range" }
  | { type: "choice"; options: readonly string[] };

const NUM = { type: "number" } as const;
const INT = { type: "integer" } as const;
const LIST = { type: "numbers" } as const;
const RANGE = { type: "range" } as const;

/** The value type of every Conditions field (CONDITION_INFO holds label and table). */
export const CONDITION_TYPES: Record<string, ConditionType> = {
  t_base_degc: NUM,
  v_base_v: NUM,
  rates_dps: { type: "numbers", min: 3 },
  temperatures_degc: LIST,
  voltages_v: LIST,
  stability_sample_interval_s: NUM,
  stability_samples: INT,
  ambient_temp_degc: NUM,
  warmup_time_s: NUM,
  data_length_s: NUM,
  input_rate_dps: NUM,
  repeats: INT,
  reference_time_s: NUM,
  reference_output_band_dps: NUM,
  temp_step_degc: NUM,
  t_max_degc: NUM,
  t_min_degc: NUM,
  temp_steps_per_leg: INT,
  temp_tolerance_degc: NUM,
  hold_time_s: NUM,
  temp_ramp_degc_per_min: NUM,
  tilt_step_deg: NUM,
  gravity_orientation: { type: "choice", options: ["parallel", "orthogonal"] },
  excitation: { type: "choice", options: ["stepped_sine", "chirp"] },
  frequencies_hz: LIST,
  latitude_deg: NUM,
  input_axis: { type: "choice", options: ["up", "down", "horizontal"] },
  azimuth_deg: NUM,
  settle_time_s: NUM,
  sample_rate_hz: NUM,
  resolution_filter_s: NUM,
  humidity_pct: NUM,
  air_pressure_kpa: NUM,
  nominal_supply_v: NUM,
  arw_tau_range_s: RANGE,
  bias_instability_tau_range_s: RANGE,
  tau_grid: { type: "choice", options: ["octave", "decade", "octave+decade"] },
};

/** Every condition field, in the order of the standard's tables. */
export const CONDITION_FIELDS = Object.keys(CONDITION_INFO).filter((f) => f in CONDITION_TYPES);

export function conditionType(field: string): ConditionType {
  return CONDITION_TYPES[field] ?? NUM;
}

export interface ConditionDraft {
  field: string;
  text: string;
}

export interface MeasurementDraft {
  key: string;
  kind: RunKind;
  label: string;
  repeats: string;
  conditions: ConditionDraft[];
}

export interface PlanDraft {
  name: string;
  modelId: string;
  notes: string;
  measurements: MeasurementDraft[];
}

let keys = 0;
const newKey = () => `m${++keys}`;

/** A condition's stored value as the text of its input ("1, 5, 10" for a list). */
export function conditionText(value: unknown): string {
  if (value === null || value === undefined) return "";
  if (Array.isArray(value)) return value.map(String).join(", ");
  return String(value);
}

export function emptyMeasurement(kind: RunKind = "static"): MeasurementDraft {
  return { key: newKey(), kind, label: "", repeats: "1", conditions: [] };
}

export function draftFromPlan(plan: Schemas["PlanOut"]): PlanDraft {
  return {
    name: plan.name,
    modelId: String(plan.model_id),
    notes: plan.notes,
    measurements: plan.measurements.map((m) => ({
      key: newKey(),
      kind: (RUN_KINDS.some((k) => k.kind === m.kind) ? m.kind : "static") as RunKind,
      label: m.label,
      repeats: String(m.repeats),
      conditions: CONDITION_FIELDS.filter((f) => m.conditions[f] !== undefined && m.conditions[f] !== null)
        .concat(Object.keys(m.conditions).filter((f) => !(f in CONDITION_TYPES)))
        .map((field) => ({ field, text: conditionText(m.conditions[field]) })),
    })),
  };
}

const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;

function parseNumber(text: string): number | null {
  const t = text.trim();
  return NUMBER.test(t) ? Number(t) : null;
}

/** The typed value of a condition input, or the reason it is not one (in words). */
export function parseCondition(field: string, text: string): { value: unknown } | { error: string } {
  const t = conditionType(field);
  const raw = text.trim();
  if (!raw) return { error: "enter a value (or remove the condition)" };
  switch (t.type) {
    case "number": {
      const v = parseNumber(raw);
      return v === null ? { error: `not a number: "${raw}"` } : { value: v };
    }
    case "integer": {
      const v = parseNumber(raw);
      return v === null || !Number.isInteger(v) ? { error: `not a whole number: "${raw}"` } : { value: v };
    }
    case "numbers":
    case "range": {
      const parts = raw.split(/[\s,;]+/).filter(Boolean);
      const values = parts.map(parseNumber);
      const bad = parts.find((_, i) => values[i] === null);
      if (bad !== undefined) return { error: `not a number: "${bad}" (separate values with commas)` };
      if (t.type === "range" && values.length !== 2) return { error: "two numbers: lo, hi" };
      if (t.type === "numbers" && t.min && values.length < t.min) return { error: `at least ${t.min} values` };
      return { value: values };
    }
    case "choice":
      return t.options.includes(raw) ? { value: raw } : { error: `one of ${t.options.join(", ")}` };
  }
}

/** The path of one input in the API's terms, also the key of its error. */
export const paths = {
  measurement: (i: number) => `measurements[${i}]`,
  condition: (i: number, field: string) => `measurements[${i}].conditions.${field}`,
  part: (i: number, part: "kind" | "label" | "repeats" | "conditions") => `measurements[${i}].${part}`,
};

export type PlanBody = Schemas["PlanCreate"];

/** The POST /api/v1/plans body of a draft, or the errors of the inputs that are not values. */
export function buildPlanBody(draft: PlanDraft): { body: PlanBody | null; errors: Record<string, string> } {
  const errors: Record<string, string> = {};
  const name = draft.name.trim();
  if (!name) errors.name = "a plan needs a name";
  const modelId = Number(draft.modelId);
  if (!Number.isInteger(modelId) || modelId < 1) errors.model_id = "choose the model the plan qualifies";
  const measurements = draft.measurements.map((m, i) => {
    const repeats = parseNumber(m.repeats);
    if (repeats === null || !Number.isInteger(repeats)) errors[paths.part(i, "repeats")] = "a whole number of runs";
    const conditions: Record<string, unknown> = {};
    for (const c of m.conditions) {
      const parsed = parseCondition(c.field, c.text);
      if ("error" in parsed) errors[paths.condition(i, c.field)] = parsed.error;
      else conditions[c.field] = parsed.value;
    }
    return { kind: m.kind, label: m.label.trim(), repeats: repeats ?? 1, conditions };
  });
  if (Object.keys(errors).length) return { body: null, errors };
  return { body: { name, model_id: modelId, notes: draft.notes, measurements }, errors };
}

/**
 * "body.measurements.0.conditions" (a request validation error) and
 * "measurements[0].conditions.hold_time_s" (a domain error) both as the input path.
 */
export function normalizeField(field: string): string {
  return field.replace(/^body\./, "").replace(/\.(\d+)(?=\.|$)/g, "[$1]");
}

/**
 * The errors of an API answer by input path: each `errors` entry (422 request validation)
 * or the one `field` of a domain error, with the message stripped of the path it repeats.
 */
export function fieldErrorsOf(err: unknown): Record<string, string> {
  if (!(err instanceof ApiError) || !err.problem) return {};
  const p = err.problem;
  const out: Record<string, string> = {};
  const put = (field: string, message: string) => {
    const path = normalizeField(field);
    const name =
      field
        .split(/[.[\]]+/)
        .filter(Boolean)
        .at(-1) ?? field;
    const text = message.replace(new RegExp(`^${field.replace(/[.*+?^${}()|[\]\\]/g, "\\$&")}:\\s*`), "");
    out[path] = out[path] ? `${out[path]}; ${text}` : text || name;
  };
  if (Array.isArray(p.errors) && p.errors.length) {
    for (const e of p.errors) if (e.field) put(e.field, e.message ?? "");
  } else if (typeof p.field === "string" && p.field) {
    put(p.field, p.detail ?? "");
  }
  return out;
}

/** The errors that name no input of the form (shown above it). */
export function unplacedErrors(errors: Record<string, string>, known: (path: string) => boolean): string[] {
  return Object.entries(errors)
    .filter(([path]) => !known(path))
    .map(([path, msg]) => `${path}: ${msg}`);
}
