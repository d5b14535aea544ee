/**
 * <Figure>: renders plotly figure JSON served by the API. It owns its plotly instance through
 * a ref (no global DOM ids, so a page can hold several), loads plotly.js on first use (the
 * bundle is large; pages without charts do not pay for it) and purges it on unmount.
 */

import { useEffect, useRef, useState } from "react";
import { request } from "../api/client";
import { errorText } from "../api/problem";
import { ErrorBox } from "../components/ErrorBox";
import { axesWithoutUnits, type FigureJson, isFigureJson, prepareFigure } from "./figure";

type PlotlyModule = typeof import("plotly.js-dist-min");
/** Width a plot is redrawn at for printing (CSS px inside the margins of an A4 page). */
export const PRINT_WIDTH_PX = 680;
let plotly: Promise<PlotlyModule> | null = null;
function loadPlotly(): Promise<PlotlyModule> {
  plotly ??= import("plotly.js-dist-min").then(
    (m) => ((m as unknown as { default?: PlotlyModule }).default ?? m) as PlotlyModule,
  );
  return plotly;
}

export interface FigureProps {
  /** Figure JSON ({data, layout}) as the API serves it. */
  figure: FigureJson;
  /** Accessible name of the chart (what it shows). */
  label: string;
  height?: number;
  /** Called with plotly's relayout event (zoom, pan, autorange). */
  onRelayout?: (event: Record<string, unknown>) => void;
}

type PlotlyElement = HTMLDivElement & {
  on?: (event: string, cb: (e: Record<string, unknown>) => void) => void;
  removeAllListeners?: (event: string) => void;
};

export function Figure({ figure, label, height, onRelayout }: FigureProps) {
  const relayout = useRef(onRelayout);
  relayout.current = onRelayout;
  const ref = useRef<HTMLDivElement>(null);
  const [error, setError] = useState<string | null>(null);
  const missingUnits = axesWithoutUnits(figure);

  useEffect(() => {
    const el = ref.current;
    if (!el) return;
    let cancelled = false;
    const prepared = prepareFigure(figure, { height });
    loadPlotly()
      .then((Plotly) => {
        if (cancelled) return;
        // Plotly's own types are stricter than served JSON; the API builds valid figures.
        return Plotly.react(el, prepared.data as never, prepared.layout as never, prepared.config as never).then(() => {
          const pel = el as PlotlyElement;
          pel.removeAllListeners?.("plotly_relayout");
          pel.on?.("plotly_relayout", (e) => relayout.current?.(e));
        });
      })
      .catch((e: unknown) => setError(`Could not draw the chart: ${errorText(e)}`));
    // Print: plotly sizes its SVG in pixels for the screen; redraw it at the printed page's
    // width (A4 / Letter portrait, about 680 CSS px inside the margins) and back afterwards.
    const resize = (update: Record<string, unknown>) => () => {
      if (!("_fullLayout" in el)) return; // not drawn yet
      void loadPlotly()
        .then((Plotly) => Plotly.relayout(el, update as never))
        .catch(() => {});
    };
    const beforePrint = resize({ width: PRINT_WIDTH_PX });
    const afterPrint = resize({ width: null, autosize: true });
    window.addEventListener("beforeprint", beforePrint);
    window.addEventListener("afterprint", afterPrint);
    return () => {
      cancelled = true;
      window.removeEventListener("beforeprint", beforePrint);
      window.removeEventListener("afterprint", afterPrint);
      void loadPlotly().then((Plotly) => Plotly.purge(el));
    };
  }, [figure, height]);

  return (
    <figure className="figure">
      <div ref={ref} role="img" aria-label={label} className="figure-plot" data-testid="figure" />
      <figcaption>{label}</figcaption>
      {missingUnits.length > 0 && <p className="warn">Axis without a unit in its title: {missingUnits.join(", ")}</p>}
      {error && <ErrorBox message={error} />}
    </figure>
  );
}

/** A figure fetched from an API route (e.g. /api/v1/duts/{id}/figures/allan). */
export function RemoteFigure({ src, label, height }: { src: string; label: string; height?: number }) {
  const [fig, setFig] = useState<FigureJson | null>(null);
  const [error, setError] = useState<string | null>(null);
  useEffect(() => {
    const ctrl = new AbortController();
    setError(null);
    request(src, { signal: ctrl.signal })
      .then((body) => {
        if (isFigureJson(body)) setFig(body);
        else setError(`${src} did not answer a plotly figure ({data, layout}).`);
      })
      .catch((e: unknown) => {
        if (!ctrl.signal.aborted) setError(errorText(e));
      });
    return () => ctrl.abort();
  }, [src]);
  if (error) return <ErrorBox message={error} />;
  if (!fig) return <p className="loading">Loading chart…</p>;
  return <Figure figure={fig} label={label} height={height} />;
}
