/**
 * Recorded conditions against the plan (ISO/IEC 17025 7.8.2.1): the `condition_deviation`
 * flags of a run (`RunOut.flags`, made at upload by backend/gyroqual/domain/plans/deviations.py;
 * docs/run-files.md "Recorded conditions against the plan"), each with the planned and the
 * recorded value, the unit and the tolerance applied.
 */

import { conditionLabel, conditionValue } from "./conditions";

export interface ConditionDeviation {
  condition: string;
  label: string;
  planned: unknown;
  recorded: unknown;
  unit: string;
  tolerance: string;
}

/** The `condition_deviation` flags of a run, typed; other flags (equipment) are left out. */
export function conditionDeviations(run: { flags: { [key: string]: unknown }[] }): ConditionDeviation[] {
  return run.flags
    .filter((f) => f.code === "condition_deviation" && typeof f.condition === "string")
    .map((f) => ({
      condition: f.condition as string,
      label: typeof f.label === "string" && f.label ? f.label : conditionLabel(f.condition as string),
      planned: f.planned,
      recorded: f.recorded,
      unit: typeof f.unit === "string" ? f.unit : "",
      tolerance: typeof f.tolerance === "string" ? f.tolerance : "",
    }));
}

/** "warm-up time: planned 60 s, recorded 30 s" (values with the unit the field name carries). */
export function deviationText(d: ConditionDeviation): string {
  return `${d.label}: planned ${conditionValue(d.condition, d.planned)}, recorded ${conditionValue(d.condition, d.recorded)}`;
}
