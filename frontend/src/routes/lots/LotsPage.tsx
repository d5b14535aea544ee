/** Lots: every lot with model, category, campaign state, DUT and verdict counts; filter, sort, search. */

import { useMemo } from "react";
import { Link, useSearchParams } from "react-router";
import { fetchAllPages, type Schemas } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import { SortHeader } from "../../components/SortHeader";
import { formatDate, formatNumber, MISSING, withUnit } from "../../lib/format";
import { sortRows } from "../../lib/sort";
import { lotCounts } from "./lotCounts";
import {
  DEFAULT_LOT_FILTERS,
  LOT_STATES,
  type LotFilters,
  type LotSort,
  lotFiltersToSearch,
  lotsApiQuery,
  matchesSearch,
  nextSort,
  parseLotFilters,
} from "./lotFilters";

type Lot = Schemas["LotOut"];

function sortValue(lot: Lot, sort: LotSort): unknown {
  const c = lotCounts(lot);
  switch (sort) {
    case "pass":
      return c.pass;
    case "fail":
      return c.fail;
    case "incomplete":
      return c.incomplete;
    case "yield":
      return c.finalPct;
    case "first_pass":
      return c.firstPassPct;
    case "received_on":
      return lot.received_on ?? lot.created_at;
    default:
      return lot[sort];
  }
}

