/** The Allan deviation curves of every DUT of the lot on one plot, the worst one highlighted. */

import { useMemo } from "react";
import { request } from "../../api/client";
import { ApiError } from "../../api/problem";
import { useLoad } from "../../api/useApi";
import { Figure } from "../../charts/Figure";
import { type FigureJson, isFigureJson } from "../../charts/figure";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { highlightWorst } from "./lotReview";

export function AllanOverlay({ lotId, worst }: { lotId: number; worst: { serial: string; item: string } | null }) {
  const fig = useLoad(`allan:${lotId}`, async (signal) => {
    try {
      const body = await request(`/api/v1/lots/${lotId}/figures/allan`, { signal });
      if (!isFigureJson(body)) throw new Error("the Allan overlay route did not answer a plotly figure");
      return body as FigureJson;
    } catch (e) {
      if (e instanceof ApiError && e.status === 404) return null; // no analysed static run yet
      throw e;
    }
  });
  const label = worst ? `worst ${worst.item === "4.4.21" ? "bias instability" : "ARW"} (${worst.item})` : "";
  const shown = useMemo(
    () => (fig.data ? highlightWorst(fig.data, worst ? { serial: worst.serial, label } : null) : null),
    [fig.data, worst, label],
  );
  if (fig.error) return <ErrorBox message={`Allan overlay: ${fig.error}`} onRetry={fig.reload} />;
  if (fig.loading && fig.data === undefined) return <Loading what="the Allan curves" />;
  if (!shown) return <p className="empty">No DUT of this lot has an analysed static run yet.</p>;
  return (
    <>
      {worst && (
        <p className="hint">
          Highlighted: <strong>{worst.serial}</strong>, the {label} of the lot.
        </p>
      )}
      <Figure figure={shown} label="Allan deviation of every DUT of the lot, the worst highlighted" height={460} />
    </>
  );
}
