/** A run's analysis status followed live (received -> queued -> analyzing -> analyzed | failed). */

import { useEffect, useState } from "react";
import { apiGet } from "../../api/client";
import { errorText } from "../../api/problem";

const DONE = new Set(["analyzed", "failed"]);
const EVERY_MS = 1_500;

export interface RunStatus {
  status: string;
  progress: number | null;
  error: string | null;
}

/** Polls GET /runs/{id} until the analysis is done; nothing while the tab is hidden. */
export function useRunStatus(runId: number, initial: string): RunStatus {
  const [state, setState] = useState<RunStatus>({ status: initial, progress: null, error: null });
  useEffect(() => {
    if (DONE.has(initial)) return;
    const ctrl = new AbortController();
    let timer: ReturnType<typeof setTimeout> | undefined;
    const tick = async () => {
      if (document.visibilityState === "hidden") {
        timer = setTimeout(tick, EVERY_MS);
        return;
      }
      try {
        const run = await apiGet("/api/v1/runs/{run_id}", { path: { run_id: runId }, signal: ctrl.signal });
        setState({ status: run.status, progress: run.progress, error: run.error_message });
        if (!DONE.has(run.status)) timer = setTimeout(tick, EVERY_MS);
      } catch (e) {
        if (ctrl.signal.aborted) return;
        setState((s) => ({ ...s, error: errorText(e) }));
        timer = setTimeout(tick, 4 * EVERY_MS);
      }
    };
    timer = setTimeout(tick, EVERY_MS);
    return () => {
      ctrl.abort();
      clearTimeout(timer);
    };
  }, [runId, initial]);
  return state;
}
