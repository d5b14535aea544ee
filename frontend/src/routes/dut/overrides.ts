/**
 * Verdict overrides on the DUT page: which verdicts a reviewer may decide instead
 * of the computed one, the line that shows an override beside the computed verdict, and the
 * form field an API error names. Pure: the page fetches and posts.
 */

import type { Problem } from "../../api/problem";

export type OverrideVerdict = "pass" | "marginal" | "fail" | "inconclusive";
export const OVERRIDE_VERDICTS: OverrideVerdict[] = ["pass", "marginal", "fail", "inconclusive"];

/** The API's minimum reason length (domain/overrides/service.py MIN_REASON_CHARS). */
export const MIN_REASON_CHARS = 10;

export type OverrideField = "verdict" | "reason" | "password";

export interface OverrideLike {
  original_verdict: string;
  verdict: string;
  created_by_name: string;
  reason: string;
}

/** The verdicts an override may decide: every one but the computed (a not-measured item has none). */
export function overrideChoices(computed: string | null | undefined): OverrideVerdict[] {
  if (!computed || computed === "not_measured") return [];
  return OVERRIDE_VERDICTS.filter((v) => v !== computed);
}

/** "fail → pass, overridden by ada: NCR-7 fixture loose": the override beside the computed verdict. */
export function overrideText(o: OverrideLike): string {
  return `${o.original_verdict} → ${o.verdict}, overridden by ${o.created_by_name}: ${o.reason}`;
}

/** The form field a problem names ("reason", "body.reason", "password"...), null for none of them. */
export function problemField(p: Problem | null | undefined): OverrideField | null {
  const raw = typeof p?.field === "string" ? p.field : (p?.errors?.[0]?.field ?? "");
  const name = raw.replace(/^body\./, "");
  return name === "verdict" || name === "reason" || name === "password" ? name : null;
}

/** What is wrong with a reason (an override's or a withdrawal's), null when nothing. */
export function reasonProblem(reason: string): string | null {
  return reason.trim().length < MIN_REASON_CHARS
    ? `State why, in at least ${MIN_REASON_CHARS} characters (e.g. the NCR and what it found).`
    : null;
}

/** What is wrong with the form before it is sent, by field (empty: nothing). */
export function formProblems(form: {
  verdict: string;
  reason: string;
  password: string;
}): Partial<Record<OverrideField, string>> {
  const out: Partial<Record<OverrideField, string>> = {};
  if (!OVERRIDE_VERDICTS.includes(form.verdict as OverrideVerdict)) out.verdict = "Choose the verdict decided.";
  const reason = reasonProblem(form.reason);
  if (reason) out.reason = reason;
  if (!form.password) out.password = "Your password again: an override is signed like a disposition.";
  return out;
}
