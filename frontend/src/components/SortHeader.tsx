/** A sortable column header: a real button (keyboard reachable) and aria-sort on the cell. */

import type { SortDir } from "../lib/sort";

export function SortHeader({
  id,
  label,
  sort,
  dir,
  onSort,
  numeric,
  title,
}: {
  id: string;
  label: string;
  sort: string;
  dir: SortDir;
  onSort: (id: string) => void;
  numeric?: boolean;
  title?: string;
}) {
  const active = sort === id;
  return (
    <th
      scope="col"
      aria-sort={active ? (dir === "asc" ? "ascending" : "descending") : "none"}
      className={numeric ? "num" : undefined}
      title={title}
    >
      <button type="button" className="sort" onClick={() => onSort(id)}>
        {label}
        <span aria-hidden="true" className="sort-mark">
          {active ? (dir === "asc" ? " ▲" : " ▼") : " ↕"}
        </span>
      </button>
    </th>
  );
}
