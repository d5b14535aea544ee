/** The lot's qualification report (issue 6): download links to the PDF and its JSON. */

import type { GetPath } from "../../api/client";
import { fillPath } from "../../api/query";

const PDF = "/api/v1/lots/{lot_id}/report.pdf" satisfies GetPath;
const JSON_DOC = "/api/v1/lots/{lot_id}/report.json" satisfies GetPath;

export function ReportLinks({ lotId, lotCode }: { lotId: number; lotCode?: string }) {
  const name = (lotCode ?? `lot-${lotId}`).replace(/[^A-Za-z0-9._-]+/g, "_");
  return (
    <p className="report-links no-print">
      <a className="action" href={fillPath(PDF, { lot_id: lotId })} download={`${name}-report.pdf`}>
        Report (PDF)
      </a>{" "}
      <a href={fillPath(JSON_DOC, { lot_id: lotId })} download={`${name}-report.json`}>
        report JSON
      </a>
    </p>
  );
}
