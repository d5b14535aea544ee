/**
 * Figure JSON as the API serves it (plotly's `fig.to_json()` from the Python plotly package:
 * {data, layout, frames?}), prepared for the page: responsive, our font, no plotly logo,
 * axis types (log for Allan and Bode frequency) and titles (with units) kept as served.
 *
 * No data leaves the lab: every chart is drawn with PLOT_CONFIG, which removes each plotly
 * feature that talks to another origin (the "Share chart" / "Edit in Chart Studio" upload to
 * plotly's cloud, the link out, the topojson and MathJax fetches from a CDN). A served
 * figure's own config cannot turn them back on.
 */

/**
 * The one plotly.js config of every chart (README "No request leaves the lab"):
 * no logo link, no cloud upload or Chart Studio button, no "edit chart" link, no topojson from
 * cdn.plot.ly (a geo trace would fetch it: none is drawn), no MathJax typesetting (a "$...$"
 * label stays text). The mode bar keeps zoom, pan, autoscale and the local PNG download.
 */
export const PLOT_CONFIG: Readonly<Record<string, unknown>> = Object.freeze({
  displaylogo: false,
  showSendToCloud: false,
  showEditInChartStudio: false,
  showLink: false,
  sendData: false,
  linkText: "",
  plotlyServerURL: "",
  topojsonURL: "",
  typesetMath: false,
  modeBarButtonsToRemove: ["sendDataToCloud", "editInChartStudio", "toggleHover"],
});

/** Config keys a served figure may set (display only; nothing that reaches another origin). */
const SERVED_CONFIG_KEYS = new Set(["scrollZoom", "doubleClick", "displayModeBar", "staticPlot"]);

export interface FigureJson {
  data: Record<string, unknown>[];
  layout?: Record<string, unknown>;
  frames?: Record<string, unknown>[];
  config?: Record<string, unknown>;
}

export interface PreparedFigure {
  data: Record<string, unknown>[];
  layout: Record<string, unknown>;
  config: Record<string, unknown>;
}

/**
 * Text from user data (a DUT serial, a channel name) shown literally in a plotly label:
 * plotly renders a subset of HTML in legends, titles, ticks and hover text, so `&`, `<` and
 * `>` go as entities (which plotly decodes), as the backend's figure builders do.
 */
export function plotText(text: string): string {
  return text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

/** True when `v` has the shape of a plotly figure (a `data` array of trace objects). */
export function isFigureJson(v: unknown): v is FigureJson {
  if (typeof v !== "object" || v === null) return false;
  const d = (v as { data?: unknown }).data;
  return Array.isArray(d) && d.every((t) => typeof t === "object" && t !== null);
}

/** Axis keys of a layout (xaxis, xaxis2, yaxis, ...). */
export function axisKeys(layout: Record<string, unknown>): string[] {
  return Object.keys(layout).filter((k) => /^[xy]axis\d*$/.test(k));
}

/** The text of an axis title, whether given as a string or as {text}. */
export function axisTitle(axis: unknown): string {
  if (typeof axis !== "object" || axis === null) return "";
  const t = (axis as { title?: unknown }).title;
  if (typeof t === "string") return t;
  if (typeof t === "object" && t !== null && typeof (t as { text?: unknown }).text === "string") {
    return (t as { text: string }).text;
  }
  return "";
}

/**
 * Axes whose title states no unit ("[unit]" or "(unit)"): a chart without units is a bug, so
 * the Figure component shows these next to the plot instead of hiding the problem.
 */
export function axesWithoutUnits(fig: FigureJson): string[] {
  const layout = fig.layout ?? {};
  const hasUnit = (k: string) => /[[(].+[\])]/.test(axisTitle(layout[k]));
  return axisKeys(layout).filter((k) => !hasUnit(k) && !hasUnit(sharedWith(layout, k) ?? ""));
}

/**
 * The layout key of the axis that `key` is tied to (`matches: "x2"` -> "xaxis2"): the top
 * panel of a shared-x subplot (Bode gain over phase, scale-factor fit over its residuals)
 * hides its tick labels and is titled, with its unit, once under the bottom panel.
 */
export function sharedWith(layout: Record<string, unknown>, key: string): string | null {
  const axis = layout[key];
  if (typeof axis !== "object" || axis === null) return null;
  const m = /^([xy])(\d*)$/.exec(String((axis as { matches?: unknown }).matches ?? ""));
  return m ? `${m[1]}axis${m[2]}` : null;
}

/** The display-only keys of a served figure's config (the rest is dropped). */
function servedConfig(config: Record<string, unknown> | undefined): Record<string, unknown> {
  return Object.fromEntries(Object.entries(config ?? {}).filter(([k]) => SERVED_CONFIG_KEYS.has(k)));
}

/** The served figure with our display defaults; the served layout wins where it says. */
export function prepareFigure(fig: FigureJson, opts: { height?: number; title?: string } = {}): PreparedFigure {
  const served = fig.layout ?? {};
  const layout: Record<string, unknown> = {
    autosize: true,
    height: opts.height ?? 420,
    margin: { l: 70, r: 20, t: 40, b: 60 },
    font: { family: "system-ui, -apple-system, Segoe UI, Roboto, sans-serif", size: 13 },
    paper_bgcolor: "rgba(0,0,0,0)",
    ...served,
  };
  if (opts.title && !served.title) layout.title = { text: opts.title };
  // plotly's template from Python is large and sets a dark-on-grey theme; keep it if served.
  return {
    data: fig.data,
    layout,
    config: { responsive: true, ...servedConfig(fig.config), ...PLOT_CONFIG },
  };
}

/**
 * Relayout keys that pin every drawn axis to the range it shows (`xaxis.range: [a, b]`), for
 * redrawing a plot at another width (print) without a new autorange.
 */
export function printRanges(drawn: Record<string, unknown>): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const k of axisKeys(drawn)) {
    const range = (drawn[k] as { range?: unknown } | undefined)?.range;
    if (Array.isArray(range) && range.length === 2) out[`${k}.range`] = [...range];
  }
  return out;
}

/** Relayout keys that give back autorange to the axes the served layout did not fix. */
export function screenRanges(served: Record<string, unknown>): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const k of axisKeys(served)) {
    const axis = served[k] as { range?: unknown; autorange?: unknown } | undefined;
    if (axis?.range === undefined) out[`${k}.autorange`] = axis?.autorange ?? true;
  }
  return out;
}
