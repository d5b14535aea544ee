import { describe, expect, it } from "vitest";
import type { Schemas } from "../../api/client";
import { conditionNote, figureFamilies } from "./dutFigures";

const fig = (title: string) => ({ data: [{ type: "scatter" }], layout: { title: { text: title } } });

describe("figureFamilies: the DUT's plots in review order, labelled by run", () => {
  // As GET /duts/{id}/figures serves them: one entry per run the verdict uses.
  const runs: Schemas["RunFiguresOut"][] = [
    { run_id: 83, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor") } },
    { run_id: 82, kind: "rate_sweep", attempt: 1, figures: { sweep: fig("Scale factor") } },
    { run_id: 97, kind: "frequency_response", attempt: 2, figures: { bode: fig("Frequency response") } },
    { run_id: 91, kind: "static", attempt: 1, figures: { allan: fig("Allan"), psd: fig("PSD") } },
    { run_id: 93, kind: "power_on", attempt: 1, figures: { power_on: fig("power on"), bad: { data: "x" } } },
  ];
  const conditions: Record<number, Record<string, unknown>> = {
    82: { ambient_temp_degc: 25 },
    83: { ambient_temp_degc: 85, nominal_supply_v: 5 },
  };
  const families = figureFamilies(runs, (id) => conditions[id]);

  it("orders Allan, PSD, Bode, scale factor first, then the other series by name", () => {
    expect(families.map((f) => f.series)).toEqual(["allan", "psd", "bode", "sweep", "power_on"]);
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
