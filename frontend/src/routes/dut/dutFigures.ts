/**
 * The DUT's plots in the order an engineer reviews them: the plots of failing items first,
 * then noise, frequency response, scale factor, bias over temperature, tilt and the other
 * measurements of clause 5, from `GET /duts/{id}/figures` (one entry per run the verdict
 * uses, each with its figures by series name), each labelled by its run. Every series has its
 * purpose-built figure (the server's figure builders); a series without one is not drawn.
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
  { series: "cross_axis", title: "Cross-axis sensitivity per mounting (5.2)" },
  { series: "power_cycles", title: "Bias repeatability over power cycles (5.3.3.4)" },
  { series: "power_on", title: "Bias drift after power on and start-up time (5.3.3.5, 5.3.3.9)" },
  { series: "supply_steps", title: "Bias over supply voltage (5.3.3.3)" },
  { series: "resolution", title: "Resolution: the rate steps against the threshold (5.6)" },
  { series: "hold_trace", title: "Output over time at the held rates, with the stability band (5.1.3.7)" },
  { series: "hold", title: "Scale factor stability at held rates (5.1.3.7)" },
];

/** The IEC items a served figure backs (its layout.meta.items, set by the figure builders). */
export function figureItems(fig: FigureJson): string[] {
  const meta = (fig.layout as { meta?: { items?: unknown } } | undefined)?.meta;
  return Array.isArray(meta?.items) ? meta.items.filter((i): i is string => typeof i === "string") : [];
}

/**
 * What fails on the DUT: per failing item the runs its judged result comes from (null: a
 * DUT-level result, any run of the item's figures backs it).
 */
export type Failing = ReadonlyMap<string, ReadonlySet<number> | null>;

export const NOTHING_FAILS: Failing = new Map();

/** The failing items of a DUT's verdicts, each with the run of its judged result. */
export function failingOf(
  items: readonly { item: string; verdict: string; result_id?: number | null }[],
  results: readonly { id: number; run_id?: number | null }[],
): Failing {
  const runOf = new Map(results.map((r) => [r.id, r.run_id ?? null]));
  const out = new Map<string, Set<number> | null>();
  for (const i of items) {
    if (i.verdict !== "fail") continue;
    const run = i.result_id != null ? runOf.get(i.result_id) : null;
    out.set(i.item, run != null ? new Set([run]) : null);
  }
  return out;
}

export interface DutFigure {
  key: string;
  runId: number;
  kind: string;
  series: string;
  figure: FigureJson;
  /** Accessible name and caption: what, which run, at which conditions. */
  label: string;
  /** The failing items this figure backs (empty: none fails). */
  failing: string[];
}

export interface FigureFamily {
  series: string;
  title: string;
  figures: DutFigure[];
  /** The failing items of the family's figures: such a family comes first, every plot open. */
  failing: string[];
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
 * Families in review order: those backing a failing item first, then the known families in
 * their order; within a family the run of the failing result first, then by run id. A series
 * with no purpose-built figure is not listed.
 */
export function figureFamilies(
  runs: Schemas["RunFiguresOut"][],
  conditionsOf: (runId: number) => Record<string, unknown> | null | undefined = () => null,
  failing: Failing = NOTHING_FAILS,
): FigureFamily[] {
  const all: DutFigure[] = [];
  for (const r of [...runs].sort((a, b) => a.run_id - b.run_id)) {
    for (const [series, fig] of Object.entries(r.figures)) {
      if (!isFigureJson(fig)) continue;
      const family = FIGURE_FAMILIES.find((f) => f.series === series);
      if (!family) continue;
      const what = family.title.replace(/ \(.*\)$/, "");
      // the failing items this figure backs: of the run their judged result comes from
      const items = figureItems(fig).filter((i) => failing.has(i) && (failing.get(i)?.has(r.run_id) ?? true));
      all.push({
        key: `${r.run_id}:${series}`,
        runId: r.run_id,
        kind: r.kind,
        series,
        figure: fig,
        label: `${what} of run #${r.run_id} (${r.kind}, attempt ${r.attempt}${conditionNote(conditionsOf(r.run_id))})`,
        failing: items,
      });
    }
  }
  const families = FIGURE_FAMILIES.map((f) => {
    const figures = all
      .filter((x) => x.series === f.series)
      .sort((a, b) => Number(b.failing.length > 0) - Number(a.failing.length > 0) || a.runId - b.runId);
    return { ...f, figures, failing: [...new Set(figures.flatMap((x) => x.failing))].sort() };
  }).filter((f) => f.figures.length > 0);
  return [...families.filter((f) => f.failing.length), ...families.filter((f) => !f.failing.length)];
}
