/**
 * Re-analysis of a run (`POST /runs/{id}/reanalyze` with a reason): a new result version is
 * made and the old one marked superseded. The API may answer at once
 * (200 with the new `version`) or queue the work (202; the run goes queued -> analyzing ->
 * analyzed or failed): then the run's results are polled until a version newer than the one
 * before is there, or the run failed.
 */

export interface RunResultsLike {
  status: string;
  error_message?: string | null;
  results: { version: number }[];
}

export interface ReanalyzeOutcome {
  status: string;
  /** The new result version, or null when the analysis failed or did not finish in time. */
  version: number | null;
  error: string | null;
}

export interface ReanalyzeDeps {
  /** POST the reason; resolves with the JSON body of a 2xx answer, throws otherwise. */
  post: (reason: string) => Promise<unknown>;
  /** The run's results (`GET /runs/{id}/results?all_versions=true`). */
  getResults: () => Promise<RunResultsLike>;
  sleep?: (ms: number) => Promise<void>;
  /** Called with each status seen while waiting (queued, analyzing, ...). */
  onStatus?: (status: string) => void;
}

export function latestVersion(results: { version: number }[]): number {
  return results.reduce((m, r) => Math.max(m, r.version), 0);
}

const sleepMs = (ms: number) => new Promise<void>((res) => setTimeout(res, ms));

/**
 * Re-analyse and wait for the outcome.
 *
 * @param previousVersion the run's latest result version before the request (0: none)
 * @param opts.intervalMs polling interval while the work is queued (default 1 s)
 * @param opts.timeoutMs give up waiting after this long (default 10 min); the outcome then
 *   has version null and the status last seen
 */
export async function reanalyze(
  reason: string,
  previousVersion: number,
  deps: ReanalyzeDeps,
  opts: { intervalMs?: number; timeoutMs?: number } = {},
): Promise<ReanalyzeOutcome> {
  const body = (await deps.post(reason)) as (Partial<RunResultsLike> & { version?: number | null }) | null;
  if (body && typeof body.status === "string" && (body.status === "analyzed" || body.status === "failed")) {
    if (typeof body.version === "number" || body.status === "failed") {
      return {
        status: body.status,
        version: body.status === "failed" ? null : (body.version ?? null),
        error: body.error_message ?? null,
      };
    }
  }
  const sleep = deps.sleep ?? sleepMs;
  const interval = opts.intervalMs ?? 1000;
  const deadline = Date.now() + (opts.timeoutMs ?? 600_000);
  let status = typeof body?.status === "string" ? body.status : "queued";
  deps.onStatus?.(status);
  while (Date.now() <= deadline) {
    await sleep(interval);
    const now = await deps.getResults();
    status = now.status;
    deps.onStatus?.(status);
    if (status === "failed") return { status, version: null, error: now.error_message ?? null };
    const v = latestVersion(now.results);
    if (status === "analyzed" && v > previousVersion) return { status, version: v, error: null };
  }
  return { status, version: null, error: `no new version after waiting; the run is ${status}` };
}
