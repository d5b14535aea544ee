/** Audit trail: every change of a qualification record, who made it, when and why; filters in the URL, CSV export. */

import { useSearchParams } from "react-router";
import { apiGet, type Schemas } from "../../api/client";
import { useLoad } from "../../api/useApi";
import { ErrorBox, Loading } from "../../components/ErrorBox";
import {
  AUDIT_ACTIONS,
  AUDIT_PAGE_SIZE,
  type AuditFilters,
  auditApiQuery,
  auditCsvHref,
  auditFiltersToSearch,
  DEFAULT_AUDIT_FILTERS,
  fieldChanges,
  parseAuditFilters,
} from "./auditFilters";

type Entry = Schemas["AuditEntryOut"];

/** "2026-12-16 19:04:05 UTC" from an ISO time. */
function utcText(iso: string): string {
  return `${iso.replace("T", " ").slice(0, 19)} UTC`;
}

function Changes({ entry }: { entry: Entry }) {
  const changes = fieldChanges(entry.before, entry.after);
  if (changes.length === 0) return <span className="sub">no field</span>;
  const list = (
    <ul className="changes">
      {changes.map((c) => (
        <li key={c.field}>
          <code>{c.field}</code> {c.before !== null && <span className="before">{c.before}</span>}
          {c.before !== null && c.after !== null && " → "}
          {c.after !== null && <span className="after">{c.after}</span>}
        </li>
      ))}
    </ul>
  );
  if (entry.before !== null && entry.after !== null) return list; // an update: the changed fields
  // a create or a delete holds every field: folded, so that one page shows many entries
  return (
    <details>
      <summary>
        {changes.length} field{changes.length === 1 ? "" : "s"} {entry.before === null ? "set" : "removed"}
      </summary>
      {list}
    </details>
  );
}

/** A filter chosen among the values the trail holds (GET /api/v1/audit/facets). */
function FacetSelect(props: {
  label: string;
  name: string;
  value: string;
  any: string;
  options: string[] | undefined;
  onChange: (value: string) => void;
}) {
  return (
    <label>
      {props.label}
      <select name={props.name} value={props.value} onChange={(e) => props.onChange(e.target.value)}>
        <option value="">{props.any}</option>
        {(props.options ?? []).map((o) => (
          <option key={o} value={o}>
            {o}
          </option>
        ))}
      </select>
    </label>
  );
}

