/**
 * The typed API client. Paths, parameters and response bodies come from `schema.ts`, which is
 * generated from FastAPI's OpenAPI (`npm run gen:api`): no hand-written request types for
 * routes that exist. Every failure becomes an ApiError whose message is the problem text.
 */

import { ApiError } from "./problem";
import { buildQuery, fillPath, type QueryParams, remainingOffsets } from "./query";
import type { components, paths } from "./schema";
import { CSRF_HEADER, changesState, csrfToken, notifyUnauthorized } from "./session";

export type Schemas = components["schemas"];

type JsonBody<R> = R extends { content: { "application/json": infer B } } ? B : never;
type Ok<O> = O extends { responses: infer Rs }
  ? 200 extends keyof Rs
    ? JsonBody<Rs[200]>
    : 201 extends keyof Rs
      ? JsonBody<Rs[201]>
      : never
  : never;
type Params<O> = O extends { parameters: infer P } ? P : never;
type PathParams<O> = Params<O> extends { path: infer X } ? (X extends Record<string, unknown> ? X : never) : never;
type QueryOf<O> = Params<O> extends { query?: infer Q } ? Q : never;

/** Paths with a GET operation. */
export type GetPath = { [P in keyof paths]: paths[P] extends { get: object } ? P : never }[keyof paths];
/** Paths with a POST operation. */
export type PostPath = { [P in keyof paths]: paths[P] extends { post: object } ? P : never }[keyof paths];
export type GetOp<P extends GetPath> = paths[P]["get"];
export type PostOp<P extends PostPath> = paths[P]["post"];
/** The JSON body a GET of `P` answers with. */
export type GetResult<P extends GetPath> = Ok<GetOp<P>>;

export interface RequestOptions<O> {
  path?: PathParams<O> extends never ? undefined : PathParams<O>;
  query?: QueryOf<O>;
  signal?: AbortSignal;
}

async function readBody(res: Response): Promise<unknown> {
  const type = res.headers.get("content-type") ?? "";
  if (res.status === 204) return null;
  if (type.includes("json")) {
    try {
      return await res.json();
    } catch {
      return null;
    }
  }
  return res.text();
}

/** fetch `url`; a non-2xx answer throws an ApiError carrying the problem document. */
export async function request(url: string, init: RequestInit = {}): Promise<unknown> {
  const headers = new Headers(init.headers);
  headers.set("Accept", "application/json, application/problem+json");
  if (changesState(init.method)) headers.set(CSRF_HEADER, csrfToken());
  const res = await fetch(url, { ...init, headers });
  const body = await readBody(res);
  notifyUnauthorized(res.status, url);
  if (!res.ok) throw new ApiError(res.status, body, res.statusText);
  return body;
}

function url(template: string, opts: { path?: unknown; query?: unknown }): string {
  return (
    fillPath(template, opts.path as Record<string, string | number> | undefined) +
    buildQuery(opts.query as QueryParams | undefined)
  );
}

/** GET a typed route: `apiGet("/api/v1/lots/{lot_id}", { path: { lot_id: 3 } })`. */
export async function apiGet<P extends GetPath>(path: P, opts: RequestOptions<GetOp<P>> = {}): Promise<GetResult<P>> {
  return (await request(url(path, opts), { signal: opts.signal })) as GetResult<P>;
}

type PostBody<O> = O extends { requestBody: { content: { "application/json": infer B } } } ? B : never;

/** POST JSON to a typed route. */
export async function apiPost<P extends PostPath>(
  path: P,
  body: PostBody<PostOp<P>>,
  opts: RequestOptions<PostOp<P>> = {},
): Promise<Ok<PostOp<P>>> {
  return (await request(url(path, opts), {
    method: "POST",
    signal: opts.signal,
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  })) as Ok<PostOp<P>>;
}

/** A paginated list answer of the API ({items, total, limit, offset}). */
export interface Page<T> {
  items: T[];
  total: number;
  limit: number;
  offset: number;
}

/** Paths whose GET answers a page ({items, total, limit, offset}). */
export type PagedPath = { [P in GetPath]: GetResult<P> extends Page<unknown> ? P : never }[GetPath];
/** The row type of a paged GET. */
export type PageItem<P extends PagedPath> = GetResult<P> extends Page<infer I> ? I : never;

/**
 * Every row of a paginated GET, reading `pageSize` rows per request (the API caps `limit` at
 * 500), the later pages in parallel once the first has told the total.
 */
export async function fetchAllPages<P extends PagedPath>(
  path: P,
  opts: RequestOptions<GetOp<P>> & { pageSize?: number } = {},
): Promise<{ items: PageItem<P>[]; total: number }> {
  type T = PageItem<P>;
  const pageSize = opts.pageSize ?? 500;
  const query = { ...(opts.query as object), limit: pageSize, offset: 0 };
  const first = (await request(url(path, { path: opts.path, query }), { signal: opts.signal })) as Page<T>;
  const rest = await Promise.all(
    remainingOffsets(first.total, pageSize, first.items.length).map(
      (offset) =>
        request(url(path, { path: opts.path, query: { ...query, offset } }), {
          signal: opts.signal,
        }) as Promise<Page<T>>,
    ),
  );
  return { items: first.items.concat(...rest.map((p) => p.items)), total: first.total };
}
