/**
 * The live matrix poll, apart from React so its schedule can be tested with fake timers:
 * conditional GETs (If-None-Match: the last ETag), the next one after pollDelayMs, nothing
 * while the tab is hidden (visibilitychange pauses it and aborts a request in flight; showing
 * the tab polls at once), and no more polls after an answer that cannot change (404, 4xx).
 */

import { ApiError, errorText } from "../../api/problem";
import { type Matrix, pollDelayMs } from "./matrix";

export type LiveState = "polling" | "paused" | "stopped";

export interface PollerDeps {
  /** The conditional GET: the new matrix and ETag, or null when unchanged (304). */
  fetchIfChanged: (etag: string | null, signal: AbortSignal) => Promise<{ matrix: Matrix; etag: string | null } | null>;
  onMatrix: (m: Matrix) => void;
  onCheck: (info: { at: Date; changed: boolean; error: string | null; live: LiveState; nextMs: number | null }) => void;
  isHidden: () => boolean;
  setTimer?: (fn: () => void, ms: number) => unknown;
  clearTimer?: (t: unknown) => void;
  now?: () => Date;
}

export class MatrixPoller {
  private etag: string | null = null;
  private cells: Matrix["cells"] = [];
  private unchanged = 0;
  private timer: unknown = null;
  private ctrl: AbortController | null = null;
  private stopped = false;
  /** Requests sent, for the page's "n checks" hint and the tests. */
  requests = 0;

  constructor(private readonly deps: PollerDeps) {}

  start(): void {
    void this.poll();
  }

  /** The tab was hidden or shown (document.visibilitychange). */
  visibilityChanged(): void {
    if (this.stopped) return;
    if (this.deps.isHidden()) {
      this.clear();
      this.ctrl?.abort();
      this.report(false, null, "paused", null);
    } else {
      void this.poll();
    }
  }

  /** Ask now (the user pressed "check now"), whatever the schedule. */
  pollNow(): void {
    if (!this.stopped) void this.poll();
  }

  stop(): void {
    this.stopped = true;
    this.clear();
    this.ctrl?.abort();
  }

  private clear(): void {
    if (this.timer !== null) (this.deps.clearTimer ?? clearTimeout)(this.timer as ReturnType<typeof setTimeout>);
    this.timer = null;
  }

  private report(changed: boolean, error: string | null, live: LiveState, nextMs: number | null): void {
    this.deps.onCheck({ at: (this.deps.now ?? (() => new Date()))(), changed, error, live, nextMs });
  }

  private schedule(changed: boolean, error: string | null): void {
    this.clear();
    if (this.deps.isHidden()) {
      this.report(changed, error, "paused", null);
      return;
    }
    const ms = pollDelayMs(this.cells, this.unchanged);
    this.timer = (this.deps.setTimer ?? setTimeout)(() => void this.poll(), ms);
    this.report(changed, error, "polling", ms);
  }

  private async poll(): Promise<void> {
    if (this.stopped) return;
    this.clear();
    this.ctrl?.abort();
    const ctrl = new AbortController();
    this.ctrl = ctrl;
    this.requests += 1;
    try {
      const answer = await this.deps.fetchIfChanged(this.etag, ctrl.signal);
      if (ctrl.signal.aborted || this.stopped) return;
      if (answer) {
        this.etag = answer.etag;
        this.cells = answer.matrix.cells;
        this.unchanged = 0;
        this.deps.onMatrix(answer.matrix);
      } else {
        this.unchanged += 1;
      }
      this.schedule(answer !== null, null);
    } catch (e) {
      if (ctrl.signal.aborted || this.stopped) return;
      const text = errorText(e);
      if (e instanceof ApiError && e.status >= 400 && e.status < 500 && e.status !== 408 && e.status !== 429) {
        this.stopped = true; // asking again will not change the answer
        this.report(false, text, "stopped", null);
        return;
      }
      this.unchanged += 1; // back off while the server is unreachable or failing
      this.schedule(false, text);
    }
  }
}
