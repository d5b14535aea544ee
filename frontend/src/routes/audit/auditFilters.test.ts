import { describe, expect, it } from "vitest";
import {
  AUDIT_PAGE_SIZE,
  auditApiQuery,
  auditCsvHref,
  auditFiltersToSearch,
  DEFAULT_AUDIT_FILTERS,
  fieldChanges,
  nextDay,
  parseAuditFilters,
  valueText,
} from "./auditFilters";

describe("audit filters in the URL", () => {
  it("round-trips every filter and drops the defaults", () => {
    const f = {
      type: "datasheet_limits",
      id: "12",
      actor: "system",
      from: "2026-12-01",
      to: "2026-12-16",
      action: "update" as const,
      page: 3,
    };
    const s = auditFiltersToSearch(f);
    expect(s.toString()).toBe(
      "type=datasheet_limits&id=12&actor=system&from=2026-12-01&to=2026-12-16&action=update&page=3",
    );
    expect(parseAuditFilters(s)).toEqual(f);
    expect(auditFiltersToSearch(DEFAULT_AUDIT_FILTERS).toString()).toBe("");
  });

  it("falls back to the default on malformed values", () => {
    const f = parseAuditFilters(new URLSearchParams("from=16/12/2026&action=erase&page=-2&to=x"));
    expect(f).toEqual(DEFAULT_AUDIT_FILTERS);
    expect(AUDIT_PAGE_SIZE).toBe(50);
  });
});

describe("audit API query", () => {
  it("makes whole UTC days with the 'to' day included", () => {
    const f = { ...DEFAULT_AUDIT_FILTERS, from: "2026-12-31", to: "2026-12-31", type: "lots" };
    expect(auditApiQuery(f)).toEqual({
      record_type: "lots",
      since: "2026-12-31T00:00:00Z",
      until: "2027-01-01T00:00:00Z",
    });
    expect(nextDay("2028-02-28")).toBe("2028-02-29");
  });

  it("links the CSV export with the same filters", () => {
    expect(auditCsvHref(DEFAULT_AUDIT_FILTERS)).toBe("/api/v1/audit.csv");
    expect(auditCsvHref({ ...DEFAULT_AUDIT_FILTERS, actor: "a b", action: "soft-delete", page: 4 })).toBe(
      "/api/v1/audit.csv?actor=a+b&action=soft-delete",
    );
  });
});

describe("an entry's change", () => {
  it("lists before and after of each changed field", () => {
    expect(
      fieldChanges({ max: 0.5, superseded_at: null }, { max: 0.4, superseded_at: "2026-12-16T19:00:00Z" }),
    ).toEqual([
      { field: "max", before: "0.5", after: "0.4" },
      { field: "superseded_at", before: "—", after: "2026-12-16T19:00:00Z" },
    ]);
  });

  it("shows a create's values and a delete's removed values", () => {
    expect(fieldChanges(null, { lot_code: "L-1" })).toEqual([{ field: "lot_code", before: null, after: "L-1" }]);
    expect(fieldChanges({ lot_code: "L-1" }, null)).toEqual([{ field: "lot_code", before: "L-1", after: null }]);
  });

  it("writes objects as JSON, cut to a readable length", () => {
    expect(valueText({ sha256: "ab", size: 3 })).toBe('{"sha256":"ab","size":3}');
    expect(valueText("x".repeat(100), 10)).toBe(`${"x".repeat(9)}…`);
    expect(valueText(false)).toBe("false");
  });
});
