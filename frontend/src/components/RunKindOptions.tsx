/** The run kinds of clause 5 as <option>s: kind, title and clause (upload page, plan form). */

import { RUN_KINDS } from "../api/runs";

export function RunKindOptions() {
  return RUN_KINDS.map((k) => (
    <option key={k.kind} value={k.kind}>
      {k.kind} — {k.title} ({k.clause})
    </option>
  ));
}
