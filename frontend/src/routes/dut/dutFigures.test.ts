import { describe, expect, it } from "vitest";
import type { Schemas } from "../../api/client";
import { conditionNote, failingOf, figureFamilies, figureItems } from "./dutFigures";

const fig = (title: string, items: string[] = []) => ({
  data: [{ type: "scatter" }],
  layout: { title: { text: title }, meta: { items } },
});

describe("figureFamilies: the DUT's plots in review order, labelled by run", () => {
  // As GET /duts/{id}/figures serves them: one entry per run the verdict uses.
  const runs: Schemas["RunFiguresOut"][] = [
    { run_id: 83, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor") } },
    { run_id: 82, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor") } },
    { run_id: 97, kind: "frequency_response", attempt: 2, figures: { bode: fig("Frequency response") } },
    { run_id: 91, kind: "static", attempt: 1, figures: { allan: fig("Allan"), psd: fig("PSD") } },
    {
      run_id: 93,
      kind: "power_on",
      attempt: 1,
      figures: { power_on: fig("power on"), bad: { data: "x" }, mystery: fig("no builder") },
    },
  ];
  const conditions: Record<number, Record<string, unknown>> = {
    82: { ambient_temp_degc: 25 },
    83: { ambient_temp_degc: 85, nominal_supply_v: 5 },
  };
  const families = figureFamilies(runs, (id) => conditions[id]);

  it("orders Allan, PSD, Bode, scale factor first, then the other measurements; no generic plot", () => {
    expect(families.map((f) => f.series)).toEqual(["allan", "psd", "bode", "sweep", "power_on"]);
    // a series without a purpose-built figure is not drawn under some "other" heading
    expect(families.flatMap((f) => f.figures).some((f) => f.series === "mystery")).toBe(false);
    expect(families.every((f) => f.failing.length === 0)).toBe(true);
  });
  it("holds each family's figures by run id, the first one at TBASE in the demo", () => {
    const sweep = families.find((f) => f.series === "sweep");
    expect(sweep?.figures.map((f) => f.runId)).toEqual([82, 83]);
    expect(sweep?.figures[1]?.label).toBe(
      "Scale factor fit and linearity of run #83 (rate_sweep, attempt 1 at 85 degC, 5 V)",
    );
  });
  it("names the kind and attempt of the run in the label, and drops what is not a figure", () => {
    const bode = families.find((f) => f.series === "bode");
    expect(bode?.figures[0]?.label).toBe(
      "Frequency response: Bode gain and phase of run #97 (frequency_response, attempt 2)",
    );
    expect(families.flatMap((f) => f.figures).some((f) => f.series === "bad")).toBe(false);
  });
  it("writes the conditions of a multi-level measurement", () => {
    expect(conditionNote({ ambient_temp_degc: -40 })).toBe(" at -40 degC");
    expect(conditionNote(null)).toBe("");
  });
});

describe("the plots of failing items come first", () => {
  // N2612-04 of the demo lot: 4.4.6 linearity fails on the TBASE sweep (run 82, result 7)
  const runs: Schemas["RunFiguresOut"][] = [
    { run_id: 82, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor", ["4.4.6"]) } },
    { run_id: 83, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor", ["4.4.6"]) } },
    { run_id: 91, kind: "static", attempt: 1, figures: { allan: fig("Allan", ["4.4.20", "4.4.21"]) } },
    { run_id: 95, kind: "power_cycles", attempt: 1, figures: { power_cycles: fig("cycles", ["4.4.14"]) } },
  ];
  const failing = failingOf(
    [
      { item: "4.4.6", verdict: "fail", result_id: 7 },
      { item: "4.4.20", verdict: "pass", result_id: 8 },
      { item: "4.4.14", verdict: "fail", result_id: null },
    ],
    [
      { id: 7, run_id: 83 },
      { id: 8, run_id: 91 },
    ],
  );
  const families = figureFamilies(runs, () => null, failing);
  it("reads the items a figure backs from its layout", () => {
    expect(figureItems(fig("x", ["4.4.9"]))).toEqual(["4.4.9"]);
    expect(figureItems({ data: [] })).toEqual([]);
  });
  it("puts the failing families first, in review order, and the others after", () => {
    expect(families.map((f) => [f.series, f.failing])).toEqual([
      ["sweep", ["4.4.6"]],
      ["power_cycles", ["4.4.14"]],
      ["allan", []],
    ]);
  });
  it("puts the figure of the failing result's run first and marks only that one", () => {
    const sweep = families[0]!;
    expect(sweep.figures.map((f) => [f.runId, f.failing])).toEqual([
      [83, ["4.4.6"]],
      [82, []],
    ]);
  });
});
