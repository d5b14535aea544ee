/**
 * The browser session: the CSRF token every state-changing request echoes from the
 * readable `gyroqual_csrf` cookie in the `X-CSRF-Token` header (double submit; the session
 * cookie itself is HttpOnly).
 */

export const CSRF_COOKIE = "gyroqual_csrf";
export const CSRF_HEADER = "X-CSRF-Token";

/** The value of cookie `name` in a `document.cookie` string, or "" when it is not set. */
export function cookieValue(cookies: string, name: string): string {
  for (const part of cookies.split(";")) {
    const [k, ...v] = part.trim().split("=");
    if (k === name) return decodeURIComponent(v.join("="));
  }
  return "";
}

/** The CSRF token of the signed-in session ("" when signed out). */
export function csrfToken(): string {
  return typeof document === "undefined" ? "" : cookieValue(document.cookie, CSRF_COOKIE);
}

/** Whether a request with `method` changes state (and so carries the CSRF header). */
export function changesState(method: string | undefined): boolean {
  return !["GET", "HEAD", "OPTIONS"].includes((method ?? "GET").toUpperCase());
}

/** The event a 401 answer fires: the session provider then sends the browser to /login. */
export const UNAUTHORIZED_EVENT = "gyroqual:unauthorized";

/** Tell the app that the session is gone (a 401 outside the /auth routes). */
export function notifyUnauthorized(status: number, url: string): void {
  if (status === 401 && !url.includes("/api/v1/auth/") && typeof window !== "undefined") {
    window.dispatchEvent(new Event(UNAUTHORIZED_EVENT));
  }
}
