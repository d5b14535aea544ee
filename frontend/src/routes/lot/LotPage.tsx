/** Lot: the lot's facts, its campaigns and the DUT table (verdicts per item come with the engine). */

import { useMemo, useState } from "react";
import { Link, useParams } from "react-router";
import { apiGet, fetchAllPages } from "../../api/client";
import { RUN_KINDS } from "../../api/runs";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { SortHeader } from "../../components/SortHeader";
import { formatDate, MISSING } from "../../lib/format";
import { type SortDir, sortRows } from "../../lib/sort";
import { ReportLinks } from "./ReportLinks";

export function LotPage() {
  const rawId = useParams().lotId;
  const lotId = Number(rawId);
  const valid = Number.isInteger(lotId) && lotId > 0;
  const lot = useLoad(valid ? `lot:${lotId}` : null, (signal) =>
    apiGet("/api/v1/lots/{lot_id}", { path: { lot_id: lotId }, signal }),
  );
  const duts = useLoad(valid ? `duts:${lotId}` : null, (signal) =>
    fetchAllPages("/api/v1/lots/{lot_id}/duts", { path: { lot_id: lotId }, signal }),
  );
  const campaigns = useLoad(valid ? `campaigns:${lotId}` : null, (signal) =>
    fetchAllPages("/api/v1/campaigns", { query: { lot_id: lotId }, signal }),
  );
  // Runs recorded for the lot's campaigns, grouped by DUT.
  const campaignIds = (campaigns.data?.items ?? []).map((c) => c.id);
  const runs = useLoad(campaignIds.length ? `runs:${campaignIds.join(",")}` : null, async (signal) => {
    const pages = await Promise.all(
      campaignIds.map((campaign) => fetchAllPages("/api/v1/runs", { query: { campaign }, signal })),
    );
    return pages.flatMap((p) => p.items);
  });
  const runsByDut = useMemo(() => {
    const m = new Map<number, NonNullable<typeof runs.data>>();
    for (const r of runs.data ?? []) m.set(r.dut_id, [...(m.get(r.dut_id) ?? []), r]);
    // In the order of clause 5 (the run kinds), then by upload.
    const rank = (kind: string) => RUN_KINDS.findIndex((k) => k.kind === kind);
    for (const list of m.values()) list.sort((a, b) => rank(a.kind) - rank(b.kind) || a.id - b.id);
    return m;
  }, [runs.data]);
  const model = useLoad(lot.data ? `model:${lot.data.model_id}` : null, (signal) =>
    apiGet("/api/v1/models/{model_id}", { path: { model_id: lot.data!.model_id }, signal }),
  );

  const [filter, setFilter] = useState("");
  const [sort, setSort] = useState("serial_number");
  const [dir, setDir] = useState<SortDir>("asc");
  const onSort = (id: string) => {
    if (id === sort) setDir(dir === "asc" ? "desc" : "asc");
    else {
      setSort(id);
      setDir("asc");
    }
  };
  const rows = useMemo(() => {
    const needle = filter.trim().toLowerCase();
    const found = (duts.data?.items ?? []).filter((d) => !needle || d.serial_number.toLowerCase().includes(needle));
    return sortRows(found, (d) => (d as Record<string, unknown>)[sort], dir);
  }, [duts.data, filter, sort, dir]);

  if (!valid) return <ErrorBox message={`"${rawId}" is not a lot id.`} />;
  const l = lot.data;
  return (
    <section aria-labelledby="lot-title">
      <p className="crumbs">
        <Link to="/lots">Lots</Link> ›
      </p>
      <h1 id="lot-title">Lot {l ? l.lot_code : lotId}</h1>
      <ReportLinks lotId={lotId} lotCode={l?.lot_code} />
      {lot.error && <ErrorBox message={lot.error} onRetry={lot.reload} />}
      {lot.loading && !l && <Loading what="the lot" />}
      {l && (
        <dl className="facts">
          <div>
            <dt>Model</dt>
            <dd>
              <Link to={`/models/${l.model_id}`}>{l.part_number}</Link> ({l.manufacturer})
            </dd>
          </div>
          <div>
            <dt>IEC category</dt>
            <dd>{l.iec_category}</dd>
          </div>
          <div>
            <dt>Output</dt>
            <dd>
              {model.data ? `${model.data.output_kind}${model.data.ratiometric ? ", ratiometric" : ""}` : MISSING}
            </dd>
          </div>
          <div>
            <dt>Campaign state</dt>
            <dd>
              <span className={`state state-${l.state}`}>{l.state === "none" ? "no campaign" : l.state}</span>
            </dd>
          </div>
          <div>
            <dt>DUTs</dt>
            <dd>
              {l.dut_count}
              {l.size ? ` of ${l.size} in the lot` : ""}
            </dd>
          </div>
          <div>
            <dt>Manufactured</dt>
            <dd>{formatDate(l.manufactured_on)}</dd>
          </div>
          <div>
            <dt>Received</dt>
            <dd>{formatDate(l.received_on)}</dd>
          </div>
        </dl>
      )}

      <h2>Campaigns</h2>
      {campaigns.error && <ErrorBox message={campaigns.error} onRetry={campaigns.reload} />}
      {campaigns.data && campaigns.data.items.length === 0 && (
        <p className="empty">No campaign applies a plan to this lot yet.</p>
      )}
      {campaigns.data && campaigns.data.items.length > 0 && (
        <ul className="campaigns">
          {campaigns.data.items.map((c) => (
            <li key={c.id}>
              <Link to={`/campaigns/${c.id}`} title="the campaign's live DUT x measurement matrix">
                <strong>{c.code}</strong>
              </Link>{" "}
              <span className={`state state-${c.status}`}>{c.status}</span> — plan{" "}
              <Link to={`/plans/${c.plan_id}`}>
                {c.plan_name || `#${c.plan_id}`}
                {c.plan_version ? ` v${c.plan_version}` : ""}
              </Link>
              , created {formatDate(c.created_at)}
              {c.notes ? <span className="sub"> — {c.notes}</span> : null}{" "}
              <Link className="action no-print" to={`/runs/upload?campaign=${c.id}`}>
                Upload runs for this campaign
              </Link>
            </li>
          ))}
        </ul>
      )}

      <h2 id="duts-title">DUTs</h2>
      <div className="filters">
        <label>
          Filter by serial
          <input type="search" value={filter} onChange={(e) => setFilter(e.target.value)} />
        </label>
      </div>
      {duts.error && <ErrorBox message={duts.error} onRetry={duts.reload} />}
      {runs.error && <ErrorBox message={`Runs: ${runs.error}`} onRetry={runs.reload} />}
      {duts.loading && !duts.data && <Loading what="DUTs" />}
      {duts.data && (
        <div className="table-wrap">
          <table className="data" aria-labelledby="duts-title">
            <thead>
              <tr>
                <SortHeader id="serial_number" label="Serial number" sort={sort} dir={dir} onSort={onSort} />
                <SortHeader id="input_axis" label="Input axis" sort={sort} dir={dir} onSort={onSort} />
                <th scope="col">Mounting</th>
                <SortHeader id="golden" label="Golden unit" sort={sort} dir={dir} onSort={onSort} />
                <SortHeader id="created_at" label="Registered" sort={sort} dir={dir} onSort={onSort} />
                <th scope="col">Runs (campaign)</th>
              </tr>
            </thead>
            <tbody>
              {rows.map((d) => (
                <tr key={d.id}>
                  <th scope="row">
                    <Link to={`/duts/${d.id}`}>{d.serial_number}</Link>
                  </th>
                  <td>{d.input_axis}</td>
                  <td>{d.input_axis_definition || MISSING}</td>
                  <td>{d.golden ? "yes (excluded from yield)" : "no"}</td>
                  <td className="nowrap">{formatDate(d.created_at)}</td>
                  <td>
                    {(runsByDut.get(d.id) ?? []).map((r) => (
                      <span key={r.id} className="run-chip">
                        <Link to={`/runs/${r.id}`}>{r.kind}</Link>
                        {r.attempt > 1 ? ` #${r.attempt}` : ""}{" "}
                        <span className={`state state-${r.status}`}>{r.status}</span>
                      </span>
                    ))}
                    <Link className="no-print" to={`/runs/upload?dut=${encodeURIComponent(d.serial_number)}`}>
                      Upload a run
                    </Link>
                  </td>
                </tr>
              ))}
              {rows.length === 0 && (
                <tr>
                  <td colSpan={6} className="empty">
                    {duts.data.items.length ? "No DUT matches the filter." : "No DUT registered in this lot."}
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
