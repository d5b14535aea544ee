import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { ApiError } from "../../api/problem";
import {
  cellHref,
  cellState,
  type Matrix,
  POLL_ACTIVE_MS,
  POLL_IDLE_MAX_MS,
  POLL_IDLE_MS,
  pollDelayMs,
  rowState,
  stateCounts,
} from "./matrix";
import { MatrixPoller } from "./poller";

const cells = (...states: string[]) => states.map((state) => ({ state }));

describe("state summaries", () => {
  it("counts every state, unknown states as error", () => {
    const c = stateCounts(cells("pass", "pass", "fail", "pending", "weird"));
    expect(c).toEqual({ pending: 1, uploaded: 0, analyzing: 0, pass: 2, fail: 1, error: 1, inconclusive: 0 });
    expect(cellState("analyzing")).toBe("analyzing");
  });
  it("a DUT row: failures first, then work under way, then missing runs", () => {
    expect(rowState(cells("pass", "fail", "analyzing", "pending"))).toBe("fail");
    expect(rowState(cells("pass", "error", "pending"))).toBe("error");
    expect(rowState(cells("pass", "uploaded", "pending"))).toBe("in progress");
    expect(rowState(cells("pass", "pending"))).toBe("incomplete");
    expect(rowState(cells("pass", "inconclusive"))).toBe("inconclusive");
    expect(rowState(cells("pass", "pass"))).toBe("all pass");
    expect(rowState([])).toBe("incomplete");
  });
});

describe("poll schedule", () => {
  it("polls fast while a worker has a run of the campaign", () => {
    expect(pollDelayMs(cells("pass", "analyzing"), 7)).toBe(POLL_ACTIVE_MS);
    expect(pollDelayMs(cells("uploaded"), 0)).toBe(POLL_ACTIVE_MS);
  });
  it("idle: doubles with each unchanged answer up to the ceiling", () => {
    const idle = cells("pass", "pending");
    // 5 s, 10 s, then the 15 s ceiling
    expect([0, 1, 2, 3, 50].map((n) => pollDelayMs(idle, n))).toEqual([5_000, 10_000, 15_000, 15_000, 15_000]);
    expect(POLL_IDLE_MS).toBe(5_000);
    expect(POLL_IDLE_MAX_MS).toBe(15_000);
  });
});

describe("cell links", () => {
  it("a cell with a run opens the run; a pending one the upload page prefilled", () => {
    const ctx = { campaignId: 3, serial: "N2612-11", kind: "resolution" };
    expect(cellHref({ run_id: 17, dut_id: 1, plan_measurement_id: 2 }, ctx)).toBe("/runs/17");
    expect(cellHref({ run_id: null, dut_id: 1, plan_measurement_id: 39 }, ctx)).toBe(
      "/runs/upload?dut=N2612-11&kind=resolution&campaign=3&plan_measurement=39",
    );
  });
});

function matrix(...states: string[]): Matrix {
  return {
    campaign_id: 1,
    dut_ids: [1],
    plan_measurement_ids: states.map((_, i) => i + 1),
    version: states.join(","),
    cells: states.map((state, i) => ({
      dut_id: 1,
      plan_measurement_id: i + 1,
      state,
      run_id: null,
      attempts: [],
      result_ids: [],
      verdict_ids: [],
      items: [],
      error: null,
      run_url: null,
      results_url: null,
    })),
  };
}

describe("MatrixPoller", () => {
  beforeEach(() => vi.useFakeTimers());
  afterEach(() => vi.useRealTimers());

  function setup(answers: (() => Promise<{ matrix: Matrix; etag: string | null } | null>)[]) {
    let hidden = false;
    const etags: (string | null)[] = [];
    const seen: Matrix[] = [];
    const checks: { live: string; nextMs: number | null; error: string | null }[] = [];
    const poller = new MatrixPoller({
      fetchIfChanged: (etag) => {
        etags.push(etag);
        const next = answers.shift();
        return next ? next() : Promise.resolve(null);
      },
      onMatrix: (m) => seen.push(m),
      onCheck: (c) => checks.push(c),
      isHidden: () => hidden,
    });
    return { poller, etags, seen, checks, hide: (h: boolean) => (hidden = h) };
  }

  it("sends the last ETag back, follows the workers fast, then backs off when idle", async () => {
    const t = setup([
      async () => ({ matrix: matrix("uploaded"), etag: '"a"' }),
      async () => null,
      async () => ({ matrix: matrix("pass"), etag: '"b"' }),
      async () => null,
    ]);
    t.poller.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(t.checks.at(-1)?.nextMs).toBe(POLL_ACTIVE_MS);
    await vi.advanceTimersByTimeAsync(POLL_ACTIVE_MS); // 304
    await vi.advanceTimersByTimeAsync(POLL_ACTIVE_MS); // pass
    expect(t.seen.map((m) => m.cells[0]?.state)).toEqual(["uploaded", "pass"]);
    expect(t.checks.at(-1)?.nextMs).toBe(POLL_IDLE_MS);
    await vi.advanceTimersByTimeAsync(POLL_IDLE_MS); // 304: idle, doubled
    expect(t.etags).toEqual([null, '"a"', '"a"', '"b"']);
    expect(t.checks.at(-1)?.nextMs).toBe(2 * POLL_IDLE_MS);
    t.poller.stop();
  });

  it("asks nothing while the tab is hidden and at once when it is shown again", async () => {
    const t = setup([async () => ({ matrix: matrix("pending"), etag: '"a"' })]);
    t.poller.start();
    await vi.advanceTimersByTimeAsync(0);
    t.hide(true);
    t.poller.visibilityChanged();
    expect(t.checks.at(-1)?.live).toBe("paused");
    await vi.advanceTimersByTimeAsync(10 * POLL_IDLE_MAX_MS);
    expect(t.poller.requests).toBe(1);
    t.hide(false);
    t.poller.visibilityChanged();
    await vi.advanceTimersByTimeAsync(0);
    expect(t.poller.requests).toBe(2);
    expect(t.checks.at(-1)?.live).toBe("polling");
    t.poller.stop();
  });

  it("stops on a 404 (it will not change) and retries, backing off, on a server error", async () => {
    const t = setup([
      async () => {
        throw new ApiError(503, { title: "Service Unavailable", detail: "database restarting" });
      },
      async () => {
        throw new ApiError(404, { title: "Not Found", detail: "campaign 9 not found" });
      },
    ]);
    t.poller.start();
    await vi.advanceTimersByTimeAsync(0);
    expect(t.checks.at(-1)).toMatchObject({ live: "polling", nextMs: 2 * POLL_IDLE_MS });
    expect(t.checks.at(-1)?.error).toContain("database restarting");
    await vi.advanceTimersByTimeAsync(2 * POLL_IDLE_MS);
    expect(t.checks.at(-1)?.live).toBe("stopped");
    expect(t.checks.at(-1)?.error).toContain("campaign 9 not found");
    await vi.advanceTimersByTimeAsync(10 * POLL_IDLE_MAX_MS);
    expect(t.poller.requests).toBe(2);
  });
});
