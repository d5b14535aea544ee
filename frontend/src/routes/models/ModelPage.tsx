/**
 * A model's datasheet limits per IEC item (Tables 2 to 4), with the items mandatory for the
 * chosen category highlighted and the mandatory ones without a limit flagged.
 */

import { useMemo } from "react";
import { Link, useParams, useSearchParams } from "react-router";
import { apiGet } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { formatDate, formatItemLimit, MISSING } from "../../lib/format";
import { LimitHistory } from "./LimitHistory";
import { limitRows, missingSummary } from "./limitsTable";

const TABLE_TITLES: Record<number, string> = {
  2: "Table 2 — Absolute maximum ratings",
  3: "Table 3 — Operating conditions",
  4: "Table 4 — Characteristics",
};

export function ModelPage() {
  const rawId = useParams().modelId;
  const modelId = Number(rawId);
  const valid = Number.isInteger(modelId) && modelId > 0;
  const [search, setSearch] = useSearchParams();
  const onlyRelevant = search.get("show") === "relevant";

  const model = useLoad(valid ? `model:${modelId}` : null, (signal) =>
    apiGet("/api/v1/models/{model_id}", { path: { model_id: modelId }, signal }),
  );
  const limits = useLoad(valid ? `limits:${modelId}` : null, (signal) =>
    apiGet("/api/v1/models/{model_id}/limits", { path: { model_id: modelId }, signal }),
  );
  const items = useLoad("catalogue", (signal) => apiGet("/api/v1/catalogue/items", { signal }));

  const c = Number(search.get("category"));
  const category: 1 | 2 | 3 | null =
    c === 1 || c === 2 || c === 3 ? c : ((model.data?.iec_category as 1 | 2 | 3 | undefined) ?? null);
  const outputKind = model.data?.output_kind as "V" | "LSB" | "dps" | undefined;
  const mandatory = useLoad(category && outputKind ? `mandatory:${category}:${outputKind}` : null, (signal) =>
    apiGet("/api/v1/catalogue/items", { query: { category: category!, output_kind: outputKind }, signal }),
  );

  const rows = useMemo(() => {
    if (!items.data || !limits.data || !mandatory.data || !category) return [];
    return limitRows(items.data, limits.data.limits, category, new Set(mandatory.data.map((i) => i.code)));
  }, [items.data, limits.data, mandatory.data, category]);

  const setParam = (key: string, value: string | null) => {
    const next = new URLSearchParams(search);
    if (value === null) next.delete(key);
    else next.set(key, value);
    setSearch(next, { replace: true });
  };

  if (!valid) return <ErrorBox message={`"${rawId}" is not a model id.`} />;
  const m = model.data;
  const error = model.error ?? limits.error ?? items.error ?? mandatory.error;
  const shown = onlyRelevant ? rows.filter((r) => r.mandatory || r.limit) : rows;
  const tables = [2, 3, 4].map((t) => ({ table: t, rows: shown.filter((r) => r.item.table === t) }));

  return (
    <section aria-labelledby="model-title">
      <p className="crumbs">
        <Link to="/models">Models &amp; limits</Link> ›
      </p>
      <h1 id="model-title">{m ? `${m.part_number} (${m.manufacturer})` : `Model ${modelId}`}</h1>
      {error && (
        <ErrorBox
          message={error}
          onRetry={() => {
            for (const q of [model, limits, items, mandatory]) q.reload();
          }}
        />
      )}
      {m && (
        <dl className="facts">
          <div>
            <dt>IEC category of the model</dt>
            <dd>{m.iec_category}</dd>
          </div>
          <div>
            <dt>Output</dt>
            <dd>{m.output_kind}</dd>
          </div>
          <div>
            <dt>Ratiometric</dt>
            <dd>{m.ratiometric ? "yes" : "no"}</dd>
          </div>
          {m.notes && (
            <div>
              <dt>Notes</dt>
              <dd>{m.notes}</dd>
            </div>
          )}
        </dl>
      )}
      <div className="filters">
        <label>
          Highlight the mandatory items of category
          <select value={category ?? ""} onChange={(e) => setParam("category", e.target.value)}>
            <option value="1">1</option>
            <option value="2">2</option>
            <option value="3">3</option>
          </select>
        </label>
        <label className="check">
          <input
            type="checkbox"
            checked={onlyRelevant}
            onChange={(e) => setParam("show", e.target.checked ? "relevant" : null)}
          />
          Only mandatory items and items with a limit
        </label>
      </div>
      {!rows.length && !error && <Loading what="limits" />}
      {rows.length > 0 && category && (
        <p className={rows.some((r) => r.missing) ? "summary missing" : "summary complete"} role="status">
          {rows.some((r) => r.missing) ? "⚠ " : "✓ "}
          {missingSummary(rows, category)}
        </p>
      )}
      {rows.length > 0 &&
        tables.map(({ table, rows: trs }) => (
          <div key={table} className="table-wrap">
            <table className="data limits" aria-labelledby={`t${table}`}>
              <caption id={`t${table}`}>{TABLE_TITLES[table]}</caption>
              <thead>
                <tr>
                  <th scope="col">Item</th>
                  <th scope="col">Characteristic</th>
                  <th scope="col">Category {category}</th>
                  <th scope="col">Datasheet limit</th>
                  <th scope="col">Uses</th>
                  <th scope="col">Definition</th>
                  <th scope="col">Version</th>
                  <th scope="col">Clause</th>
                </tr>
              </thead>
              <tbody>
                {trs.map((r) => (
                  <tr
                    key={r.item.code}
                    className={r.missing ? "row-missing" : r.mandatory ? "row-mandatory" : undefined}
                    data-item={r.item.code}
                  >
                    <th scope="row">{r.item.code}</th>
                    <td>
                      {r.item.name}
                      {r.limit?.note ? <span className="sub"> — {r.limit.note}</span> : null}
                    </td>
                    <td>
                      <span className={`mark mark-${r.mark.replace(" ", "-")}`}>
                        {r.mark === "mandatory" ? "● mandatory" : r.mark}
                      </span>
                    </td>
                    <td>
                      {r.limit ? (
                        formatItemLimit(r.limit.item_code, r.limit, r.limit.unit)
                      ) : r.missing ? (
                        <strong className="flag">⚠ missing (mandatory)</strong>
                      ) : (
                        MISSING
                      )}
                      {r.limit?.unused_columns?.length ? (
                        <span className="warn"> ({r.limit.unused_columns.join(", ")} not used by this item)</span>
                      ) : null}
                    </td>
                    <td>
                      {r.item.spec.join(", ") || MISSING}
                      <span className="sub"> [{r.item.unit}]</span>
                    </td>
                    <td>{r.limit?.definition ?? MISSING}</td>
                    <td>
                      {r.limit ? `v${r.limit.version} from ${formatDate(r.limit.effective_from)}` : MISSING}
                      {r.limit && <LimitHistory modelId={modelId} itemCode={r.item.code} version={r.limit.version} />}
                    </td>
                    <td>{r.item.clause || MISSING}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          </div>
        ))}
    </section>
  );
}
