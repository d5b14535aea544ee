/**
 * The lot's sign-off: its dispositions, and a form a reviewer signs with the
 * password again (accept or reject, reason, meaning).
 */

import { type FormEvent, useId, useState } from "react";
import { apiGet, apiPost } from "../../api/client";
import { errorText } from "../../api/problem";
import { useLoad } from "../../api/useApi";
import { ErrorBox } from "../../components/ErrorBox";
import { formatDate } from "../../lib/format";

type Decision = "accept" | "reject";
type Meaning = "approved" | "reviewed";

export function LotSignoff({ lotId, onChanged }: { lotId: number; onChanged?: () => void }) {
  const ids = useId();
  const list = useLoad(`dispositions:${lotId}`, (signal) =>
    apiGet("/api/v1/lots/{lot_id}/dispositions", { path: { lot_id: lotId }, signal }),
  );
  const [decision, setDecision] = useState<Decision>("accept");
  const [meaning, setMeaning] = useState<Meaning>("approved");
  const [reason, setReason] = useState("");
  const [password, setPassword] = useState("");
  const [busy, setBusy] = useState(false);
  const [error, setError] = useState<string | null>(null);

  async function submit(e: FormEvent) {
    e.preventDefault();
    setBusy(true);
    setError(null);
    try {
      await apiPost(
        "/api/v1/lots/{lot_id}/dispositions",
        { decision, reason, meaning, password, dut_id: null },
        { path: { lot_id: lotId } },
      );
      setReason("");
      list.reload();
      onChanged?.();
    } catch (err) {
      setError(`Not signed: ${errorText(err)}`);
    } finally {
      setPassword("");
      setBusy(false);
    }
  }

  const rows = list.data ?? [];
  return (
    <section aria-labelledby={`${ids}-title`} className="signoff" id="lot-signoff">
      <h2 id={`${ids}-title`}>Dispositions</h2>
      {list.error && <ErrorBox message={list.error} onRetry={list.reload} />}
      {list.data && rows.length === 0 && <p className="empty">No disposition signed yet.</p>}
      {rows.length > 0 && (
        <div className="table-wrap">
          <table className="data" aria-label="Dispositions">
            <thead>
              <tr>
                <th scope="col">Of</th>
                <th scope="col">Decision</th>
                <th scope="col">Reason</th>
                <th scope="col">State</th>
                <th scope="col">Signatures</th>
              </tr>
            </thead>
            <tbody>
              {rows.map((d) => (
                <tr key={d.id}>
                  <td>{d.dut_serial ?? "the lot"}</td>
                  <td>{d.decision}</td>
                  <td>{d.reason}</td>
                  <td>
                    <span className={`state state-${d.state}`}>{d.state.replace("_", " ")}</span> ({d.signatures.length}{" "}
                    of {d.required_signatures})
                  </td>
                  <td>
                    {d.signatures.map((s) => (
                      <div key={`${d.id}-${s.user_id}`}>
                        {s.signer_name} ({s.meaning}), {formatDate(s.signed_at)}
                      </div>
                    ))}
                  </td>
                </tr>
              ))}
            </tbody>
          </table>
        </div>
      )}
      <form className="reanalyze no-print" onSubmit={submit} aria-label="Sign a disposition of the lot">
        <label>
          Decision{" "}
          <select value={decision} onChange={(e) => setDecision(e.target.value as Decision)}>
            <option value="accept">accept</option>
            <option value="reject">reject</option>
          </select>
        </label>
        <label>
          Meaning{" "}
          <select value={meaning} onChange={(e) => setMeaning(e.target.value as Meaning)}>
            <option value="approved">approved</option>
            <option value="reviewed">reviewed</option>
          </select>
        </label>
        <label>
          Reason{" "}
          <input type="text" value={reason} maxLength={4000} required onChange={(e) => setReason(e.target.value)} />
        </label>
        <label>
          Password{" "}
          <input
            type="password"
            value={password}
            autoComplete="current-password"
            required
            onChange={(e) => setPassword(e.target.value)}
          />
        </label>
        <button type="submit" disabled={busy}>
          Sign
        </button>
      </form>
      {error && <ErrorBox message={error} />}
    </section>
  );
}
