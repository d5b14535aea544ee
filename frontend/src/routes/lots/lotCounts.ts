/**
 * Verdict counts of a lot, when the API gives them. LotOut carries `dut_count` today; the
 * qualification engine (issue 4) adds pass/fail/incomplete counts and yield. They are read
 * here from `counts: {pass, fail, incomplete}` and `yield_pct` (or `yield` as a fraction), and
 * shown as absent until then: an unknown count is never shown as 0.
 */

export interface LotCounts {
  pass: number | null;
  fail: number | null;
  incomplete: number | null;
  /** First-pass or final yield in %, as the API states it. */
  yieldPct: number | null;
}

function num(v: unknown): number | null {
  return typeof v === "number" && Number.isFinite(v) ? v : null;
}

export function lotCounts(lot: object): LotCounts {
  const l = lot as Record<string, unknown>;
  const c = (typeof l.counts === "object" && l.counts !== null ? l.counts : l) as Record<string, unknown>;
  const pass = num(c.pass ?? c.pass_count);
  const fail = num(c.fail ?? c.fail_count);
  const incomplete = num(c.incomplete ?? c.incomplete_count);
  let yieldPct = num(l.yield_pct);
  if (yieldPct === null && num(l.yield) !== null) yieldPct = (l.yield as number) * 100;
  if (yieldPct === null && pass !== null && fail !== null && incomplete !== null) {
    const judged = pass + fail + incomplete;
    yieldPct = judged > 0 ? (100 * pass) / judged : null;
  }
  return { pass, fail, incomplete, yieldPct };
}
