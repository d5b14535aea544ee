/** The distribution plot of one item over the lot, with its limit lines; the item is chosen here
 * or by a column header of the verdict table. */

import { useMemo } from "react";
import { Figure } from "../../charts/Figure";
import { datasheetUnit } from "../../lib/format";
import { type DutVerdicts, distributionFigure, type ItemColumn, type LotSummary } from "./lotReview";

export function ItemDistribution({
  columns,
  selected,
  onSelect,
  duts,
  summary,
}: {
  columns: readonly ItemColumn[];
  selected: string | null;
  onSelect: (code: string) => void;
  duts: readonly DutVerdicts[];
  summary: LotSummary | undefined;
}) {
  const column = columns.find((c) => c.code === selected) ?? columns[0];
  const figure = useMemo(
    () => (column ? distributionFigure(column, duts, summary?.items[column.code]) : null),
    [column, duts, summary],
  );
  if (!column || !figure) return <p className="empty">No item has a verdict yet.</p>;
  return (
    <div className="distribution">
      <div className="filters no-print">
        <label>
          Item for the distribution plot
          <select value={column.code} onChange={(e) => onSelect(e.target.value)}>
            {columns.map((c) => (
              <option key={c.code} value={c.code}>
                {c.code} {c.name}
                {c.unit ? ` [${datasheetUnit(c.code, c.unit).unit}]` : ""}
              </option>
            ))}
          </select>
        </label>
      </div>
      <Figure
        figure={figure}
        label={`Distribution of ${column.code} ${column.name} over the lot's DUTs`}
        height={380}
      />
    </div>
  );
}
