/**
 * The DUT's plots in the order an engineer reviews them (noise, frequency response, scale
 * factor, bias over temperature, tilt), from `GET /duts/{id}/figures` (one entry per run the
 * verdict uses, each with its figures by series name), each labelled by its run.
 */

import type { Schemas } from "../../api/client";
import { type FigureJson, isFigureJson } from "../../charts/figure";

/** Series names the figure builders draw with a dedicated plot, with the clause they show. */
export const FIGURE_FAMILIES: { series: string; title: string }[] = [
  { series: "allan", title: "Allan deviation (5.4.5.2, 5.4.5.3)" },
  { series: "psd", title: "Power spectral density (5.4.5.1)" },
  { series: "bode", title: "Frequency response: Bode gain and phase (5.5)" },
  { series: "sweep", title: "Scale factor fit and linearity (5.1.3)" },
  { series: "thermal_loop", title: "Bias over temperature and hysteresis loop (5.3.3.6, 5.3.3.7)" },
  { series: "tilt", title: "Linear g sensitivity (5.3.3.8)" },
];

export interface DutFigure {
  key: string;
  runId: number;
  kind: string;
  series: string;
  figure: FigureJson;
  /** Accessible name and caption: what, which run, at which conditions. */
  label: string;
}

export interface FigureFamily {
  series: string;
  title: string;
  figures: DutFigure[];
}

/** "at 85 degC", "at 5.5 V" from a run's stated conditions (multi-level measurements). */
export function conditionNote(conditions: Record<string, unknown> | null | undefined): string {
  const parts: string[] = [];
  const t = conditions?.ambient_temp_degc;
  const v = conditions?.nominal_supply_v;
  if (typeof t === "number") parts.push(`${t} degC`);
  if (typeof v === "number") parts.push(`${v} V`);
  return parts.length ? ` at ${parts.join(", ")}` : "";
}

/**
 * Families in review order (known families first, then every other series by name), each
 * holding its figures by run id.
 */
export function figureFamilies(
  runs: Schemas["RunFiguresOut"][],
  conditionsOf: (runId: number) => Record<string, unknown> | null | undefined = () => null,
): FigureFamily[] {
  const all: DutFigure[] = [];
  for (const r of [...runs].sort((a, b) => a.run_id - b.run_id)) {
    for (const [series, fig] of Object.entries(r.figures)) {
      if (!isFigureJson(fig)) continue;
      const family = FIGURE_FAMILIES.find((f) => f.series === series);
      const what = family ? family.title.replace(/ \(.*\)$/, "") : series.replace(/_/g, " ");
      all.push({
        key: `${r.run_id}:${series}`,
        runId: r.run_id,
        kind: r.kind,
        series,
        figure: fig,
        label: `${what} of run #${r.run_id} (${r.kind}, attempt ${r.attempt}${conditionNote(conditionsOf(r.run_id))})`,
      });
    }
  }
  const known = FIGURE_FAMILIES.map((f) => ({ ...f, figures: all.filter((x) => x.series === f.series) }));
  const others = [...new Set(all.map((x) => x.series))]
    .filter((s) => !FIGURE_FAMILIES.some((f) => f.series === s))
    .sort()
    .map((s) => ({ series: s, title: s.replace(/_/g, " "), figures: all.filter((x) => x.series === s) }));
  return [...known, ...others].filter((f) => f.figures.length > 0);
}
