/** The DUT x item verdict table of the lot review, with the per-item statistics rows below. */

import { useEffect } from "react";
import { Link } from "react-router";
import { datasheetUnit } from "../../lib/format";
import { type ReviewTable, verdictMark } from "./lotReview";

/** performance.measure name of "verdicts arrived -> table on screen" (read by the e2e suite). */
export const RENDER_MEASURE = "lot-review:table-render";
export const DATA_MARK = "lot-review:data";

export function ReviewTableView({
  table,
  selected,
  onSelect,
}: {
  table: ReviewTable;
  selected: string | null;
  onSelect: (code: string) => void;
}) {
  // biome-ignore lint/correctness/useExhaustiveDependencies: measured again each time a new table is on screen.
  useEffect(() => {
    if (typeof performance === "undefined" || !performance.getEntriesByName(DATA_MARK).length) return;
    performance.clearMeasures(RENDER_MEASURE);
    performance.measure(RENDER_MEASURE, DATA_MARK);
  }, [table]);

  const { columns, rows, stats } = table;
  return (
    <div className="table-wrap review-wrap">
      <table className="data review" aria-label="Verdicts by DUT and item">
        <thead>
          <tr>
            <th scope="col">DUT</th>
            {columns.map((c) => (
              <th key={c.code} scope="col" className={c.mandatory ? "mandatory" : undefined} data-item={c.code}>
                <button
                  type="button"
                  className="item-pick"
                  aria-pressed={selected === c.code}
                  title={`${c.code} ${c.name}${c.mandatory ? " (mandatory)" : ""}: show its distribution`}
                  onClick={() => onSelect(c.code)}
                >
                  {c.code}
                  {c.mandatory ? <span className="sub"> M</span> : null}
                </button>
                <span className="col-unit">{c.unit ? `[${datasheetUnit(c.code, c.unit).unit}]` : ""}</span>
              </th>
            ))}
          </tr>
        </thead>
        <tbody>
          {rows.map((r) => {
            const d = verdictMark(r.disposition);
            return (
              <tr key={r.dutId} data-dut={r.serial}>
                <th scope="row" title={r.reasons.join("\n") || "passes every item asked of it"}>
                  <Link to={`/duts/${r.dutId}`}>{r.serial}</Link>
                  {r.golden ? <span className="sub"> golden</span> : null}
                  <span className={`disp ${d.className}`}>
                    <span aria-hidden="true">{d.icon}</span> {d.text}
                  </span>
                </th>
                {r.cells.map((cell, i) => (
                  <td key={columns[i]?.code} className={cell.className} title={cell.title} data-item={columns[i]?.code}>
                    <span className="mark">
                      <span aria-hidden="true">{cell.icon}</span> {cell.word}
                      {cell.overridden ? (
                        <span className="override-icon">
                          {" "}
                          <span aria-hidden="true">✎</span> overridden
                        </span>
                      ) : null}
                    </span>
                    <span className="val">{cell.text}</span>
                  </td>
                ))}
              </tr>
            );
          })}
        </tbody>
        <tfoot>
          {stats.map((s) => (
            <tr key={s.label} className="stat-row">
              <th scope="row" title={s.title}>
                {s.label}
              </th>
              {s.cells.map((text, i) => (
                <td key={columns[i]?.code} data-item={columns[i]?.code}>
                  {text}
                </td>
              ))}
            </tr>
          ))}
        </tfoot>
      </table>
    </div>
  );
}
