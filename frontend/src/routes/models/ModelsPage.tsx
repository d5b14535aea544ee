/** Models: the gyro models with their IEC category and output; each links to its limits. */

import { Link, useSearchParams } from "react-router";
import { fetchAllPages } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { formatDate } from "../../lib/format";

const OUTPUT_TEXT: Record<string, string> = { V: "analogue (V)", LSB: "digital (LSB)", dps: "deg/s" };

export function ModelsPage() {
  const [search, setSearch] = useSearchParams();
  const c = Number(search.get("category"));
  const category = c === 1 || c === 2 || c === 3 ? c : undefined;
  const models = useLoad(`models:${category ?? ""}`, (signal) =>
    fetchAllPages("/api/v1/models", { query: { category }, signal }),
  );
  return (
    <section aria-labelledby="models-title">
      <h1 id="models-title">Models &amp; limits</h1>
      <div className="filters">
        <label>
          IEC category
          <select
            value={category ?? ""}
            onChange={(e) => setSearch(e.target.value ? { category: e.target.value } : {}, { replace: true })}
          >
            <option value="">All categories</option>
            <option value="1">1</option>
            <option value="2">2</option>
            <option value="3">3</option>
          </select>
        </label>
      </div>
      {models.error && <ErrorBox message={models.error} onRetry={models.reload} />}
      {models.loading && !models.data && <Loading what="models" />}
      {models.data && (
        <div className="table-wrap">
          <table className="data" aria-label="Gyro models">
            <thead>
              <tr>
                <th scope="col">Part number</th>
                <th scope="col">Manufacturer</th>
                <th scope="col" className="num">
                  IEC category
                </th>
                <th scope="col">Output</th>
                <th scope="col">Ratiometric</th>
                <th scope="col">Registered</th>
              </tr>
            </thead>
            <tbody>
              {models.data.items.map((m) => (
                <tr key={m.id}>
                  <th scope="row">
                    <Link to={`/models/${m.id}`}>{m.part_number}</Link>
                  </th>
                  <td>{m.manufacturer}</td>
                  <td className="num">{m.iec_category}</td>
                  <td>{OUTPUT_TEXT[m.output_kind] ?? m.output_kind}</td>
                  <td>{m.ratiometric ? "yes" : "no"}</td>
                  <td className="nowrap">{formatDate(m.created_at)}</td>
                </tr>
              ))}
              {models.data.items.length === 0 && (
                <tr>
                  <td colSpan={6} className="empty">
                    No model{category ? ` in category ${category}` : ""} yet.
                  </td>
                </tr>
              )}
            </tbody>
          </table>
        </div>
      )}
    </section>
  );
}
