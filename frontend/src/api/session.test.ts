import { describe, expect, it } from "vitest";
import { changesState, cookieValue } from "./session";

describe("cookieValue", () => {
  it("finds a cookie among others and decodes it", () => {
    expect(cookieValue("a=1; gyroqual_csrf=x%2By; b=2", "gyroqual_csrf")).toBe("x+y");
    expect(cookieValue("gyroqual_csrf=abc=def", "gyroqual_csrf")).toBe("abc=def");
  });
  it("answers an empty string for a missing cookie", () => {
    expect(cookieValue("", "gyroqual_csrf")).toBe("");
    expect(cookieValue("gyroqual_csrf_old=1", "gyroqual_csrf")).toBe("");
  });
});

describe("changesState", () => {
  it("is false for safe methods only", () => {
    expect(changesState(undefined)).toBe(false);
    expect(changesState("get")).toBe(false);
    for (const m of ["POST", "PUT", "PATCH", "DELETE"]) expect(changesState(m)).toBe(true);
  });
});
