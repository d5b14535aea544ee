/**
 * The specified conditions each run kind's analysis reads (IEC 62047-20 Tables 5 to 8 and the
 * clauses named in CONDITION_INFO; field names as backend/gyroqual/analysis/conditions.py
 * `Conditions`, units in the names), in the order the standard's tables list them: the upload
 * form offers these fields for the chosen kind, typed (routes/plans/planForm.ts
 * CONDITION_TYPES) and prefilled with the plan measurement's values.
 */

import type { RunKind } from "../api/runs";
import { CONDITION_INFO } from "./conditions";

const AMBIENT = ["humidity_pct", "air_pressure_kpa"];

export const KIND_CONDITIONS: Record<RunKind, readonly string[]> = {
  rate_sweep: [
    "t_base_degc",
    "v_base_v",
    "rates_dps",
    "temperatures_degc",
    "voltages_v",
    "hold_time_s",
    "settle_time_s",
  ],
  rate_hold: ["t_base_degc", "rates_dps", "stability_sample_interval_s", "stability_samples", "settle_time_s"],
  cross_axis: ["t_base_degc", "input_rate_dps", "settle_time_s"],
  static: [
    "t_base_degc",
    "ambient_temp_degc",
    "warmup_time_s",
    "data_length_s",
    "latitude_deg",
    "input_axis",
    "azimuth_deg",
    "tau_grid",
    "arw_tau_range_s",
    "bias_instability_tau_range_s",
  ],
  power_cycles: ["t_base_degc", "repeats", "warmup_time_s", "data_length_s"],
  power_on: ["t_base_degc", "reference_time_s", "data_length_s", "reference_output_band_dps"],
  thermal: [
    "t_base_degc",
    "t_max_degc",
    "t_min_degc",
    "temp_step_degc",
    "temp_steps_per_leg",
    "temp_tolerance_degc",
    "hold_time_s",
    "temp_ramp_degc_per_min",
  ],
  supply_steps: ["t_base_degc", "v_base_v", "voltages_v", "hold_time_s", "settle_time_s"],
  tilt: ["t_base_degc", "gravity_orientation", "tilt_step_deg", "hold_time_s", "settle_time_s"],
  frequency_response: ["excitation", "frequencies_hz", "input_rate_dps", "settle_time_s"],
  resolution: ["t_base_degc", "rates_dps", "resolution_filter_s", "settle_time_s"],
};

/** The fields of the form for `kind`: the kind's own, then any other the plan measurement
 * states (so nothing the plan sets is hidden), then the ambient record of 5.4.6. */
export function formFields(kind: string, planned: Record<string, unknown>): string[] {
  const own = KIND_CONDITIONS[kind as RunKind] ?? [];
  const order = Object.keys(CONDITION_INFO);
  const rank = (f: string) => (order.includes(f) ? order.indexOf(f) : order.length);
  const extra = Object.keys(planned)
    .filter((f) => !own.includes(f) && planned[f] !== null && planned[f] !== undefined)
    .sort((a, b) => rank(a) - rank(b) || a.localeCompare(b));
  const fields = [...own, ...extra];
  for (const f of AMBIENT) if (!fields.includes(f)) fields.push(f);
  return fields;
}