export function LotsPage() {
  const [search, setSearch] = useSearchParams();
  const filters = parseLotFilters(search);
  const set = (f: LotFilters) => setSearch(lotFiltersToSearch(f), { replace: true });

  const models = useLoad("models", (signal) => fetchAllPages("/api/v1/models", { signal }));
  const apiQuery = lotsApiQuery(filters);
  const lots = useLoad(JSON.stringify(apiQuery), (signal) =>
    fetchAllPages("/api/v1/lots", { query: apiQuery, signal }),
  );
  const q = filters.q.trim();
  const serialHits = useLoad(q ? `serial:${q}` : null, (signal) =>
    fetchAllPages("/api/v1/duts", { query: { serial: q }, signal }),
  );

  const rows = useMemo(() => {
    const withSerial = new Set(
      (q ? (serialHits.data?.items ?? []) : []).map((d) => d.lot_id).filter((id): id is number => id !== null),
    );
    const found = (lots.data?.items ?? []).filter((l) => matchesSearch(l, q, withSerial));
    return sortRows(found, (l) => sortValue(l, filters.sort), filters.dir);
  }, [lots.data, serialHits.data, q, filters.sort, filters.dir]);

  const onSort = (id: string) => set(nextSort(filters, id as LotSort));
  const header = (id: LotSort, label: string, numeric = false, title?: string) => (
    <SortHeader
      id={id}
      label={label}
      sort={filters.sort}
      dir={filters.dir}
      onSort={onSort}
      numeric={numeric}
      title={title}
    />
  );

  return (
    <section aria-labelledby="lots-title">
      <h1 id="lots-title">Lots</h1>
      {/* biome-ignore lint/a11y/useSemanticElements: the <search> element is not in React's DOM types yet. */}
      <form className="filters" role="search" aria-label="Filter lots" onSubmit={(e) => e.preventDefault()}>
        <label>
          Search lot code or DUT serial
          <input
            type="search"
            name="q"
            value={filters.q}
            placeholder="e.g. L2026-07 or SN0012"
            onChange={(e) => set({ ...filters, q: e.target.value })}
          />
        </label>
        <label>
          Model
          <select
            name="model"
            value={filters.model ?? ""}
            onChange={(e) => set({ ...filters, model: e.target.value ? Number(e.target.value) : null })}
          >
            <option value="">All models</option>
            {(models.data?.items ?? []).map((m) => (
              <option key={m.id} value={m.id}>
                {m.part_number} ({m.manufacturer}, cat. {m.iec_category})
              </option>
            ))}
          </select>
        </label>
        <label>
          Campaign state
          <select
            name="state"
            value={filters.state}
            onChange={(e) => set({ ...filters, state: e.target.value as LotFilters["state"] })}
          >
            <option value="">Any state</option>
            {LOT_STATES.map((s) => (
              <option key={s} value={s}>
                {s === "none" ? "no campaign" : s}
              </option>
            ))}
          </select>
        </label>
        <label>
          Received from
          <input
            type="date"
            name="from"
            value={filters.from}
            onChange={(e) => set({ ...filters, from: e.target.value })}
          />
        </label>
        <label>
          Received to
          <input type="date" name="to" value={filters.to} onChange={(e) => set({ ...filters, to: e.target.value })} />
        </label>
        <button type="button" onClick={() => set(DEFAULT_LOT_FILTERS)}>
          Clear filters
        </button>
      </form>

      {models.error && <ErrorBox message={models.error} onRetry={models.reload} />}
      {lots.error && <ErrorBox message={lots.error} onRetry={lots.reload} />}
      {serialHits.error && <ErrorBox message={`DUT serial search: ${serialHits.error}`} />}
      {lots.loading && !lots.data ? (
        <Loading what="lots" />
      ) : (
        <>
          <p className="count" aria-live="polite">
            {rows.length} of {lots.data?.total ?? 0} lots
            {q ? ` matching “${q}”` : ""}
          </p>
          <div className="table-wrap">
            <table className="data" aria-label="Lots">
              <thead>
                <tr>
                  {header("lot_code", "Lot")}
                  {header("part_number", "Model")}
                  {header("iec_category", "Category", true, "IEC 62047-20 Table 1 category")}
                  {header("state", "Campaign state")}
                  {header("dut_count", "DUTs", true)}
                  {header("pass", "Pass", true, "DUTs passing every item asked of them (golden units excluded)")}
                  {header("fail", "Fail", true, "DUTs with an item that fails")}
                  {header("incomplete", "Incomplete", true, "DUTs with a mandatory item not judged yet")}
                  {header(
                    "yield",
                    "Final yield",
                    true,
                    "Passing on their latest valid attempts, golden units excluded",
                  )}
                  {header(
                    "first_pass",
                    "First-pass yield",
                    true,
                    "Passing on their first attempts, golden units excluded",
                  )}
                  {header("received_on", "Received")}
                </tr>
              </thead>
              <tbody>
                {rows.map((lot) => {
                  const c = lotCounts(lot);
                  return (
                    <tr key={lot.id}>
                      <th scope="row">
                        <Link to={`/lots/${lot.id}`}>{lot.lot_code}</Link>
                      </th>
                      <td>
                        <Link to={`/models/${lot.model_id}`}>{lot.part_number}</Link>
                        <span className="sub"> {lot.manufacturer}</span>
                      </td>
                      <td className="num">{lot.iec_category}</td>
                      <td>
                        <span className={`state state-${lot.state}`}>
                          {lot.state === "none" ? "no campaign" : lot.state}
                        </span>
                      </td>
                      <td className="num">
                        {lot.dut_count}
                        {lot.size ? <span className="sub"> / {lot.size}</span> : null}
                      </td>
                      <td className="num">{c.pass}</td>
                      <td className="num">
                        <span className={c.fail ? "count-fail" : undefined}>{c.fail}</span>
                      </td>
                      <td className="num">{c.incomplete}</td>
                      <td className="num">
                        {c.finalPct === null ? MISSING : withUnit(formatNumber(c.finalPct, 3), "%")}
                        {c.golden ? <span className="sub"> ({c.golden} golden excluded)</span> : null}
                      </td>
                      <td className="num">
                        {c.firstPassPct === null ? MISSING : withUnit(formatNumber(c.firstPassPct, 3), "%")}
                      </td>
                      <td className="nowrap">{formatDate(lot.received_on)}</td>
                    </tr>
                  );
                })}
                {rows.length === 0 && (
                  <tr>
                    <td colSpan={11} className="empty">
                      No lot matches these filters.
                    </td>
                  </tr>
                )}
              </tbody>
            </table>
          </div>
          <p className="hint">
            Counts and yields come from each DUT's current verdicts: a DUT stays incomplete until every item mandatory
            for its category is measured and judged; {MISSING} means no DUT to count yet.
          </p>
        </>
      )}
    </section>
  );
}
