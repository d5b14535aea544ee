/** Campaigns: every campaign (a plan applied to a lot) with its status, linked to its live matrix. */

import { Link } from "react-router";
import { fetchAllPages } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { formatDate } from "../../lib/format";
import { PlanLink } from "./PlanLink";

export function CampaignsPage() {
  const campaigns = useLoad("campaigns", (signal) => fetchAllPages("/api/v1/campaigns", { signal }));
  return (
    <section aria-labelledby="campaigns-title">
      <h1 id="campaigns-title">Campaigns</h1>
      <p className="hint">A campaign applies a test plan to a lot; its matrix shows each DUT × measurement live.</p>
      {campaigns.error && <ErrorBox message={campaigns.error} onRetry={campaigns.reload} />}
      {campaigns.loading && !campaigns.data && <Loading what="campaigns" />}
      {campaigns.data && (
        <div className="table-wrap">
          <table className="data" aria-label="Campaigns">
            <thead>
              <tr>
                <th scope="col">Campaign</th>
                <th scope="col">Status</th>
                <th scope="col">Lot</th>
                <th scope="col">Plan</th>
                <th scope="col">Created</th>
              </tr>
            </thead>
            <tbody>
              {campaigns.data.items.map((c) => (
                <tr key={c.id}>
                  <th scope="row">
                    <Link to={`/campaigns/${c.id}`}>{c.code}</Link>
                  </th>
                  <td>
                    <span className={`state state-${c.status}`}>{c.status}</span>
                  </td>
                  <td>
                    <Link to={`/lots/${c.lot_id}`}>{c.lot_code || `#${c.lot_id}`}</Link>
                  </td>
                  <td>
                    <PlanLink campaign={c} />
                  </td>
                  <td className="nowrap">{formatDate(c.created_at)}</td>
                </tr>
              ))}
              {campaigns.data.items.length === 0 && (
                <tr>
                  <td colSpan={5} className="empty">
                    No campaign yet.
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
