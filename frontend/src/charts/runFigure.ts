/**
 * The raw time-series viewer's figure, built from GET /api/v1/runs/{id}/data (a min/max
 * envelope of at most max_points per channel): one stacked panel per channel sharing the
 * time axis, each y axis titled with the channel and its unit. Zooming asks the API for the
 * window again (t0, t1), so a 10-hour 1 kHz run stays responsive: the browser never holds
 * more than max_points per channel.
 */

import type { Schemas } from "../api/client";
import { type FigureJson, plotText } from "./figure";

type RunData = Schemas["RunData"];

/** Axis title with its unit in brackets: "out [deg/s]" (channel names shown literally). */
export function titled(name: string, unit: string): string {
  return plotText(`${name} [${unit || "-"}]`);
}

/** Unit of a run channel for a title: `out` is in the run's output unit (V, LSB or dps). */
export function channelUnit(unit: string): string {
  return unit === "dps" ? "deg/s" : unit;
}

export function runFigure(data: RunData, opts: { range?: [number, number] } = {}): FigureJson {
  const names = Object.keys(data.series);
  const n = Math.max(1, names.length);
  const gap = 0.04;
  const h = (1 - gap * (n - 1)) / n;
  const layout: Record<string, unknown> = {
    height: Math.max(260, 170 * n + 60),
    showlegend: false,
    hovermode: "x",
    margin: { l: 80, r: 20, t: 20, b: 50 },
    xaxis: {
      title: { text: data.x_channel === "t" ? titled("t", data.x_unit || "s") : titled("sample index", "-") },
      anchor: `y${n > 1 ? n : ""}`,
      ...(opts.range ? { range: opts.range } : {}),
    },
  };
  const traces = names.map((name, i) => {
    const s = data.series[name]!;
    const axis = i === 0 ? "" : String(i + 1);
    // top panel first: panel i spans [1 - (i+1)h - i*gap, 1 - i*h - i*gap]
    const top = 1 - i * (h + gap);
    layout[`yaxis${axis}`] = {
      title: { text: titled(name, channelUnit(s.unit)) },
      domain: [Math.max(0, top - h), top],
      exponentformat: "power",
    };
    return {
      type: "scatter",
      mode: "lines",
      name: plotText(name),
      x: s.x,
      y: s.y,
      xaxis: "x",
      yaxis: `y${axis}`,
      line: { width: 1 },
      hovertemplate: `%{y} ${plotText(channelUnit(s.unit))}<extra>${plotText(name)}</extra>`,
    };
  });
  return { data: traces, layout };
}

/** The x window of a plotly relayout event, or null for "autorange" (the whole run). */
export function relayoutRange(ev: Record<string, unknown>): [number, number] | null | undefined {
  if (ev["xaxis.autorange"] === true) return null;
  const a = ev["xaxis.range[0]"];
  const b = ev["xaxis.range[1]"];
  if (typeof a === "number" && typeof b === "number" && b > a) return [a, b];
  const r = ev["xaxis.range"];
  if (Array.isArray(r) && typeof r[0] === "number" && typeof r[1] === "number" && r[1] > r[0]) return [r[0], r[1]];
  return undefined; // not a change of the time window (a y zoom, a hover...)
}

/**
 * The query of GET /api/v1/runs/{id}/data for the channels shown and the time window: the
 * whole run when `range` is null, else [t0, t1] in seconds; never more than `maxPoints`
 * points per channel, whatever the run's length.
 */
export function runDataQuery(
  channels: readonly string[],
  range: [number, number] | null,
  maxPoints = 2000,
): { channels: string; max_points: number; t0?: number; t1?: number } {
  if (!Number.isInteger(maxPoints) || maxPoints < 2) throw new Error("maxPoints must be an integer >= 2");
  const q: { channels: string; max_points: number; t0?: number; t1?: number } = {
    channels: channels.join(","),
    max_points: maxPoints,
  };
  if (range) {
    const [a, b] = range[0] <= range[1] ? range : [range[1], range[0]];
    q.t0 = Math.max(0, a);
    q.t1 = b;
  }
  return q;
}
