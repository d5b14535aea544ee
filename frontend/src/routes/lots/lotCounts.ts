/**
 * Verdict counts of a lot as the API states them (`LotOut.counts`, `LotOut.yield_pct`): DUTs
 * that pass, fail or are incomplete (golden units counted apart, excluded from the yield), and
 * the first-pass and final yield in %. A yield the API does not know (a lot
 * without DUTs) stays null and is shown as absent, never as 0.
 */

import type { Schemas } from "../../api/client";

export interface LotCounts {
  pass: number;
  fail: number;
  incomplete: number;
  golden: number;
  /** DUTs counted in the yield (golden units excluded). */
  counted: number;
  /** % of the counted DUTs passing on their first attempts. */
  firstPassPct: number | null;
  /** % of the counted DUTs passing on their latest valid attempts. */
  finalPct: number | null;
}

function num(v: unknown): number | null {
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

export function lotCounts(lot: Pick<Schemas["LotOut"], "counts" | "yield_pct">): LotCounts {
  const { counts: c, yield_pct: y } = lot;
  return {
    pass: c.pass,
    fail: c.fail,
    incomplete: c.incomplete,
    golden: c.golden,
    counted: c.pass + c.fail + c.incomplete,
    firstPassPct: num(y.first_pass),
    finalPct: num(y.final),
  };
}
