/**
 * A DUT: its facts and every run recorded for it (attempts included). The characteristics
 * grouped as in Table 4, with limits and verdicts, come here with the qualification engine.
 */

import { Link, useParams } from "react-router";
import { apiGet, fetchAllPages } from "../../api/client";
import { RUN_KINDS } from "../../api/runs";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { formatBytes, formatDate, MISSING } from "../../lib/format";

export function DutPage() {
  const rawId = useParams().dutId;
  const dutId = Number(rawId);
  const valid = Number.isInteger(dutId) && dutId > 0;
  const dut = useLoad(valid ? `dut:${dutId}` : null, (signal) =>
    apiGet("/api/v1/duts/{dut_id}", { path: { dut_id: dutId }, signal }),
  );
  const d = dut.data;
  const lot = useLoad(d?.lot_id ? `lot:${d.lot_id}` : null, (signal) =>
    apiGet("/api/v1/lots/{lot_id}", { path: { lot_id: d!.lot_id! }, signal }),
  );
  const model = useLoad(d ? `model:${d.model_id}` : null, (signal) =>
    apiGet("/api/v1/models/{model_id}", { path: { model_id: d!.model_id }, signal }),
  );
  const runs = useLoad(valid ? `runs:dut:${dutId}` : null, (signal) =>
    fetchAllPages("/api/v1/runs", { query: { dut: dutId }, signal }),
  );

  if (!valid) return <ErrorBox message={`"${rawId}" is not a DUT id.`} />;
  return (
    <section aria-labelledby="dut-title">
      <p className="crumbs">{lot.data ? <Link to={`/lots/${lot.data.id}`}>Lot {lot.data.lot_code}</Link> : "DUT"} ›</p>
      <h1 id="dut-title">DUT {d ? d.serial_number : dutId}</h1>
      {dut.error && <ErrorBox message={dut.error} onRetry={dut.reload} />}
      {dut.loading && !d && <Loading what="the DUT" />}
      {d && (
        <dl className="facts">
          <div>
            <dt>Model</dt>
            <dd>
              <Link to={`/models/${d.model_id}`}>{model.data ? model.data.part_number : `model ${d.model_id}`}</Link>
              {model.data ? ` (category ${model.data.iec_category}, output ${model.data.output_kind})` : ""}
            </dd>
          </div>
          <div>
            <dt>Input axis</dt>
            <dd>
              {d.input_axis}
              {d.input_axis_definition ? ` — ${d.input_axis_definition}` : ""}
            </dd>
          </div>
          <div>
            <dt>Golden unit</dt>
            <dd>{d.golden ? "yes (excluded from yield)" : "no"}</dd>
          </div>
          <div>
            <dt>Registered</dt>
            <dd>{formatDate(d.created_at)}</dd>
          </div>
        </dl>
      )}
      <p className="hint">
        The characteristics of Table 4 with their limits and verdicts appear here once the runs are analysed.
      </p>

      <h2 id="runs-title">Runs</h2>
      <p className="no-print">
        <Link to={`/runs/upload?dut=${encodeURIComponent(d?.serial_number ?? "")}`}>Upload a run for this DUT</Link>
      </p>
      {runs.error && <ErrorBox message={runs.error} onRetry={runs.reload} />}
      {runs.loading && !runs.data && <Loading what="runs" />}
      {runs.data && (
        <div className="table-wrap">
          <table className="data" aria-labelledby="runs-title">
            <thead>
              <tr>
                <th scope="col">Run</th>
                <th scope="col">Measurement</th>
                <th scope="col" className="num">
                  Attempt
                </th>
                <th scope="col">Status</th>
                <th scope="col">File</th>
                <th scope="col" className="num">
                  Samples
                </th>
                <th scope="col">Uploaded</th>
              </tr>
            </thead>
            <tbody>
              {runs.data.items.map((r) => (
                <tr key={r.id}>
                  <th scope="row">
                    <Link to={`/runs/${r.id}`}>#{r.id}</Link>
                  </th>
                  <td>
                    {r.kind} <span className="sub">{RUN_KINDS.find((k) => k.kind === r.kind)?.clause ?? ""}</span>
                  </td>
                  <td className="num">
                    {r.attempt}
                    {r.attempt_reason ? <span className="sub"> ({r.attempt_reason})</span> : null}
                  </td>
                  <td>
                    <span className={`state state-${r.status}`}>{r.status}</span>
                    {r.error_message ? <span className="flag"> {r.error_message}</span> : null}
                  </td>
                  <td>
                    {r.filename} <span className="sub">{formatBytes(r.size_bytes)}</span>
                  </td>
                  <td className="num">{r.n_samples}</td>
                  <td className="nowrap">{formatDate(r.created_at)}</td>
                </tr>
              ))}
              {runs.data.items.length === 0 && (
                <tr>
                  <td colSpan={7} className="empty">
                    No run recorded for this DUT yet {MISSING} upload one.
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
