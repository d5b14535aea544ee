import { describe, expect, it } from "vitest";
import { buildRunMeta, uploadRate } from "./runs";

const base = {
  dut: " SN0001 ",
  kind: "static",
  campaign: "",
  outputUnit: "dps",
  scaleFactor: "",
  conditionsJson: '{"data_length_s": 3600, "latitude_deg": 48.1}',
  equipment: "",
  notes: "",
};

describe("buildRunMeta: the meta JSON of POST /api/v1/runs (docs/run-files.md contract)", () => {
  it("builds the minimal meta, trimming the serial", () => {
    expect(buildRunMeta(base)).toEqual({
      dut: "SN0001",
      kind: "static",
      output_unit: "dps",
      conditions: { data_length_s: 3600, latitude_deg: 48.1 },
      equipment: [],
      notes: "",
    });
  });
  it("sends a numeric campaign as its id, a code as text; equipment ids likewise", () => {
    const m = buildRunMeta({
      ...base,
      campaign: "12",
      equipment: "3, 4 RT-77",
      outputUnit: "V",
      scaleFactor: "0.0067",
      planMeasurement: 9,
    });
    expect(m.campaign).toBe(12);
    expect(m.equipment).toEqual([3, 4, "RT-77"]);
    expect(m.scale_factor).toBe(0.0067);
    expect(m.plan_measurement).toBe(9);
    expect(buildRunMeta({ ...base, campaign: "C-2026-01" }).campaign).toBe("C-2026-01");
  });
  it("names the field that is wrong", () => {
    expect(() => buildRunMeta({ ...base, dut: "  " })).toThrow("DUT serial: required");
    expect(() => buildRunMeta({ ...base, kind: "allan" })).toThrow('Kind: unknown run kind "allan"');
    expect(() => buildRunMeta({ ...base, conditionsJson: "{oops" })).toThrow(/^Conditions: not valid JSON/);
    expect(() => buildRunMeta({ ...base, conditionsJson: "[1]" })).toThrow("Conditions: must be a JSON object");
    expect(() => buildRunMeta({ ...base, scaleFactor: "abc" })).toThrow("Scale factor: a non-zero number");
  });
});

describe("uploadRate: throughput and time left of an upload", () => {
  it("8 MiB of 32 MiB in 2 s: 4 MiB/s, 6 s left", () => {
    expect(uploadRate(8 * 2 ** 20, 32 * 2 ** 20, 2)).toEqual({ bytesPerS: 4 * 2 ** 20, remainingS: 6 });
  });
  it("says nothing before half a second or any byte", () => {
    expect(uploadRate(1000, 2000, 0.2)).toBeNull();
    expect(uploadRate(0, 2000, 3)).toBeNull();
  });
});
