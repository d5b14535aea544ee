/**
 * The audit page's filters, kept in the URL (?type=datasheet_limits&id=12&actor=system
 * &from=2026-12-01&to=2026-12-16&action=update&page=2), the API query they become (the same
 * query serves GET /api/v1/audit and the CSV export), and how an entry's change reads.
 */

export const AUDIT_ACTIONS = ["create", "update", "delete", "soft-delete"] as const;
export type AuditAction = (typeof AUDIT_ACTIONS)[number];

export const AUDIT_PAGE_SIZE = 50;

export interface AuditFilters {
  type: string;
  id: string;
  actor: string;
  from: string;
  to: string;
  action: AuditAction | "";
  page: number;
}

export const DEFAULT_AUDIT_FILTERS: AuditFilters = {
  type: "",
  id: "",
  actor: "",
  from: "",
  to: "",
  action: "",
  page: 1,
};

const ISO_DATE = /^\d{4}-\d{2}-\d{2}$/;

/** Filters from a URL query; anything malformed falls back to the default, never throws. */
export function parseAuditFilters(search: URLSearchParams): AuditFilters {
  const from = search.get("from") ?? "";
  const to = search.get("to") ?? "";
  const action = search.get("action") ?? "";
  const page = Number(search.get("page"));
  return {
    type: (search.get("type") ?? "").trim(),
    id: (search.get("id") ?? "").trim(),
    actor: (search.get("actor") ?? "").trim(),
    from: ISO_DATE.test(from) ? from : "",
    to: ISO_DATE.test(to) ? to : "",
    action: (AUDIT_ACTIONS as readonly string[]).includes(action) ? (action as AuditAction) : "",
    page: Number.isInteger(page) && page > 1 ? page : 1,
  };
}

/** The URL query for filters, leaving out what equals the default (short links). */
export function auditFiltersToSearch(f: AuditFilters): URLSearchParams {
  const s = new URLSearchParams();
  if (f.type) s.set("type", f.type);
  if (f.id) s.set("id", f.id);
  if (f.actor) s.set("actor", f.actor);
  if (f.from) s.set("from", f.from);
  if (f.to) s.set("to", f.to);
  if (f.action) s.set("action", f.action);
  if (f.page > 1) s.set("page", String(f.page));
  return s;
}

/** The day after an ISO date (the "to" date is inclusive; the API's `until` is exclusive). */
export function nextDay(iso: string): string {
  const d = new Date(`${iso}T00:00:00Z`);
  d.setUTCDate(d.getUTCDate() + 1);
  return d.toISOString().slice(0, 10);
}

export interface AuditApiQuery {
  record_type?: string;
  record_id?: string;
  actor?: string;
  since?: string;
  until?: string;
  action?: AuditAction;
}

/** The server-side filters (dates are whole UTC days, "to" included). */
export function auditApiQuery(f: AuditFilters): AuditApiQuery {
  return {
    ...(f.type ? { record_type: f.type } : {}),
    ...(f.id ? { record_id: f.id } : {}),
    ...(f.actor ? { actor: f.actor } : {}),
    ...(f.from ? { since: `${f.from}T00:00:00Z` } : {}),
    ...(f.to ? { until: `${nextDay(f.to)}T00:00:00Z` } : {}),
    ...(f.action ? { action: f.action } : {}),
  };
}

/** The CSV export link for the same filters (every matching entry, not one page). */
export function auditCsvHref(f: AuditFilters): string {
  const q = new URLSearchParams(auditApiQuery(f) as Record<string, string>).toString();
  return `/api/v1/audit.csv${q ? `?${q}` : ""}`;
}

/** A stored value as short text: null as "—", strings as is, the rest as JSON, cut at `max`. */
export function valueText(v: unknown, max = 80): string {
  if (v === null || v === undefined) return "—";
  const text = typeof v === "string" ? v : JSON.stringify(v);
  return text.length > max ? `${text.slice(0, max - 1)}…` : text;
}

export interface FieldChange {
  field: string;
  before: string | null;
  after: string | null;
}

/**
 * The fields an entry changed, in the order of its after (or before) values: a create lists
 * the values set (before null), a delete the values removed (after null).
 */
export function fieldChanges(
  before: Record<string, unknown> | null | undefined,
  after: Record<string, unknown> | null | undefined,
): FieldChange[] {
  const keys = [...Object.keys(after ?? {}), ...Object.keys(before ?? {})];
  return [...new Set(keys)].map((field) => ({
    field,
    before: before ? valueText(before[field]) : null,
    after: after ? valueText(after[field]) : null,
  }));
}
