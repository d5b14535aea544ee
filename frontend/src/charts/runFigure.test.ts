import { describe, expect, it } from "vitest";
import { relayoutRange, runDataQuery, runFigure } from "./runFigure";

const data = {
  run_id: 1,
  n_samples: 2000,
  i0: 0,
  i1: 2000,
  x_channel: "t" as const,
  x_unit: "s",
  decimated: true,
  max_points: 2000,
  series: {
    out: { unit: "dps", x: [0, 1, 2], y: [0.1, -0.1, 0.0] },
    temp: { unit: "degC", x: [0, 1, 2], y: [25, 25.1, 25.2] },
  },
};

describe("runFigure: raw time-series viewer", () => {
  it("stacks one panel per channel, each axis titled with its unit", () => {
    const fig = runFigure(data);
    const layout = fig.layout as Record<string, { title: { text: string }; domain?: number[] }>;
    expect(fig.data).toHaveLength(2);
    expect(layout.xaxis!.title.text).toBe("t [s]");
    expect(layout.yaxis!.title.text).toBe("out [deg/s]");
    expect(layout.yaxis2!.title.text).toBe("temp [degC]");
    // two panels with a 0.04 gap: heights 0.48, top [0.52, 1], bottom [0, 0.48]
    expect(layout.yaxis!.domain![0]).toBeCloseTo(0.52, 12);
    expect(layout.yaxis!.domain![1]).toBe(1);
    expect(layout.yaxis2!.domain![0]).toBe(0);
    expect(layout.yaxis2!.domain![1]).toBeCloseTo(0.48, 12);
    expect(fig.data[1]).toMatchObject({ yaxis: "y2", xaxis: "x", x: [0, 1, 2] });
  });
  it("shows channel names from the file literally (plotly label syntax escaped)", () => {
    const fig = runFigure({ ...data, series: { "<b>x</b>&y": { unit: "V", x: [0], y: [1] } } });
    const layout = fig.layout as Record<string, { title: { text: string } }>;
    expect(layout.yaxis!.title.text).toBe("&lt;b&gt;x&lt;/b&gt;&amp;y [V]");
    expect(fig.data[0]!.name).toBe("&lt;b&gt;x&lt;/b&gt;&amp;y");
    expect(fig.data[0]!.hovertemplate).toBe("%{y} V<extra>&lt;b&gt;x&lt;/b&gt;&amp;y</extra>");
  });
  it("labels a run without t by sample index", () => {
    const fig = runFigure({ ...data, x_channel: "index", x_unit: "" });
    expect((fig.layout as { xaxis: { title: { text: string } } }).xaxis.title.text).toBe("sample index [-]");
  });
  it("reads the zoom window from plotly's relayout events", () => {
    expect(relayoutRange({ "xaxis.range[0]": 10, "xaxis.range[1]": 20 })).toEqual([10, 20]);
    expect(relayoutRange({ "xaxis.range": [1, 2] })).toEqual([1, 2]);
    expect(relayoutRange({ "xaxis.autorange": true })).toBeNull();
    expect(relayoutRange({ "yaxis.range[0]": 1, "yaxis.range[1]": 2 })).toBeUndefined();
  });
});

describe("runDataQuery: decimated windows asked of the API", () => {
  it("asks for the whole run with the point budget", () => {
    expect(runDataQuery(["out", "temp"], null)).toEqual({ channels: "out,temp", max_points: 2000 });
  });
  it("asks for a zoomed window in seconds, ordered, not before the start", () => {
    expect(runDataQuery(["out"], [3600, 7200], 1000)).toEqual({
      channels: "out",
      max_points: 1000,
      t0: 3600,
      t1: 7200,
    });
    expect(runDataQuery(["out"], [20, -5])).toMatchObject({ t0: 0, t1: 20 });
  });
  it("refuses a point budget that cannot hold a min/max pair", () => {
    expect(() => runDataQuery(["out"], null, 1)).toThrow("maxPoints");
  });
});
