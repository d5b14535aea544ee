/** The campaign matrix kept live on a page: a MatrixPoller bound to the tab's visibility. */

import { useCallback, useEffect, useRef, useState } from "react";
import { fetchMatrixIfChanged, type Matrix } from "./matrix";
import { type LiveState, MatrixPoller } from "./poller";

export interface LiveMatrix {
  matrix: Matrix | undefined;
  error: string | null;
  live: LiveState;
  checkedAt: Date | null;
  changedAt: Date | null;
  nextMs: number | null;
  checkNow: () => void;
}

export function useLiveMatrix(campaignId: number | null): LiveMatrix {
  const [matrix, setMatrix] = useState<Matrix | undefined>(undefined);
  const [error, setError] = useState<string | null>(null);
  const [live, setLive] = useState<LiveState>("polling");
  const [checkedAt, setCheckedAt] = useState<Date | null>(null);
  const [changedAt, setChangedAt] = useState<Date | null>(null);
  const [nextMs, setNextMs] = useState<number | null>(null);
  const poller = useRef<MatrixPoller | null>(null);

  useEffect(() => {
    if (campaignId === null) return;
    setMatrix(undefined);
    const p = new MatrixPoller({
      fetchIfChanged: (etag, signal) => fetchMatrixIfChanged(campaignId, etag, signal),
      onMatrix: setMatrix,
      onCheck: (c) => {
        setCheckedAt(c.at);
        if (c.changed) setChangedAt(c.at);
        setError(c.error);
        setLive(c.live);
        setNextMs(c.nextMs);
      },
      isHidden: () => document.visibilityState === "hidden",
    });
    poller.current = p;
    const onVisibility = () => p.visibilityChanged();
    document.addEventListener("visibilitychange", onVisibility);
    p.start();
    return () => {
      document.removeEventListener("visibilitychange", onVisibility);
      p.stop();
      poller.current = null;
    };
  }, [campaignId]);

  const checkNow = useCallback(() => poller.current?.pollNow(), []);
  return { matrix, error, live, checkedAt, changedAt, nextMs, checkNow };
}
