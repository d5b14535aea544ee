/**
 * Runs recorded under conditions outside their plan measurement's tolerances (ISO/IEC 17025
 * 7.8.2.1), one row per deviating condition with the planned and the recorded value and the
 * tolerance applied (src/lib/deviations.ts). Used on the DUT page and in the lot review.
 */

import { Link } from "react-router";
import type { Schemas } from "../api/client";
import { conditionValue } from "../lib/conditions";
import { conditionDeviations } from "../lib/deviations";

type Run = Schemas["RunOut"];

export function PlanDeviations({
  runs,
  titleId,
  serialOf,
}: {
  runs: Run[];
  titleId: string;
  /** DUT serial by DUT id: a DUT column when given (the lot review). */
  serialOf?: Map<number, string>;
}) {
  const rows = runs
    .slice()
    .sort((a, b) => a.id - b.id)
    .flatMap((r) => conditionDeviations(r).map((d) => ({ run: r, d })));
  if (rows.length === 0) {
    return <p className="empty">Every run was recorded under its plan measurement's conditions.</p>;
  }
  const flagged = new Set(rows.map((x) => x.run.id)).size;
  return (
    <>
      <p className="summary missing" role="status">
        ⚠ {flagged} run{flagged > 1 ? "s" : ""} recorded under conditions outside the plan's tolerances (ISO/IEC 17025
        7.8.2.1): accepted, analysed and flagged; the report lists them among its deviations.
      </p>
      <div className="table-wrap">
        <table className="data deviations" aria-labelledby={titleId}>
          <thead>
            <tr>
              {serialOf && <th scope="col">DUT</th>}
              <th scope="col">Run</th>
              <th scope="col">Condition</th>
              <th scope="col">Planned</th>
              <th scope="col">Recorded</th>
              <th scope="col">Tolerance</th>
            </tr>
          </thead>
          <tbody>
            {rows.map(({ run, d }) => (
              <tr key={`${run.id}:${d.condition}`} data-run={run.id} data-condition={d.condition}>
                {serialOf && (
                  <td>
                    <Link to={`/duts/${run.dut_id}`}>{serialOf.get(run.dut_id) ?? `DUT ${run.dut_id}`}</Link>
                  </td>
                )}
                <th scope="row">
                  <Link to={`/runs/${run.id}`}>#{run.id}</Link> <span className="sub">{run.kind}</span>
                </th>
                <td>
                  {d.label} <span className="sub">{d.condition}</span>
                </td>
                <td>{conditionValue(d.condition, d.planned)}</td>
                <td className="flag">⚠ {conditionValue(d.condition, d.recorded)}</td>
                <td className="sub">{d.tolerance}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </>
  );
}
