/**
 * The Lots page's filters, kept in the URL (?model=2&state=active&q=L24&sort=lot_code&dir=asc)
 * so a filtered list is a link that survives a reload; and the API query they become.
 */

import type { SortDir } from "../../lib/sort";

export const LOT_STATES = ["none", "planned", "active", "complete", "closed"] as const;
export type LotStateFilter = (typeof LOT_STATES)[number] | "";

export const LOT_SORTS = [
  "lot_code",
  "part_number",
  "iec_category",
  "state",
  "dut_count",
  "pass",
  "fail",
  "incomplete",
  "yield",
  "first_pass",
  "received_on",
] as const;
export type LotSort = (typeof LOT_SORTS)[number];

export interface LotFilters {
  model: number | null;
  state: LotStateFilter;
  from: string;
  to: string;
  q: string;
  sort: LotSort;
  dir: SortDir;
}

export const DEFAULT_LOT_FILTERS: LotFilters = {
  model: null,
  state: "",
  from: "",
  to: "",
  q: "",
  sort: "received_on",
  dir: "desc",
};

const ISO_DATE = /^\d{4}-\d{2}-\d{2}$/;

/** Filters from a URL query; anything malformed falls back to the default, never throws. */
export function parseLotFilters(search: URLSearchParams): LotFilters {
  const model = Number(search.get("model"));
  const state = search.get("state") ?? "";
  const sort = search.get("sort") ?? "";
  const from = search.get("from") ?? "";
  const to = search.get("to") ?? "";
  return {
    model: Number.isInteger(model) && model > 0 ? model : null,
    state: (LOT_STATES as readonly string[]).includes(state) ? (state as LotStateFilter) : "",
    from: ISO_DATE.test(from) ? from : "",
    to: ISO_DATE.test(to) ? to : "",
    q: search.get("q") ?? "",
    sort: (LOT_SORTS as readonly string[]).includes(sort) ? (sort as LotSort) : DEFAULT_LOT_FILTERS.sort,
    dir: search.get("dir") === "asc" ? "asc" : search.get("dir") === "desc" ? "desc" : DEFAULT_LOT_FILTERS.dir,
  };
}

/** The URL query for filters, leaving out what equals the default (short links). */
export function lotFiltersToSearch(f: LotFilters): URLSearchParams {
  const s = new URLSearchParams();
  if (f.model !== null) s.set("model", String(f.model));
  if (f.state) s.set("state", f.state);
  if (f.from) s.set("from", f.from);
  if (f.to) s.set("to", f.to);
  if (f.q) s.set("q", f.q);
  if (f.sort !== DEFAULT_LOT_FILTERS.sort) s.set("sort", f.sort);
  if (f.dir !== DEFAULT_LOT_FILTERS.dir) s.set("dir", f.dir);
  return s;
}

/** The server-side filters of GET /api/v1/lots (the search is applied after, see matchesSearch). */
export function lotsApiQuery(f: LotFilters): {
  model_id?: number;
  state?: Exclude<LotStateFilter, "">;
  received_from?: string;
  received_to?: string;
} {
  return {
    ...(f.model !== null ? { model_id: f.model } : {}),
    ...(f.state ? { state: f.state } : {}),
    ...(f.from ? { received_from: f.from } : {}),
    ...(f.to ? { received_to: f.to } : {}),
  };
}

/**
 * Search by lot code (substring, any case) or by DUT serial: `lotIdsWithSerial` are the lots
 * holding a DUT whose serial is the search text (GET /api/v1/duts?serial=).
 */
export function matchesSearch(
  lot: { id: number; lot_code: string },
  q: string,
  lotIdsWithSerial: ReadonlySet<number>,
): boolean {
  const needle = q.trim().toLowerCase();
  if (!needle) return true;
  return lot.lot_code.toLowerCase().includes(needle) || lotIdsWithSerial.has(lot.id);
}

/** Clicking a header: same column flips the direction, another column sorts ascending. */
export function nextSort(f: LotFilters, column: LotSort): LotFilters {
  return f.sort === column ? { ...f, dir: f.dir === "asc" ? "desc" : "asc" } : { ...f, sort: column, dir: "asc" };
}
