import { describe, expect, it } from "vitest";
import { latestVersion, type RunResultsLike, reanalyze } from "./reanalyze";

const noSleep = async () => {};

describe("reanalyze: works with the synchronous answer and with a queued (202) one", () => {
  it("takes the version of a synchronous 200 answer without polling", async () => {
    let polled = 0;
    const out = await reanalyze("new fixture", 1, {
      post: async (reason) => ({ status: "analyzed", version: 2, results: [], reason }),
      getResults: async () => {
        polled += 1;
        return { status: "analyzed", results: [] };
      },
      sleep: noSleep,
    });
    expect(out).toEqual({ status: "analyzed", version: 2, error: null });
    expect(polled).toBe(0);
  });

  it("polls a queued run until a version newer than the previous one is there", async () => {
    const answers: RunResultsLike[] = [
      { status: "queued", results: [{ version: 1 }] },
      { status: "analyzing", results: [{ version: 1 }] },
      // analyzed but still the old version (a stale read): keep waiting
      { status: "analyzed", results: [{ version: 1 }] },
      { status: "analyzed", results: [{ version: 1 }, { version: 2 }] },
    ];
    const seen: string[] = [];
    const out = await reanalyze("recalibrated table", 1, {
      post: async () => ({ id: 7, status: "queued" }),
      getResults: async () => answers.shift() ?? { status: "analyzed", results: [] },
      sleep: noSleep,
      onStatus: (s) => seen.push(s),
    });
    expect(out).toEqual({ status: "analyzed", version: 2, error: null });
    expect(seen).toEqual(["queued", "queued", "analyzing", "analyzed", "analyzed"]);
  });

  it("reports a failed analysis with the run's error text", async () => {
    const sync = await reanalyze("x", 1, {
      post: async () => ({ status: "failed", version: null, error_message: "too short for tau = 100 s" }),
      getResults: async () => ({ status: "failed", results: [] }),
      sleep: noSleep,
    });
    expect(sync).toEqual({ status: "failed", version: null, error: "too short for tau = 100 s" });
    const queued = await reanalyze("x", 1, {
      post: async () => null,
      getResults: async () => ({ status: "failed", error_message: "worker lost", results: [] }),
      sleep: noSleep,
    });
    expect(queued).toEqual({ status: "failed", version: null, error: "worker lost" });
  });

  it("gives up after the timeout with the status last seen", async () => {
    const out = await reanalyze(
      "x",
      3,
      { post: async () => ({}), getResults: async () => ({ status: "analyzing", results: [] }), sleep: noSleep },
      { timeoutMs: 0 },
    );
    expect(out.version).toBeNull();
    expect(out.status).toBe("analyzing");
  });

  it("latestVersion is 0 without results", () => {
    expect(latestVersion([])).toBe(0);
    expect(latestVersion([{ version: 1 }, { version: 3 }, { version: 2 }])).toBe(3);
  });
});