export function AuditPage() {
  const [search, setSearch] = useSearchParams();
  const filters = parseAuditFilters(search);
  const set = (f: AuditFilters) => setSearch(auditFiltersToSearch(f), { replace: true });
  const change = (f: Partial<AuditFilters>) => set({ ...filters, ...f, page: 1 });

  const facets = useLoad("audit-facets", (signal) => apiGet("/api/v1/audit/facets", { signal }));
  const query = { ...auditApiQuery(filters), limit: AUDIT_PAGE_SIZE, offset: (filters.page - 1) * AUDIT_PAGE_SIZE };
  const entries = useLoad(JSON.stringify(query), (signal) => apiGet("/api/v1/audit", { query, signal }));
  const total = entries.data?.total ?? 0;
  const pages = Math.max(1, Math.ceil(total / AUDIT_PAGE_SIZE));

  return (
    <section aria-labelledby="audit-title">
      <h1 id="audit-title">Audit trail</h1>
      <p className="hint">
        Every create, change and deletion of a qualification record, newest first, with the fields before and after and
        the reason given. Entries are append-only and hash-chained (<code>gyroqual verify-audit</code>).
      </p>
      {/* biome-ignore lint/a11y/useSemanticElements: the <search> element is not in React's DOM types yet. */}
      <form className="filters" role="search" aria-label="Filter the audit trail" onSubmit={(e) => e.preventDefault()}>
        <FacetSelect
          label="Record type"
          name="type"
          value={filters.type}
          any="Any record"
          options={facets.data?.record_types}
          onChange={(type) => change({ type })}
        />
        <label>
          Record id
          <input
            type="text"
            inputMode="numeric"
            size={8}
            name="id"
            value={filters.id}
            placeholder="e.g. 12"
            onChange={(e) => change({ id: e.target.value.trim() })}
          />
        </label>
        <FacetSelect
          label="Who"
          name="actor"
          value={filters.actor}
          any="Anyone"
          options={facets.data?.actors}
          onChange={(actor) => change({ actor })}
        />
        <label>
          Action
          <select
            name="action"
            value={filters.action}
            onChange={(e) => change({ action: e.target.value as AuditFilters["action"] })}
          >
            <option value="">Any action</option>
            {AUDIT_ACTIONS.map((a) => (
              <option key={a} value={a}>
                {a}
              </option>
            ))}
          </select>
        </label>
        <label>
          From (UTC)
          <input type="date" name="from" value={filters.from} onChange={(e) => change({ from: e.target.value })} />
        </label>
        <label>
          To (UTC)
          <input type="date" name="to" value={filters.to} onChange={(e) => change({ to: e.target.value })} />
        </label>
        <button type="button" onClick={() => set(DEFAULT_AUDIT_FILTERS)}>
          Clear filters
        </button>
        <a className="button" href={auditCsvHref(filters)} download="audit.csv">
          Export CSV
        </a>
      </form>

      {facets.error && <ErrorBox message={facets.error} onRetry={facets.reload} />}
      {entries.error && <ErrorBox message={entries.error} onRetry={entries.reload} />}
      {entries.loading && !entries.data ? (
        <Loading what="audit entries" />
      ) : (
        <>
          <p className="count" aria-live="polite">
            {total} entr{total === 1 ? "y" : "ies"}
            {total > AUDIT_PAGE_SIZE ? ` · page ${filters.page} of ${pages}` : ""}
          </p>
          <div className="table-wrap">
            <table className="data audit" aria-label="Audit entries">
              <thead>
                <tr>
                  <th scope="col" className="num">
                    #
                  </th>
                  <th scope="col">When</th>
                  <th scope="col">Who</th>
                  <th scope="col">Record</th>
                  <th scope="col">Action</th>
                  <th scope="col">Changes (before → after)</th>
                  <th scope="col">Reason</th>
                </tr>
              </thead>
              <tbody>
                {(entries.data?.items ?? []).map((e) => (
                  <tr key={e.id} data-entry={e.id}>
                    <td className="num" title={`hash ${e.hash}`}>
                      {e.id}
                    </td>
                    <td className="nowrap">{utcText(e.at)}</td>
                    <td>
                      {e.actor_name}
                      <span className="sub"> {e.actor_kind}</span>
                    </td>
                    <td className="nowrap">
                      <button
                        type="button"
                        className="link"
                        title="Show this record's history"
                        onClick={() => change({ type: e.record_type, id: e.record_id })}
                      >
                        {e.record_type} {e.record_id}
                      </button>
                    </td>
                    <td>
                      <span className={`action action-${e.action}`}>{e.action}</span>
                    </td>
                    <td>
                      <Changes entry={e} />
                    </td>
                    <td>{e.reason ?? <span className="sub">—</span>}</td>
                  </tr>
                ))}
                {entries.data?.items.length === 0 && (
                  <tr>
                    <td colSpan={7} className="empty">
                      No entry matches these filters.
                    </td>
                  </tr>
                )}
              </tbody>
            </table>
          </div>
          {pages > 1 && (
            <nav className="pager" aria-label="Audit pages">
              <button
                type="button"
                disabled={filters.page <= 1}
                onClick={() => set({ ...filters, page: filters.page - 1 })}
              >
                Newer
              </button>
              <button
                type="button"
                disabled={filters.page >= pages}
                onClick={() => set({ ...filters, page: filters.page + 1 })}
              >
                Older
              </button>
            </nav>
          )}
        </>
      )}
    </section>
  );
}
