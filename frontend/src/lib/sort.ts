/** Table sorting shared by the list pages: stable, absent values last in both directions. */

export type SortDir = "asc" | "desc";

export function compareValues(a: unknown, b: unknown): number {
  const absentA = a === null || a === undefined || a === "";
  const absentB = b === null || b === undefined || b === "";
  if (absentA || absentB) return absentA === absentB ? 0 : absentA ? 1 : -1;
  if (typeof a === "number" && typeof b === "number") return a - b;
  return String(a).localeCompare(String(b), undefined, { numeric: true, sensitivity: "base" });
}

/** A sorted copy of `rows` by `get(row)`; ties keep their order; absent values go last. */
export function sortRows<T>(rows: readonly T[], get: (row: T) => unknown, dir: SortDir): T[] {
  return rows
    .map((row, i) => ({ row, i, v: get(row) }))
    .sort((x, y) => {
      const absentX = x.v === null || x.v === undefined || x.v === "";
      const absentY = y.v === null || y.v === undefined || y.v === "";
      if (absentX !== absentY) return absentX ? 1 : -1;
      const c = compareValues(x.v, y.v);
      return (dir === "asc" ? c : -c) || x.i - y.i;
    })
    .map((x) => x.row);
}
