/** Plans: every test plan with its model, version, measurements and uncovered mandatory items. */

import { useMemo } from "react";
import { Link } from "react-router";
import { fetchAllPages } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { may } from "../../auth/roles";
import { useMe } from "../../auth/session";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { formatDate } from "../../lib/format";

export function PlansPage() {
  const { role } = useMe();
  const plans = useLoad("plans", (signal) => fetchAllPages("/api/v1/plans", { signal }));
  const models = useLoad("models", (signal) => fetchAllPages("/api/v1/models", { signal }));
  const modelName = useMemo(
    () => new Map((models.data?.items ?? []).map((m) => [m.id, `${m.part_number} (cat. ${m.iec_category})`])),
    [models.data],
  );
  return (
    <section aria-labelledby="plans-title">
      <h1 id="plans-title">Test plans</h1>
      {may(role, "edit plans and campaigns") && (
        <p className="no-print">
          <Link className="action" to="/plans/new">
            New plan
          </Link>
        </p>
      )}
      {plans.error && <ErrorBox message={plans.error} onRetry={plans.reload} />}
      {models.error && <ErrorBox message={models.error} onRetry={models.reload} />}
      {plans.loading && !plans.data && <Loading what="plans" />}
      {plans.data && (
        <div className="table-wrap">
          <table className="data" aria-label="Test plans">
            <thead>
              <tr>
                <th scope="col">Plan</th>
                <th scope="col">Model</th>
                <th scope="col" className="num">
                  Version
                </th>
                <th scope="col">Measurements</th>
                <th scope="col">Mandatory items not covered</th>
                <th scope="col">Created</th>
              </tr>
            </thead>
            <tbody>
              {plans.data.items.map((p) => (
                <tr key={p.id} className={p.missing_items.length ? "row-missing" : undefined}>
                  <th scope="row">
                    <Link to={`/plans/${p.id}`}>{p.name}</Link>
                  </th>
                  <td>
                    <Link to={`/models/${p.model_id}`}>{modelName.get(p.model_id) ?? `model ${p.model_id}`}</Link>
                  </td>
                  <td className="num">{p.version}</td>
                  <td>{p.measurements.map((m) => m.kind).join(", ") || "none"}</td>
                  <td>
                    {p.missing_items.length ? (
                      <strong className="flag">⚠ {p.missing_items.map((i) => i.code).join(", ")}</strong>
                    ) : (
                      "✓ none"
                    )}
                  </td>
                  <td className="nowrap">{formatDate(p.created_at)}</td>
                </tr>
              ))}
              {plans.data.items.length === 0 && (
                <tr>
                  <td colSpan={6} className="empty">
                    No test plan yet.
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
