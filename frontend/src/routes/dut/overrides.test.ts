import { describe, expect, it } from "vitest";
import { formProblems, overrideChoices, overrideText, problemField } from "./overrides";

describe("overrideChoices", () => {
  it("offers every verdict but the computed one", () => {
    expect(overrideChoices("fail")).toEqual(["pass", "marginal", "inconclusive"]);
    expect(overrideChoices("inconclusive")).toEqual(["pass", "marginal", "fail"]);
  });
  it("offers nothing for an item not measured or not judged", () => {
    expect(overrideChoices("not_measured")).toEqual([]);
    expect(overrideChoices(null)).toEqual([]);
  });
});

describe("overrideText", () => {
  it("shows the computed verdict, the decided one, who and why", () => {
    const o = { original_verdict: "fail", verdict: "pass", created_by_name: "ada", reason: "NCR-7: fixture loose" };
    expect(overrideText(o)).toBe("fail → pass, overridden by ada: NCR-7: fixture loose");
  });
});

describe("problemField", () => {
  it("names the field of a domain error and of a schema error", () => {
    expect(problemField({ field: "reason" })).toBe("reason");
    expect(problemField({ field: "body.verdict" })).toBe("verdict");
    expect(problemField({ field: "password", detail: "the password is not the signer's" })).toBe("password");
    expect(problemField({ errors: [{ field: "body.reason", message: "too long" }] })).toBe("reason");
  });
  it("is null for a field the form does not have", () => {
    expect(problemField({ field: "item" })).toBeNull();
    expect(problemField(null)).toBeNull();
  });
});

describe("formProblems", () => {
  it("asks for a reason of ten characters and the password", () => {
    expect(formProblems({ verdict: "pass", reason: " fixture ", password: "" })).toEqual({
      reason: "State why, in at least 10 characters (e.g. the NCR and what it found).",
      password: "Your password again: an override is signed like a disposition.",
    });
    expect(formProblems({ verdict: "pass", reason: "NCR-7: fixture loose", password: "pw" })).toEqual({});
    expect(formProblems({ verdict: "", reason: "NCR-7: fixture loose", password: "pw" }).verdict).toBeTruthy();
  });
});
