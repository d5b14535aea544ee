import { describe, expect, it } from "vitest";
import { ApiError, errorText, isProblem, problemText } from "./problem";

describe("problemText: problem+json (RFC 9457) in words", () => {
  it("writes title, status and detail of a domain error", () => {
    const body = { type: "about:blank", title: "Not found", status: 404, detail: "lot 7 does not exist" };
    expect(problemText(body, 404)).toBe("Not found (HTTP 404): lot 7 does not exist");
  });
  it("uses the API's joined detail for validation errors, not the list twice", () => {
    // api/problems.py joins errors into detail: "field: message; field: message"
    const body = {
      title: "Invalid input",
      status: 422,
      detail: "body.lot_code: String should have at least 1 character",
      errors: [{ field: "body.lot_code", message: "String should have at least 1 character" }],
    };
    expect(problemText(body, 422)).toBe(
      "Invalid input (HTTP 422): body.lot_code: String should have at least 1 character",
    );
  });
  it("writes the errors list when there is no detail", () => {
    const body = {
      title: "Invalid input",
      status: 422,
      errors: [{ field: "meta.kind", message: "unknown kind" }, { message: "x" }],
    };
    expect(problemText(body, 422)).toBe("Invalid input (HTTP 422): meta.kind: unknown kind; x");
  });
  it("names the file, row and column of a rejected run file", () => {
    const body = {
      title: "Bad run file",
      status: 422,
      detail: "non-numeric cell 'abc'",
      file: "run.csv",
      row: 12,
      column: "out",
    };
    expect(problemText(body, 422)).toBe(
      "Bad run file (HTTP 422): non-numeric cell 'abc' [file run.csv, row 12, column out]",
    );
  });
  it("does not repeat a location the detail already states", () => {
    const body = { title: "Bad run file", status: 422, detail: "file run.csv, row 3: NaN", file: "run.csv", row: 3 };
    expect(problemText(body, 422)).toBe("Bad run file (HTTP 422): file run.csv, row 3: NaN");
  });
  it("does not repeat the location of the API's run-file errors", () => {
    // as POST /api/v1/runs answers a non-numeric cell (docs/run-files.md)
    const body = {
      title: "Invalid input",
      status: 422,
      detail: "non-numeric cell 'abc' (file 'bad-run.csv', row 3, column 'out')",
      file: "bad-run.csv",
      row: 3,
      column: "out",
    };
    expect(problemText(body, 422)).toBe(
      "Invalid input (HTTP 422): non-numeric cell 'abc' (file 'bad-run.csv', row 3, column 'out')",
    );
  });
  it("reduces a non-problem body (a proxy's HTML) to its status and text", () => {
    expect(problemText("<html><body><h1>502 Bad Gateway</h1></body></html>", 502, "Bad Gateway")).toBe(
      "HTTP 502 Bad Gateway: 502 Bad Gateway",
    );
    expect(problemText(null, 500)).toBe("HTTP 500");
  });
  it("recognises problem documents", () => {
    expect(isProblem({ title: "x" })).toBe(true);
    expect(isProblem([{ title: "x" }])).toBe(false);
    expect(isProblem("text")).toBe(false);
  });
});

describe("ApiError and errorText", () => {
  it("carries the status, the problem and its text", () => {
    const e = new ApiError(409, { title: "Conflict", status: 409, detail: "serial SN1 exists for model 2" });
    expect(e.status).toBe(409);
    expect(e.problem?.detail).toBe("serial SN1 exists for model 2");
    expect(errorText(e)).toBe("Conflict (HTTP 409): serial SN1 exists for model 2");
  });
  it("names a network failure as such", () => {
    expect(errorText(new TypeError("Failed to fetch"))).toBe("Could not reach the gyroqual server (Failed to fetch).");
  });
});
