/** Query strings for API calls and for page URLs (filters live in the URL: deep links). */

export type QueryValue = string | number | boolean | null | undefined;
export type QueryParams = Record<string, QueryValue | readonly QueryValue[]>;

function keep(v: QueryValue): v is string | number | boolean {
  if (v === null || v === undefined) return false;
  if (typeof v === "string") return v.trim() !== "";
  if (typeof v === "number") return Number.isFinite(v);
  return true;
}

/**
 * "?a=1&b=x%20y" from params, in key order; empty strings, null, undefined and NaN are left
 * out (an empty filter means "no filter"); arrays repeat the key (FastAPI list params).
 */
export function buildQuery(params: QueryParams | undefined): string {
  if (!params) return "";
  const q = new URLSearchParams();
  for (const [key, value] of Object.entries(params)) {
    const values = Array.isArray(value) ? value : [value as QueryValue];
    for (const v of values) if (keep(v)) q.append(key, typeof v === "string" ? v.trim() : String(v));
  }
  const s = q.toString();
  return s ? `?${s}` : "";
}

/** Fill `{name}` placeholders of an OpenAPI path template, each value URL-encoded. */
export function fillPath(template: string, params: Record<string, string | number> | undefined): string {
  return template.replace(/\{(\w+)\}/g, (_m, name: string) => {
    const v = params?.[name];
    if (v === undefined) throw new Error(`path parameter ${name} missing for ${template}`);
    return encodeURIComponent(String(v));
  });
}

/**
 * The offsets of every page after the first for `total` rows read `limit` at a time; when
 * the server returned fewer rows than asked (its own cap), its page size is the step.
 */
export function remainingOffsets(total: number, limit: number, firstCount: number): number[] {
  if (limit <= 0) throw new Error("limit must be > 0");
  const step = firstCount > 0 ? Math.min(limit, firstCount) : limit;
  const offsets: number[] = [];
  for (let off = firstCount; off < total; off += step) offsets.push(off);
  return offsets;
}
