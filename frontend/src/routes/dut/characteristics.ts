/**
 * The rows of the DUT characteristics table: every item of IEC 62047-20 Table 4, grouped by
 * its measuring method (clause 5.1 scale factor ... 5.6 resolution), each with the current
 * datasheet limit, the result the verdict was decided on (value, uncertainty, unit, version,
 * source runs) and the item verdict. Pure: the page fetches, this joins.
 */

import type { Schemas } from "../../api/client";

type CatalogueItem = Schemas["CatalogueItemOut"];
type ItemVerdict = Schemas["ItemVerdictOut"];
type Result = Schemas["ResultOut"];
type Limit = Schemas["LimitOut"];
type Definition = Schemas["LimitDefinitionOut"];
export type Override = Schemas["VerdictOverrideOut"];

/** An item verdict as the API names it, plus "no_limit" for an item nobody judged. */
export type VerdictMark =
  "pass" | "marginal" | "fail" | "inconclusive" | "not_measured" | "no_limit" | "not_applicable";

/** Text and icon of each mark: never colour alone. */
export const VERDICT_TEXT: Record<VerdictMark, { icon: string; text: string }> = {
  pass: { icon: "✓", text: "pass" },
  marginal: { icon: "!", text: "marginal" },
  fail: { icon: "✗", text: "fail" },
  inconclusive: { icon: "?", text: "inconclusive" },
  not_measured: { icon: "○", text: "not measured" },
  no_limit: { icon: "–", text: "no limit" },
  not_applicable: { icon: "–", text: "not applicable" },
};

export function verdictMark(v: string | null | undefined): VerdictMark {
  return v && v in VERDICT_TEXT ? (v as VerdictMark) : "no_limit";
}

export interface CharacteristicRow {
  code: string;
  name: string;
  /** The measuring method's clause (catalogue), e.g. "5.1.3.6". */
  clause: string;
  /** The unit the catalogue states for the item. */
  unit: string;
  mandatory: boolean;
  limit: Limit | null;
  /** The limit's definition (how the datasheet defines the item), with its description. */
  definition: Definition | null;
  verdict: VerdictMark;
  reason: string;
  /** The decisive result (or, for an item without a verdict, the item's own result). */
  result: Result | null;
  /** The value judged, in the limit's unit, when that unit differs from the result's. */
  judged: { value: number; unit: string } | null;
  /** Runs the result came from: its own run, or the sources of a DUT-level result. */
  runIds: number[];
  /** The verdict the engine computed and stored (`verdict` is the effective one); null: no verdict row. */
  computedVerdict: string | null;
  /** The active override deciding `verdict`, if any. */
  override: Override | null;
  /** An earlier override that lapsed when the item was re-judged: look again. */
  lapsedOverride: Override | null;
}

export interface CharacteristicGroup {
  /** Clause of the measuring methods of the group ("5.1" ... "5.6"; "" without one). */
  clause: string;
  title: string;
  rows: CharacteristicRow[];
}

const GROUPS: { clause: string; title: string }[] = [
  { clause: "5.1", title: "Scale factor (5.1)" },
  { clause: "5.2", title: "Cross axis sensitivity (5.2)" },
  { clause: "5.3", title: "Bias (5.3)" },
  { clause: "5.4", title: "Output noise (5.4)" },
  { clause: "5.5", title: "Frequency band (5.5)" },
  { clause: "5.6", title: "Resolution (5.6)" },
  { clause: "", title: "Datasheet statements (no measuring method in clause 5)" },
];

/** "4.4.10" -> [4, 4, 10] for numeric ordering. */
export function itemOrder(code: string): number[] {
  return code.split(".").map((p) => Number(p));
}

export function compareItems(a: string, b: string): number {
  const x = itemOrder(a);
  const y = itemOrder(b);
  for (let i = 0; i < Math.max(x.length, y.length); i++) {
    const d = (x[i] ?? -1) - (y[i] ?? -1);
    if (d !== 0) return d;
  }
  return 0;
}

function groupOf(clause: string): string {
  const m = /^5\.\d/.exec(clause.trim());
  return m ? m[0] : "";
}

/** The runs a result came from: its run, or the `inputs.sources[].run_id` of a DUT-level one. */
export function sourceRuns(result: Result | null): number[] {
  if (!result) return [];
  if (result.run_id !== null) return [result.run_id];
  const sources = (result.inputs as { sources?: unknown }).sources;
  if (!Array.isArray(sources)) return [];
  const ids = sources
    .map((s) => (typeof s === "object" && s !== null ? (s as { run_id?: unknown }).run_id : undefined))
    .filter((id): id is number => typeof id === "number");
  return [...new Set(ids)].sort((a, b) => a - b);
}

/**
 * The result shown for an item nobody judged: the current, ok result of the item's first
 * result key (the standard's reading before an alternative qualifier), from the runs the
 * verdict would use (`runIds`; DUT-level results always count), the latest run first.
 */
