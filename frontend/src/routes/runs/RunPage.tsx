/**
 * A run: what was stored (file, SHA-256, samples, meta, flags), its channels, and the raw
 * time-series viewer, which asks the API for a decimated window whenever the user zooms.
 */

import { useMemo, useState } from "react";
import { Link, useParams } from "react-router";
import { apiGet } from "../../api/client";
import { RUN_KINDS } from "../../api/runs";
import { useLoad } from "../../api/useApi";
import { Figure } from "../../charts/Figure";
import { channelUnit, relayoutRange, runDataQuery, runFigure } from "../../charts/runFigure";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { conditionRows } from "../../lib/conditions";
import { formatBytes, formatDate, formatNumber, MISSING, withUnit } from "../../lib/format";
import { RunResults } from "./RunResults";

const MAX_POINTS = 2000;

export function RunPage() {
  const rawId = useParams().runId;
  const runId = Number(rawId);
  const valid = Number.isInteger(runId) && runId > 0;
  const run = useLoad(valid ? `run:${runId}` : null, (signal) =>
    apiGet("/api/v1/runs/{run_id}", { path: { run_id: runId }, signal }),
  );
  const r = run.data;
  const dut = useLoad(r ? `dut:${r.dut_id}` : null, (signal) =>
    apiGet("/api/v1/duts/{dut_id}", { path: { dut_id: r!.dut_id }, signal }),
  );
  const channelNames = useMemo(() => (r?.channels ?? []).map((c) => c.name).filter((n) => n !== "t"), [r]);
  const [hidden, setHidden] = useState<Set<string>>(new Set());
  const [range, setRange] = useState<[number, number] | null>(null);
  const shown = channelNames.filter((n) => !hidden.has(n));
  const query = runDataQuery(shown, range, MAX_POINTS);
  const data = useLoad(r && shown.length ? `data:${runId}:${JSON.stringify(query)}` : null, (signal) =>
    apiGet("/api/v1/runs/{run_id}/data", { path: { run_id: runId }, query, signal }),
  );
  const figure = useMemo(
    () => (data.data ? runFigure(data.data, { range: range ?? undefined }) : null),
    [data.data, range],
  );

  if (!valid) return <ErrorBox message={`"${rawId}" is not a run id.`} />;
  const kind = RUN_KINDS.find((k) => k.kind === r?.kind);
  return (
    <section aria-labelledby="run-title">
      <p className="crumbs">
        {dut.data?.lot_id ? <Link to={`/lots/${dut.data.lot_id}`}>Lot</Link> : "Runs"} ›
        {dut.data ? (
          <>
            {" "}
            <Link to={`/duts/${dut.data.id}`}>DUT {dut.data.serial_number}</Link> ›
          </>
        ) : null}
      </p>
      <h1 id="run-title">
        Run #{runId}
        {r ? ` — ${r.kind}${dut.data ? ` of ${dut.data.serial_number}` : ""}` : ""}
      </h1>
      {run.error && <ErrorBox message={run.error} onRetry={run.reload} />}
      {run.loading && !r && <Loading what="the run" />}
      {r && (
        <>
          <dl className="facts">
            <div>
              <dt>Measurement</dt>
              <dd>{kind ? `${kind.title} (IEC 62047-20 ${kind.clause})` : r.kind}</dd>
            </div>
            <div>
              <dt>Status</dt>
              <dd>
                <span className={`state state-${r.status}`}>{r.status}</span>
                {r.progress !== null && r.status === "analyzing" ? ` ${formatNumber(100 * r.progress, 3)} %` : ""}
              </dd>
            </div>
            <div>
              <dt>Attempt</dt>
              <dd>
                {r.attempt}
                {r.attempt_reason ? ` (${r.attempt_reason})` : ""}
              </dd>
            </div>
            <div>
              <dt>File</dt>
              <dd>
                <a href={`/api/v1/runs/${r.id}/file`} download={r.filename}>
                  {r.filename}
                </a>{" "}
                <span className="sub">
                  {r.format}, {formatBytes(r.size_bytes)}
                </span>
              </dd>
            </div>
            <div>
              <dt>Samples</dt>
              <dd>{r.n_samples}</dd>
            </div>
            <div>
              <dt>Output</dt>
              <dd>
                {channelUnit(r.output_unit)}
                {r.scale_factor !== null
                  ? `, scale factor ${withUnit(formatNumber(r.scale_factor), `${r.output_unit}/(deg/s)`)}`
                  : ""}
              </dd>
            </div>
            <div>
              <dt>Uploaded</dt>
              <dd>{formatDate(r.created_at)}</dd>
            </div>
          </dl>
          <p className="sub">
            SHA-256 <code className="hash">{r.sha256}</code>
          </p>
          {r.error_message && (
            <ErrorBox message={`Analysis failed: ${r.error_message}${r.error_id ? ` (error id ${r.error_id})` : ""}`} />
          )}
          {r.flags.length > 0 && (
            <div className="summary missing" role="status">
              <p>⚠ Accepted with flags:</p>
              <ul>
                {r.flags.map((f, i) => (
                  // biome-ignore lint/suspicious/noArrayIndexKey: the flags of a stored run never change order.
                  <li key={i}>{String(f.message ?? f.detail ?? f.code ?? JSON.stringify(f))}</li>
                ))}
              </ul>
            </div>
          )}

          <RunResults runId={r.id} onChanged={run.reload} />

          <h2>Time series</h2>
          <div className="filters">
            <fieldset className="channels">
              <legend>Channels</legend>
              {channelNames.map((n) => (
                <label key={n} className="check">
                  <input
                    type="checkbox"
                    checked={!hidden.has(n)}
                    onChange={(e) => {
                      const next = new Set(hidden);
                      if (e.target.checked) next.delete(n);
                      else next.add(n);
                      setHidden(next);
                    }}
                  />
                  {n}
                </label>
              ))}
            </fieldset>
            <button type="button" onClick={() => setRange(null)} disabled={!range}>
              Show the whole run
            </button>
          </div>
          {data.error && <ErrorBox message={data.error} onRetry={data.reload} />}
          {data.data && (
            <p className="hint" aria-live="polite">
              Samples {data.data.i0} to {data.data.i1 - 1} of {data.data.n_samples}
              {range ? ` (t = ${formatNumber(range[0])} … ${formatNumber(range[1])} s)` : ""}
              {data.data.decimated
                ? `, shown as a min/max envelope of at most ${data.data.max_points} points per channel`
                : ", every sample"}
              . Drag on the plot to zoom: the window is read again at full detail.
            </p>
          )}
          {figure && (
            <Figure
              figure={figure}
              label={`Raw channels of run ${r.id} against ${data.data?.x_channel === "t" ? "time" : "sample index"}`}
              onRelayout={(ev) => {
                const next = relayoutRange(ev);
                if (next !== undefined) setRange(next);
              }}
            />
          )}
          {!figure && data.loading && <Loading what="the channels" />}

          <h2>Channels</h2>
          <table className="data" aria-label="Stored channels">
            <thead>
              <tr>
                <th scope="col">Channel</th>
                <th scope="col">Unit</th>
                <th scope="col" className="num">
                  Samples
                </th>
                <th scope="col" className="num">
                  Min
                </th>
                <th scope="col" className="num">
                  Max
                </th>
              </tr>
            </thead>
            <tbody>
              {(r.channels ?? []).map((c) => (
                <tr key={c.name}>
                  <th scope="row">{c.name}</th>
                  <td>{channelUnit(c.unit)}</td>
                  <td className="num">{c.n}</td>
                  <td className="num">{withUnit(formatNumber(c.min), channelUnit(c.unit))}</td>
                  <td className="num">{withUnit(formatNumber(c.max), channelUnit(c.unit))}</td>
                </tr>
              ))}
            </tbody>
          </table>

          <h2>Specified conditions</h2>
          {conditionRows(r.conditions).length ? (
            <table className="data conditions" aria-label="Specified conditions of the run">
              <tbody>
                {conditionRows(r.conditions).map((c) => (
                  <tr key={c.field}>
                    <th scope="row">
                      {c.label} <code className="sub">{c.field}</code>
                    </th>
                    <td>{c.value}</td>
                    <td>{c.where}</td>
                  </tr>
                ))}
              </tbody>
            </table>
          ) : (
            <p className="empty">{MISSING} none stated</p>
          )}
          {r.notes && (
            <p>
              <strong>Notes:</strong> {r.notes}
            </p>
          )}
        </>
      )}
    </section>
  );
}
