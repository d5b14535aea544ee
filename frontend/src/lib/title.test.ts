import { describe, expect, it } from "vitest";
import { APP_NAME, pageTitle } from "./title";

describe("pageTitle: each page is titled by its own heading", () => {
  it("puts the page's heading before the app's name", () => {
    expect(pageTitle("DUT N2612-04")).toBe("DUT N2612-04 · gyroqual");
    expect(pageTitle("  Lot\n STIM300-L2612 ")).toBe("Lot STIM300-L2612 · gyroqual");
  });
  it("is the app's name alone while no heading is drawn", () => {
    expect(pageTitle(null)).toBe(APP_NAME);
    expect(pageTitle("")).toBe(APP_NAME);
  });
});
