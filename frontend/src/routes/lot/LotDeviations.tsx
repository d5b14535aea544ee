/** The lot review's deviations from the plan: every run of the lot's campaigns recorded under
 * conditions outside its plan measurement's tolerances (ISO/IEC 17025 7.8.2.1). */

import { useMemo } from "react";
import { fetchAllPages } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { PlanDeviations } from "../../components/PlanDeviations";

export function LotDeviations({ lotId, campaignIds }: { lotId: number; campaignIds: number[] }) {
  const duts = useLoad(`duts:${lotId}`, (signal) =>
    fetchAllPages("/api/v1/lots/{lot_id}/duts", { path: { lot_id: lotId }, signal }),
  );
  const runs = useLoad(campaignIds.length ? `runs:${campaignIds.join(",")}` : null, async (signal) => {
    const pages = await Promise.all(
      campaignIds.map((campaign) => fetchAllPages("/api/v1/runs", { query: { campaign }, signal })),
    );
    return pages.flatMap((p) => p.items);
  });
  const serials = useMemo(
    () => new Map((duts.data?.items ?? []).map((d) => [d.id, d.serial_number] as const)),
    [duts.data],
  );
  return (
    <>
      <h2 id="lot-deviations-title">Deviations from the plan</h2>
      {runs.error && <ErrorBox message={`Runs: ${runs.error}`} onRetry={runs.reload} />}
      {runs.loading && !runs.data && <Loading what="the runs" />}
      {campaignIds.length === 0 && <p className="empty">No campaign: no plan to compare runs with.</p>}
      {runs.data && <PlanDeviations runs={runs.data} titleId="lot-deviations-title" serialOf={serials} />}
    </>
  );
}
