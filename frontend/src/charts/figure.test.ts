import { describe, expect, it } from "vitest";
import {
  axesWithoutUnits,
  axisTitle,
  type FigureJson,
  isFigureJson,
  PLOT_CONFIG,
  prepareFigure,
  printRanges,
  screenRanges,
  sharedWith,
} from "./figure";

// The shape plotly's Python `fig.to_json()` serves for an Allan deviation plot (log-log).
const allan: FigureJson = {
  data: [{ type: "scatter", x: [0.01, 0.1, 1, 10], y: [0.1, 0.03, 0.01, 0.006], name: "ADEV" }],
  layout: {
    xaxis: { type: "log", title: { text: "tau [s]" } },
    yaxis: { type: "log", title: { text: "Allan deviation [deg/h]" } },
    annotations: [{ text: "N = 0.08 deg/sqrt(h)" }],
  },
};

describe("figure JSON", () => {
  it("recognises a plotly figure", () => {
    expect(isFigureJson(allan)).toBe(true);
    expect(isFigureJson({ data: "x" })).toBe(false);
    expect(isFigureJson(null)).toBe(false);
  });
  it("keeps the served log axes, titles and annotations, adds display defaults", () => {
    const p = prepareFigure(allan, { height: 300 });
    const x = p.layout.xaxis as { type: string };
    expect(x.type).toBe("log");
    expect((p.layout.yaxis as { type: string }).type).toBe("log");
    expect(p.layout.annotations).toEqual([{ text: "N = 0.08 deg/sqrt(h)" }]);
    expect(p.layout.height).toBe(300);
    expect(p.config).toMatchObject({ responsive: true, displaylogo: false });
  });
  it("draws every chart with no feature that sends data to another origin", () => {
    // a served config asking for plotly's cloud features does not get them
    const p = prepareFigure({
      ...allan,
      config: {
        showSendToCloud: true,
        showEditInChartStudio: true,
        showLink: true,
        displaylogo: true,
        scrollZoom: true,
      },
    });
    expect(p.config).toMatchObject({
      displaylogo: false,
      showSendToCloud: false,
      showEditInChartStudio: false,
      showLink: false,
      topojsonURL: "",
      scrollZoom: true,
    });
    expect(p.config.modeBarButtonsToRemove).toEqual(expect.arrayContaining(["sendDataToCloud", "editInChartStudio"]));
    expect(p.config).toEqual({ responsive: true, scrollZoom: true, ...PLOT_CONFIG });
  });
  it("lets the served layout win over the defaults", () => {
    const p = prepareFigure({ data: [], layout: { height: 600, margin: { l: 1 } } });
    expect(p.layout.height).toBe(600);
    expect(p.layout.margin).toEqual({ l: 1 });
  });
  it("finds the axes whose title states no unit", () => {
    expect(axesWithoutUnits(allan)).toEqual([]);
    const bode: FigureJson = {
      data: [],
      layout: { xaxis: { title: "frequency (Hz)" }, yaxis2: { title: { text: "phase" } } },
    };
    expect(axisTitle((bode.layout as Record<string, unknown>).xaxis)).toBe("frequency (Hz)");
    expect(axesWithoutUnits(bode)).toEqual(["yaxis2"]);
  });
  it("takes the unit of a shared axis from the axis it matches (subplots with shared x)", () => {
    // plotly's make_subplots(shared_xaxes=True), as the Bode builder serves it: the gain
    // panel's x axis matches the phase panel's, which carries the title.
    const bode: FigureJson = {
      data: [],
      layout: {
        xaxis: { matches: "x2", showticklabels: false, type: "log" },
        xaxis2: { type: "log", title: { text: "frequency [Hz]" } },
        yaxis: { title: { text: "gain [dB]" } },
        yaxis2: { title: { text: "phase [deg]" } },
      },
    };
    expect(sharedWith(bode.layout as Record<string, unknown>, "xaxis")).toBe("xaxis2");
    expect(axesWithoutUnits(bode)).toEqual([]);
    const untitled = { data: [], layout: { xaxis: { matches: "x2" }, xaxis2: {} } };
    expect(axesWithoutUnits(untitled)).toEqual(["xaxis", "xaxis2"]);
  });
});

describe("print ranges", () => {
  it("pins each drawn axis to its shown range, and gives autorange back afterwards", () => {
    // plotly's _fullLayout of a drawn Allan plot: log axes hold log10 ranges
    const drawn = { xaxis: { type: "log", range: [-2.1, 3.7] }, yaxis: { range: [-1.4, 1.6] }, width: 1200 };
    expect(printRanges(drawn)).toEqual({ "xaxis.range": [-2.1, 3.7], "yaxis.range": [-1.4, 1.6] });
    const served = { xaxis: { type: "log" }, yaxis: { range: [0, 1] } };
    expect(screenRanges(served)).toEqual({ "xaxis.autorange": true });
  });
});
