/** Every version of one datasheet limit, oldest first, read when the user opens it. */

import { useState } from "react";
import { apiGet } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox } from "../../components/ErrorBox";
import { formatDate, formatLimit } from "../../lib/format";

export function LimitHistory({ modelId, itemCode, version }: { modelId: number; itemCode: string; version: number }) {
  const [open, setOpen] = useState(false);
  const history = useLoad(open ? `history:${modelId}:${itemCode}` : null, (signal) =>
    apiGet("/api/v1/models/{model_id}/limits/{item_code}", {
      path: { model_id: modelId, item_code: itemCode },
      signal,
    }),
  );
  if (version < 2) return null;
  return (
    <div className="history">
      <button type="button" className="link" aria-expanded={open} onClick={() => setOpen(!open)}>
        {open ? "hide" : "show"} {version - 1} earlier version{version > 2 ? "s" : ""}
      </button>
      {history.error && <ErrorBox message={history.error} />}
      {open && history.data && (
        <ol className="versions">
          {history.data.map((l) => (
            <li key={l.id}>
              v{l.version}: {formatLimit(l, l.unit)}, from {formatDate(l.effective_from)}
              {l.superseded_at ? `, superseded ${formatDate(l.superseded_at)}` : " (current)"}
              {l.note ? <span className="sub"> — {l.note}</span> : null}
            </li>
          ))}
        </ol>
      )}
    </div>
  );
}
