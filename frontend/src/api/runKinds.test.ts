import { describe, expect, it } from "vitest";
import runFilesDoc from "../../../docs/run-files.md?raw";
import { RUN_KINDS } from "./runs";

/** The rows of docs/run-files.md "Kinds and their columns": the registry the API serves at
 * GET /api/v1/catalogue/run-kinds (tests/api/test_run_kinds.py holds the API to the same table). */
function publishedKinds(): { kind: string; clause: string }[] {
  const table = runFilesDoc.split("## Kinds and their columns")[1]?.split("\n\n(")[0] ?? "";
  return [...table.matchAll(/^\| `(\w+)` \| ([^|]+) \|/gm)].map((m) => ({
    kind: m[1] ?? "",
    clause: (m[2] ?? "").trim(),
  }));
}

describe("RUN_KINDS: the browser's kind picker", () => {
  it("lists the registry's kinds, in its order, with their clauses", () => {
    const published = publishedKinds();
    expect(published).toHaveLength(11);
    expect(RUN_KINDS.map(({ kind, clause }) => ({ kind, clause }))).toEqual(published);
  });
});
