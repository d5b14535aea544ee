import { describe, expect, it } from "vitest";
import { lotCounts } from "./lotCounts";
import {
  DEFAULT_LOT_FILTERS,
  lotFiltersToSearch,
  lotsApiQuery,
  matchesSearch,
  nextSort,
  parseLotFilters,
} from "./lotFilters";

describe("Lots filters in the URL", () => {
  it("round-trips through the query string", () => {
    const f = {
      ...DEFAULT_LOT_FILTERS,
      model: 2,
      state: "active" as const,
      from: "2026-01-01",
      q: "L26",
      sort: "yield" as const,
      dir: "asc" as const,
    };
    const s = lotFiltersToSearch(f);
    expect(s.toString()).toBe("model=2&state=active&from=2026-01-01&q=L26&sort=yield&dir=asc");
    expect(parseLotFilters(s)).toEqual(f);
  });
  it("writes nothing for the defaults (short links)", () => {
    expect(lotFiltersToSearch(DEFAULT_LOT_FILTERS).toString()).toBe("");
  });
  it("ignores malformed values instead of failing", () => {
    const f = parseLotFilters(new URLSearchParams("model=abc&state=weird&from=01/02/2026&sort=drop&dir=up"));
    expect(f).toEqual(DEFAULT_LOT_FILTERS);
  });
  it("turns into the server-side query of GET /lots", () => {
    const f = { ...DEFAULT_LOT_FILTERS, model: 5, state: "none" as const, to: "2026-12-31", q: "SN1" };
    expect(lotsApiQuery(f)).toEqual({ model_id: 5, state: "none", received_to: "2026-12-31" });
    expect(lotsApiQuery(DEFAULT_LOT_FILTERS)).toEqual({});
  });
  it("flips the direction on the same column, ascending on a new one", () => {
    const f = { ...DEFAULT_LOT_FILTERS, sort: "lot_code" as const, dir: "asc" as const };
    expect(nextSort(f, "lot_code")).toMatchObject({ sort: "lot_code", dir: "desc" });
    expect(nextSort(f, "fail")).toMatchObject({ sort: "fail", dir: "asc" });
  });
});

describe("search by lot code or DUT serial", () => {
  const lot = { id: 3, lot_code: "L2026-07A" };
  it("matches a lot code substring in any case", () => {
    expect(matchesSearch(lot, "07a", new Set())).toBe(true);
    expect(matchesSearch(lot, "08", new Set())).toBe(false);
  });
  it("matches the lot that holds a DUT with that serial", () => {
    expect(matchesSearch(lot, "SN0012", new Set([3]))).toBe(true);
    expect(matchesSearch(lot, "SN0012", new Set([4]))).toBe(false);
  });
  it("matches everything on an empty search", () => {
    expect(matchesSearch(lot, "  ", new Set())).toBe(true);
  });
});

describe("lotCounts", () => {
  const lot = {
    counts: { pass: 9, fail: 2, incomplete: 1, golden: 1 },
    yield_pct: { first_pass: 66.66666666666667, final: 75 },
  };
  it("reads the counts and both yields the API states; golden units are not counted", () => {
    expect(lotCounts(lot)).toEqual({
      pass: 9,
      fail: 2,
      incomplete: 1,
      golden: 1,
      counted: 12,
      firstPassPct: 66.66666666666667,
      finalPct: 75,
    });
  });
  it("keeps an unknown yield (a lot without DUTs) absent, never 0", () => {
    const empty = lotCounts({
      counts: { pass: 0, fail: 0, incomplete: 0, golden: 0 },
      yield_pct: { first_pass: null, final: null },
    });
    expect([empty.firstPassPct, empty.finalPct]).toEqual([null, null]);
  });
});
