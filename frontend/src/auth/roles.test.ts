import { describe, expect, it } from "vitest";
import { may, safeNext, whyNot } from "./roles";

describe("may", () => {
  it("lets admin do everything and the auditor change nothing", () => {
    expect(may("admin", "upload runs")).toBe(true);
    expect(may("admin", "manage users and tokens")).toBe(true);
    expect(may("auditor", "upload runs")).toBe(false);
    expect(may("auditor", "edit models and limits")).toBe(false);
  });
  it("follows the issue's roles", () => {
    expect(may("operator", "upload runs")).toBe(true);
    expect(may("operator", "edit models and limits")).toBe(false);
    expect(may("engineer", "edit models and limits")).toBe(true);
    expect(may("reviewer", "sign lot dispositions")).toBe(true);
    expect(may("reviewer", "override verdicts")).toBe(true);
    expect(may("engineer", "override verdicts")).toBe(false);
    expect(may(undefined, "upload runs")).toBe(false);
  });
});

describe("whyNot", () => {
  it("says in words who may", () => {
    expect(whyNot("operator", "edit models and limits")).toBe(
      "Your role (operator) may not edit models and limits: only admins and engineers may.",
    );
    expect(whyNot("operator", "upload runs")).toBe("");
  });
});

describe("safeNext", () => {
  it("keeps paths of this app and refuses other sites", () => {
    expect(safeNext("/lots/3?x=1")).toBe("/lots/3?x=1");
    expect(safeNext("//evil.example/x")).toBe("/lots");
    expect(safeNext("https://evil.example")).toBe("/lots");
    expect(safeNext("/login?next=/lots")).toBe("/lots");
    expect(safeNext(null)).toBe("/lots");
  });
});
