/** The <thead> of a data table: one column header per label; `num` ones align right. */

export type ColumnHead = string | { label: string; num: true };

export function ColumnHeads({ cols }: { cols: ColumnHead[] }) {
  return (
    <thead>
      <tr>
        {cols.map((c) =>
          typeof c === "string" ? (
            <th key={c} scope="col">
              {c}
            </th>
          ) : (
            <th key={c.label} scope="col" className="num">
              {c.label}
            </th>
          ),
        )}
      </tr>
    </thead>
  );
}