function unjudgedResult(item: CatalogueItem, results: Result[], runIds: Set<number> | null): Result | null {
  const keys = item.result_keys;
  const candidates = results.filter(
    (r) =>
      r.item === item.code &&
      r.superseded_at === null &&
      r.status === "ok" &&
      (r.run_id === null || runIds === null || runIds.has(r.run_id)),
  );
  candidates.sort((a, b) => {
    const ka = keys.indexOf(a.key) < 0 ? keys.length : keys.indexOf(a.key);
    const kb = keys.indexOf(b.key) < 0 ? keys.length : keys.indexOf(b.key);
    if (ka !== kb) return ka - kb;
    if ((a.qualifier === "") !== (b.qualifier === "")) return a.qualifier === "" ? -1 : 1;
    return (b.run_id ?? Number.MAX_SAFE_INTEGER) - (a.run_id ?? Number.MAX_SAFE_INTEGER);
  });
  return candidates[0] ?? null;
}

/**
 * Join the catalogue's Table 4 items with the DUT's item verdicts, results and the model's
 * current limits, grouped by measuring method.
 *
 * @param items   the catalogue (`GET /catalogue/items`); items of other tables are ignored
 * @param verdicts the DUT's item verdicts (`dut.items` of `GET /duts/{id}/verdicts`)
 * @param mandatory the item codes mandatory for the DUT's category (`dut.mandatory`)
 * @param results the DUT's results, every version (`GET /duts/{id}/results?all_versions=true`)
 * @param limits  the model's current limits (`GET /models/{id}/limits`)
 * @param definitions the limit definitions of the catalogue (`GET /catalogue/definitions`)
 * @param verdictRuns runs whose results the verdict uses (null: any)
 * @param outputKind the model's output ("V", "LSB", "dps"): analogue-only items (4.4.13) do
 *   not apply to a digital or deg/s output
 * @param overrides the DUT's verdict overrides (`overrides` of `GET /duts/{id}/verdicts`): an
 *   item's active one and its lapsed one are put on its row
 */
export function characteristicGroups(args: {
  items: CatalogueItem[];
  verdicts: ItemVerdict[];
  mandatory: string[];
  results: Result[];
  limits: Limit[];
  definitions: Definition[];
  verdictRuns?: number[] | null;
  outputKind?: string | null;
  overrides?: Override[];
}): CharacteristicGroup[] {
  const byId = new Map(args.results.map((r) => [r.id, r]));
  const overrides = new Map((args.overrides ?? []).map((o) => [o.id, o]));
  const verdicts = new Map(args.verdicts.map((v) => [v.item, v]));
  const runSet = args.verdictRuns ? new Set(args.verdictRuns) : null;
  const mandatory = new Set(args.mandatory);
  const rows: CharacteristicRow[] = args.items
    .filter((i) => i.table === 4)
    .sort((a, b) => compareItems(a.code, b.code))
    .map((item) => {
      const v = verdicts.get(item.code);
      const limit =
        args.limits.find((l) => (v?.limit_id != null ? l.id === v.limit_id : l.item_code === item.code)) ?? null;
      const defName = v?.definition ?? limit?.definition ?? null;
      const definition =
        defName === null
          ? null
          : (args.definitions.find((d) => d.item_code === item.code && d.definition === defName) ?? null);
      const result = v
        ? v.result_id != null
          ? (byId.get(v.result_id) ?? null)
          : null
        : unjudgedResult(item, args.results, runSet);
      const judged =
        v && result && typeof v.value === "number" && v.unit && v.unit !== result.unit
          ? { value: v.value, unit: v.unit }
          : null;
      const notApplicable = !v && item.applies_to === "analogue" && !!args.outputKind && args.outputKind !== "V";
      const verdict: VerdictMark = v ? verdictMark(v.verdict) : notApplicable ? "not_applicable" : "no_limit";
      const reason =
        v?.reason ??
        (notApplicable
          ? `applies to analogue (V) output only; this model's output is ${args.outputKind}`
          : !groupOf(item.clause)
            ? "datasheet statement: no measuring method in clause 5"
            : mandatory.has(item.code)
              ? "mandatory for the category, but the datasheet states no limit to judge against"
              : "the datasheet states no limit: not judged");
      return {
        code: item.code,
        name: item.name,
        clause: item.clause,
        unit: item.unit,
        mandatory: mandatory.has(item.code),
        limit,
        definition,
        verdict,
        reason,
        result,
        judged,
        runIds: sourceRuns(result),
        computedVerdict: v ? (v.computed_verdict ?? v.verdict) : null,
        override: v?.override_id != null ? (overrides.get(v.override_id) ?? null) : null,
        lapsedOverride: v?.lapsed_override_id != null ? (overrides.get(v.lapsed_override_id) ?? null) : null,
      };
    });
  return GROUPS.map((g) => ({ ...g, rows: rows.filter((r) => groupOf(r.clause) === g.clause) })).filter(
    (g) => g.rows.length > 0,
  );
}

/** The verdict counts of the judged rows, for the summary line above the table. */
export function verdictCounts(groups: CharacteristicGroup[]): Record<VerdictMark, number> {
  const out: Record<VerdictMark, number> = {
    pass: 0,
    marginal: 0,
    fail: 0,
    inconclusive: 0,
    not_measured: 0,
    no_limit: 0,
    not_applicable: 0,
  };
  for (const g of groups) for (const r of g.rows) out[r.verdict] += 1;
  return out;
}
