import { describe, expect, it } from "vitest";
import type { Schemas } from "../../api/client";
import { compareItemCodes, limitRows, missingSummary } from "./limitsTable";

// Marks as in the guide section 2 (Table 4): 4.4.2 M/M/M, 4.4.13 o/o/M (analogue only),
// 4.4.20 o/o/M, 4.4.7 n/o/M.
function item(code: string, marks: [string, string, string], table = 4): Schemas["CatalogueItemOut"] {
  return {
    code,
    name: `item ${code}`,
    table,
    spec: ["max"],
    marks: { "1": marks[0], "2": marks[1], "3": marks[2] },
    unit: "deg/s",
    clause: "5.x",
    result_keys: [],
    run_kinds: [],
    needs: [],
    applies_to: "",
    note: "",
  };
}
function limit(code: string, version: number, superseded: string | null = null): Schemas["LimitOut"] {
  return {
    id: version,
    model_id: 1,
    item_code: code,
    item_name: "",
    min: null,
    typ: null,
    max: version,
    unit: "deg/s",
    note: "",
    definition: null,
    warning_band_pct: null,
    version,
    effective_from: "2026-01-01",
    superseded_at: superseded,
    unused_columns: [],
  };
}

const items = [
  item("4.4.20", ["o", "o", "M"]),
  item("4.4.2", ["M", "M", "M"]),
  item("4.4.13", ["o", "o", "M"]),
  item("4.4.7", ["n", "o", "M"]),
];

describe("limitRows", () => {
  it("orders item codes numerically", () => {
    expect(["4.4.20", "4.4.2", "4.3.1", "4.4.13"].sort(compareItemCodes)).toEqual([
      "4.3.1",
      "4.4.2",
      "4.4.13",
      "4.4.20",
    ]);
  });
  it("flags mandatory items without a current limit, for a digital category-3 model", () => {
    // The server's mandatory set for category 3 and LSB output leaves out 4.4.13 (analogue only).
    const mandatory = new Set(["4.4.2", "4.4.20", "4.4.7"]);
    const rows = limitRows(items, [limit("4.4.2", 1), limit("4.4.20", 1, "2026-02-01T00:00:00Z")], 3, mandatory);
    const byCode = Object.fromEntries(rows.map((r) => [r.item.code, r]));
    expect(rows.map((r) => r.item.code)).toEqual(["4.4.2", "4.4.7", "4.4.13", "4.4.20"]);
    expect(byCode["4.4.2"]).toMatchObject({ mandatory: true, missing: false, mark: "mandatory" });
    // a superseded limit is no limit
    expect(byCode["4.4.20"]).toMatchObject({ mandatory: true, missing: true, limit: null });
    expect(byCode["4.4.13"]).toMatchObject({ mandatory: false, missing: false, mark: "not applicable" });
    expect(missingSummary(rows, 3)).toBe(
      "2 of 3 items mandatory for category 3 have no datasheet limit: 4.4.7, 4.4.20.",
    );
  });
  it("uses the newest current version of a limit", () => {
    const rows = limitRows(items, [limit("4.4.2", 1), limit("4.4.2", 2)], 1, new Set(["4.4.2"]));
    expect(rows.find((r) => r.item.code === "4.4.2")?.limit?.version).toBe(2);
    expect(rows.find((r) => r.item.code === "4.4.7")?.mark).toBe("unnecessary");
    expect(missingSummary(rows, 1)).toBe("All 1 items mandatory for category 1 have a datasheet limit.");
  });
});
