import { describe, expect, it } from "vitest";
import { buildQuery, fillPath, remainingOffsets } from "./query";

describe("buildQuery", () => {
  it("leaves out empty filters and keeps key order", () => {
    expect(buildQuery({ model_id: 2, state: "", lot_code: undefined, received_from: null, limit: 50 })).toBe(
      "?model_id=2&limit=50",
    );
  });
  it("encodes text and trims it", () => {
    expect(buildQuery({ serial: " SN 01/a&b " })).toBe("?serial=SN+01%2Fa%26b");
  });
  it("repeats the key for lists, drops NaN, writes booleans", () => {
    expect(buildQuery({ channels: ["t", "out"], max_points: Number.NaN, history: true })).toBe(
      "?channels=t&channels=out&history=true",
    );
  });
  it("gives an empty string without params", () => {
    expect(buildQuery(undefined)).toBe("");
    expect(buildQuery({ a: "" })).toBe("");
  });
});

describe("fillPath", () => {
  it("fills and encodes path parameters", () => {
    expect(fillPath("/api/v1/models/{model_id}/limits/{item_code}", { model_id: 3, item_code: "4.4.20" })).toBe(
      "/api/v1/models/3/limits/4.4.20",
    );
    expect(fillPath("/api/v1/x/{name}", { name: "a/b" })).toBe("/api/v1/x/a%2Fb");
  });
  it("refuses a missing parameter", () => {
    expect(() => fillPath("/api/v1/lots/{lot_id}", {})).toThrow("path parameter lot_id missing");
  });
});

describe("remainingOffsets: the pages after the first", () => {
  it("reads 1234 rows 500 at a time as offsets 500 and 1000", () => {
    expect(remainingOffsets(1234, 500, 500)).toEqual([500, 1000]);
  });
  it("needs no more page when the first held everything", () => {
    expect(remainingOffsets(42, 500, 42)).toEqual([]);
    expect(remainingOffsets(0, 500, 0)).toEqual([]);
  });
  it("follows the rows actually returned (a server cap below the asked limit)", () => {
    expect(remainingOffsets(250, 500, 100)).toEqual([100, 200]);
  });
});
