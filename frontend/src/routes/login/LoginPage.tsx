/** /login?next=...: sign in with a user name and password. */

import { type FormEvent, useState } from "react";
import { useNavigate, useSearchParams } from "react-router";
import { request } from "../../api/client";
import { ApiError } from "../../api/problem";
import { safeNext } from "../../auth/roles";
import { useMe } from "../../auth/session";

/** The failure of a login in words. */
function loginError(err: unknown): string {
  if (err instanceof ApiError) {
    if (err.status === 401) return "Wrong user name or password.";
    if (err.status === 429) return `Too many attempts. ${err.problem?.detail ?? "Try again later."}`;
    return err.message;
  }
  return "The server could not be reached. Try again.";
}

export function LoginPage() {
  const [params] = useSearchParams();
  const navigate = useNavigate();
  const { refresh } = useMe();
  const [username, setUsername] = useState("");
  const [password, setPassword] = useState("");
  const [error, setError] = useState<string | null>(null);
  const [busy, setBusy] = useState(false);

  async function submit(e: FormEvent) {
    e.preventDefault();
    setBusy(true);
    setError(null);
    try {
      await request("/api/v1/auth/login", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ username, password }),
      });
      await refresh();
      navigate(safeNext(params.get("next")), { replace: true });
    } catch (err) {
      setError(loginError(err));
      setPassword("");
    } finally {
      setBusy(false);
    }
  }

  return (
    <section className="login">
      <h1>Sign in</h1>
      <form onSubmit={submit} aria-label="Sign in">
        <label>
          User name
          <input
            name="username"
            autoComplete="username"
            required
            value={username}
            onChange={(e) => setUsername(e.target.value)}
          />
        </label>
        <label>
          Password
          <input
            name="password"
            type="password"
            autoComplete="current-password"
            required
            value={password}
            onChange={(e) => setPassword(e.target.value)}
          />
        </label>
        {error && (
          <p className="error" role="alert">
            {error}
          </p>
        )}
        <button type="submit" disabled={busy}>
          {busy ? "Signing in…" : "Sign in"}
        </button>
      </form>
    </section>
  );
}
