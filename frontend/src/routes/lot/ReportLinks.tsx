/** The lot's qualification report (issue 6): download links to the PDF, its JSON and the
 * evidence bundle built on request, and "Generate report": a stored report made by the worker,
 * polled until it is ready, then its stored PDF, JSON and bundle (the same bytes every time). */

import { useEffect, useState } from "react";
import { apiGet, type GetPath, request, type Schemas } from "../../api/client";
import { fillPath } from "../../api/query";

const PDF = "/api/v1/lots/{lot_id}/report.pdf" satisfies GetPath;
const JSON_DOC = "/api/v1/lots/{lot_id}/report.json" satisfies GetPath;
const BUNDLE = "/api/v1/lots/{lot_id}/report.zip" satisfies GetPath;
const GENERATE = "/api/v1/lots/{lot_id}/reports";
const POLL_MS = 1500;

type Stored = Schemas["StoredReportOut"];

export function ReportLinks({ lotId, lotCode }: { lotId: number; lotCode?: string }) {
  const name = (lotCode ?? `lot-${lotId}`).replace(/[^A-Za-z0-9._-]+/g, "_");
  const [stored, setStored] = useState<Stored | null>(null);
  const [error, setError] = useState<string | null>(null);
  const busy = stored !== null && (stored.status === "queued" || stored.status === "generating");

  useEffect(() => {
    if (!busy || stored === null) return;
    const timer = window.setTimeout(() => {
      apiGet("/api/v1/reports/{report_id}", { path: { report_id: stored.id } })
        .then(setStored)
        .catch((e: unknown) => setError(e instanceof Error ? e.message : String(e)));
    }, POLL_MS);
    return () => window.clearTimeout(timer);
  }, [busy, stored]);

  async function generate() {
    setError(null);
    try {
      setStored((await request(fillPath(GENERATE, { lot_id: lotId }), { method: "POST" })) as Stored);
    } catch (e) {
      setError(e instanceof Error ? e.message : String(e));
    }
  }

  return (
    <div className="report-links no-print">
      <p>
        <a className="action" href={fillPath(PDF, { lot_id: lotId })} download={`${name}-report.pdf`}>
          Report (PDF)
        </a>{" "}
        <a href={fillPath(JSON_DOC, { lot_id: lotId })} download={`${name}-report.json`}>
          report JSON
        </a>{" "}
        <a href={fillPath(BUNDLE, { lot_id: lotId })} download={`${name}-evidence.zip`}>
          evidence bundle
        </a>{" "}
        <button type="button" onClick={generate} disabled={busy}>
          Generate report
        </button>
      </p>
      {error && <p role="alert">Report not generated: {error}</p>}
      {stored && (
        <p role="status" aria-label="Stored report">
          Stored report {stored.id}: {stored.status}
          {stored.status === "ready" && (
            <>
              {" "}
              (SHA-256 <code>{stored.report_sha256?.slice(0, 16)}…</code>):{" "}
              <a href={stored.pdf_url ?? undefined} download={`${name}-report-${stored.id}.pdf`}>
                PDF
              </a>{" "}
              <a href={stored.json_url ?? undefined} download={`${name}-report-${stored.id}.json`}>
                JSON
              </a>{" "}
              <a href={stored.bundle_url ?? undefined} download={`${name}-evidence-${stored.id}.zip`}>
                bundle
              </a>
            </>
          )}
          {stored.status === "failed" && <>: {stored.error_message}</>}
        </p>
      )}
    </div>
  );
}
