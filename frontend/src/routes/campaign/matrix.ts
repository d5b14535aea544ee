/**
 * Campaign matrix (DUT x plan measurement) with live cell states: the conditional GET that
 * polls it cheaply (the API's ETag `version`: 304 while nothing changed), the poll schedule,
 * and the state words, marks and summaries the page shows (colour is never the only signal).
 */

import type { GetResult } from "../../api/client";
import { ApiError } from "../../api/problem";

export type Matrix = GetResult<"/api/v1/campaigns/{campaign_id}/matrix">;
export type MatrixCell = Matrix["cells"][number];

/** The cell states of the API (backend/gyroqual/domain/analysis/matrix.py), in display order. */
export const CELL_STATES = ["pending", "uploaded", "analyzing", "pass", "fail", "error", "inconclusive"] as const;
export type CellState = (typeof CELL_STATES)[number];

/** Word, mark and meaning of each state (legend and cell text). */
export const STATE_INFO: Record<CellState, { mark: string; label: string; meaning: string }> = {
  pending: { mark: "○", label: "pending", meaning: "no run uploaded yet" },
  uploaded: { mark: "↥", label: "uploaded", meaning: "run stored, waiting for the analysis" },
  analyzing: { mark: "⟳", label: "analyzing", meaning: "a worker is analysing the run" },
  pass: { mark: "✓", label: "pass", meaning: "every judged item within its limit" },
  fail: { mark: "✗", label: "fail", meaning: "an item outside its limit" },
  error: { mark: "!", label: "error", meaning: "the analysis failed; see the run" },
  inconclusive: { mark: "?", label: "inconclusive", meaning: "analysed, an item could not be decided" },
};

export function cellState(state: string): CellState {
  return (CELL_STATES as readonly string[]).includes(state) ? (state as CellState) : "error";
}

/** A state still moving on its own (a worker will change it): the page polls faster. */
export function isInProgress(state: string): boolean {
  return state === "uploaded" || state === "analyzing";
}

/** How many cells are in each state. */
export function stateCounts(cells: readonly { state: string }[]): Record<CellState, number> {
  const counts = Object.fromEntries(CELL_STATES.map((s) => [s, 0])) as Record<CellState, number>;
  for (const c of cells) counts[cellState(c.state)] += 1;
  return counts;
}

export type RowState = "fail" | "error" | "in progress" | "incomplete" | "inconclusive" | "all pass";

/**
 * One DUT's measurements at a glance: a failing or erroneous cell first, then work under way,
 * then missing runs; "all pass" only when every measurement passed.
 */
export function rowState(cells: readonly { state: string }[]): RowState {
  const s = new Set(cells.map((c) => cellState(c.state)));
  if (s.has("fail")) return "fail";
  if (s.has("error")) return "error";
  if (s.has("uploaded") || s.has("analyzing")) return "in progress";
  if (s.has("pending") || cells.length === 0) return "incomplete";
  if (s.has("inconclusive")) return "inconclusive";
  return "all pass";
}

/** Poll periods: while a worker has work of this campaign, when idle, and the idle ceiling. */
export const POLL_ACTIVE_MS = 2_000;
export const POLL_IDLE_MS = 5_000;
export const POLL_IDLE_MAX_MS = 15_000;

/**
 * Delay before the next poll: fast while a cell is uploaded or analyzing, otherwise the idle
 * period doubling with each unchanged answer (a 304 costs two aggregate queries) up to the
 * ceiling, so an idle page of hundreds of DUTs asks rarely and a busy one follows the workers.
 */
export function pollDelayMs(cells: readonly { state: string }[], unchangedPolls: number): number {
  if (cells.some((c) => isInProgress(c.state))) return POLL_ACTIVE_MS;
  return Math.min(POLL_IDLE_MAX_MS, POLL_IDLE_MS * 2 ** Math.max(0, Math.min(unchangedPolls, 10)));
}

/** The element id of a cell, the fragment a link to one cell uses. */
export function cellId(dutId: number, planMeasurementId: number): string {
  return `cell-${dutId}-${planMeasurementId}`;
}

/** Where a click on a cell goes: its latest run, or the upload page prefilled for it. */
export function cellHref(
  cell: Pick<MatrixCell, "run_id" | "dut_id" | "plan_measurement_id">,
  ctx: { campaignId: number; serial: string; kind: string },
): string {
  if (cell.run_id !== null) return `/runs/${cell.run_id}`;
  const q = new URLSearchParams({
    dut: ctx.serial,
    kind: ctx.kind,
    campaign: String(ctx.campaignId),
    plan_measurement: String(cell.plan_measurement_id),
  });
  return `/runs/upload?${q.toString()}`;
}

/** Cells by "dut:measurement" for O(1) lookup while rendering the grid. */
export function indexCells(cells: readonly MatrixCell[]): Map<string, MatrixCell> {
  return new Map(cells.map((c) => [`${c.dut_id}:${c.plan_measurement_id}`, c]));
}

/**
 * GET the matrix unless it is unchanged since `etag`: resolves with the new matrix and its
 * ETag, or `null` on 304. Any other answer rejects with an ApiError (problem text).
 */
export async function fetchMatrixIfChanged(
  campaignId: number,
  etag: string | null,
  signal?: AbortSignal,
): Promise<{ matrix: Matrix; etag: string | null } | null> {
  const headers = new Headers({ Accept: "application/json, application/problem+json" });
  if (etag) headers.set("If-None-Match", etag);
  // no-store: the page does the revalidation itself, the 304 must reach it
  const res = await fetch(`/api/v1/campaigns/${campaignId}/matrix`, { headers, signal, cache: "no-store" });
  if (res.status === 304) return null;
  const type = res.headers.get("content-type") ?? "";
  const body: unknown = type.includes("json") ? await res.json().catch(() => null) : await res.text();
  if (!res.ok) throw new ApiError(res.status, body, res.statusText);
  return { matrix: body as Matrix, etag: res.headers.get("ETag") };
}
