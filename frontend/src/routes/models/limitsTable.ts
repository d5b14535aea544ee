/**
 * The Models & limits table: every IEC item of Tables 2 to 4 with the model's current
 * datasheet limit, the item's mark for the chosen category (M mandatory, o optional,
 * n unnecessary: guide section 2) and a flag on mandatory items without a limit.
 */

import type { Schemas } from "../../api/client";

type Item = Schemas["CatalogueItemOut"];
type Limit = Schemas["LimitOut"];

export type Mark = "mandatory" | "optional" | "unnecessary" | "not applicable";

export const MARK_TEXT: Record<string, Mark> = { M: "mandatory", o: "optional", n: "unnecessary" };

export interface LimitRow {
  item: Item;
  limit: Limit | null;
  mark: Mark;
  /** Mandatory for the chosen category (and the model's output kind) but without a limit. */
  missing: boolean;
  /** Mandatory for the chosen category. */
  mandatory: boolean;
}

/** Numeric order of item codes: 4.4.2 before 4.4.10. */
export function compareItemCodes(a: string, b: string): number {
  const pa = a.split(".").map(Number);
  const pb = b.split(".").map(Number);
  for (let i = 0; i < Math.max(pa.length, pb.length); i++) {
    const d = (pa[i] ?? -1) - (pb[i] ?? -1);
    if (d !== 0) return d;
  }
  return 0;
}

/**
 * Rows for every catalogue item. `mandatoryCodes` is GET /catalogue/items?category=&output_kind=
 * (the server knows items that apply to analogue output only); the current (not superseded)
 * limit of each item is joined in.
 */
export function limitRows(
  items: readonly Item[],
  limits: readonly Limit[],
  category: 1 | 2 | 3,
  mandatoryCodes: ReadonlySet<string>,
): LimitRow[] {
  const current = new Map<string, Limit>();
  for (const l of limits) {
    if (l.superseded_at) continue;
    const prev = current.get(l.item_code);
    if (!prev || l.version > prev.version) current.set(l.item_code, l);
  }
  return [...items]
    .sort((a, b) => compareItemCodes(a.code, b.code))
    .map((item) => {
      const limit = current.get(item.code) ?? null;
      const mandatory = mandatoryCodes.has(item.code);
      let mark: Mark = MARK_TEXT[item.marks[String(category)] ?? ""] ?? "optional";
      // Marked M in the table but not required for this model's output kind (4.4.13).
      if (mark === "mandatory" && !mandatory) mark = "not applicable";
      if (mandatory) mark = "mandatory";
      return { item, limit, mark, mandatory, missing: mandatory && !limit };
    });
}

/** "3 of 33 mandatory items have no limit: 4.4.20, 4.4.21, 4.4.22" */
export function missingSummary(rows: readonly LimitRow[], category: number): string {
  const mandatory = rows.filter((r) => r.mandatory);
  const missing = mandatory.filter((r) => r.missing).map((r) => r.item.code);
  if (!mandatory.length) return `No item is mandatory for category ${category}.`;
  if (!missing.length)
    return `All ${mandatory.length} items mandatory for category ${category} have a datasheet limit.`;
  return `${missing.length} of ${mandatory.length} items mandatory for category ${category} have no datasheet limit: ${missing.join(", ")}.`;
}
