/**
 * RFC 9457 problem details as readable text. The API answers every error as
 * application/problem+json (api/problems.py): title, status, detail, and for bad input a list
 * of `errors` ({field, message}) and where it is (file, row, column).
 */

export interface ProblemField {
  field?: string;
  message?: string;
}

export interface Problem {
  type?: string;
  title?: string;
  status?: number;
  detail?: string;
  instance?: string;
  errors?: ProblemField[];
  file?: string;
  row?: number;
  column?: string;
  field?: string;
  [extra: string]: unknown;
}

/** True when a parsed JSON body looks like a problem document. */
export function isProblem(body: unknown): body is Problem {
  if (typeof body !== "object" || body === null || Array.isArray(body)) return false;
  const b = body as Record<string, unknown>;
  return typeof b.title === "string" || typeof b.detail === "string";
}

/** "file run.csv, row 12, column out" from the location members a problem may carry. */
export function problemLocation(p: Problem): string {
  const parts: string[] = [];
  if (typeof p.file === "string" && p.file) parts.push(`file ${p.file}`);
  if (typeof p.row === "number") parts.push(`row ${p.row}`);
  if (typeof p.column === "string" && p.column) parts.push(`column ${p.column}`);
  if (typeof p.field === "string" && p.field) parts.push(`field ${p.field}`);
  return parts.join(", ");
}

/**
 * One paragraph a person can act on: "Title (HTTP 422): detail [where]".
 *
 * The detail is used as given when present (the API already joins field errors into it);
 * without one, the `errors` list is written out. A body that is not a problem document
 * (a proxy's HTML page, say) is reduced to its status line and the start of its text.
 */
export function problemText(body: unknown, status: number, statusText = ""): string {
  const head = `HTTP ${status}${statusText ? ` ${statusText}` : ""}`;
  if (!isProblem(body)) {
    const text =
      typeof body === "string"
        ? body
            .replace(/<[^>]*>/g, " ")
            .replace(/\s+/g, " ")
            .trim()
        : "";
    return text ? `${head}: ${text.slice(0, 300)}` : head;
  }
  const title = body.title?.trim() || statusText || "Error";
  let detail = body.detail?.trim() ?? "";
  if (!detail && Array.isArray(body.errors) && body.errors.length) {
    detail = body.errors
      .map((e) => [e.field, e.message].filter(Boolean).join(": "))
      .filter(Boolean)
      .join("; ");
  }
  const where = problemLocation(body);
  let text = `${title} (HTTP ${body.status ?? status})`;
  if (detail && detail !== title) text += `: ${detail}`;
  // The API often names the place in the detail already ("(file 'a.csv', row 3, column 'out')").
  const stated = [body.file, typeof body.row === "number" ? `row ${body.row}` : null, body.column]
    .filter((x): x is string => typeof x === "string" && x !== "")
    .every((x) => detail.includes(x));
  if (where && !stated) text += ` [${where}]`;
  return text;
}

/** An API call that failed: the HTTP status, the problem document and its readable text. */
export class ApiError extends Error {
  readonly status: number;
  readonly problem: Problem | null;

  constructor(status: number, body: unknown, statusText = "") {
    super(problemText(body, status, statusText));
    this.name = "ApiError";
    this.status = status;
    this.problem = isProblem(body) ? body : null;
  }
}

/** Text for anything thrown by a request: an ApiError's text, or a network failure. */
export function errorText(err: unknown): string {
  if (err instanceof ApiError) return err.message;
  if (err instanceof DOMException && err.name === "AbortError") return "Request cancelled.";
  if (err instanceof TypeError) return `Could not reach the gyroqual server (${err.message}).`;
  if (err instanceof Error) return err.message;
  return String(err);
}
