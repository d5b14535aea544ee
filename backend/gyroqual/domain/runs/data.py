"""Reading a run's stored channels back: exact float64 values and plot envelopes."""

from __future__ import annotations

import numpy as np
from sqlalchemy.orm import Session

from gyroqual.domain.errors import InvalidInput
from gyroqual.domain.runs.schemas import RunData, Series
from gyroqual.domain.runs.service import get_run
from gyroqual.persistence.channels import decode_block
from gyroqual.persistence.repositories import runs as runs_repo

MAX_POINTS_LIMIT = 200_000


def envelope_indices(y: np.ndarray, max_points: int) -> np.ndarray:
    """Indices of the min and max of each bucket of ``y``, in time order.

    ``y`` is cut into at most ``max_points // 2`` buckets of equal length (the last one may
    be shorter); each bucket gives its minimum and its maximum sample, ordered by position,
    so a line through them draws the envelope and no peak is lost. With ``len(y) <=
    max_points`` every index is returned.
    """
    n = len(y)
    if n <= max_points:
        return np.arange(n)
    n_buckets = max(1, max_points // 2)
    size = -(-n // n_buckets)
    full = n // size  # whole buckets, viewed without a copy; the rest is one short bucket
    grid = y[: full * size].reshape(full, size)
    base = np.arange(full) * size
    imin = grid.argmin(axis=1) + base
    imax = grid.argmax(axis=1) + base
    if full * size < n:
        tail = y[full * size :]
        imin = np.append(imin, full * size + int(tail.argmin()))
        imax = np.append(imax, full * size + int(tail.argmax()))
    return np.sort(np.stack([imin, imax], axis=1), axis=1).ravel()


def read_channel(
    session: Session, run_id: int, name: str, *, i0: int = 0, i1: int | None = None
) -> np.ndarray:
    """Samples [i0, i1) of one stored channel, bit-exact float64."""
    return _assemble(runs_repo.channel_blocks(session, run_id, name, i0=i0, i1=i1), i0, i1)


def _assemble(blocks: list[tuple[int, int, str, bytes]], i0: int, i1: int | None) -> np.ndarray:
    """Samples [i0, i1) of the decoded ``blocks`` (start, n, codec, data) of one channel."""
    if not blocks:
        return np.empty(0, dtype=np.float64)
    first = blocks[0][0]
    last = blocks[-1][0] + blocks[-1][1]
    out = np.empty(last - first, dtype=np.float64)
    for start, n, codec, data in blocks:
        out[start - first : start - first + n] = decode_block(data, n, codec)
    hi = last if i1 is None else min(i1, last)
    return out[max(i0, first) - first : hi - first]


def read_channels(session: Session, run_id: int) -> dict[str, np.ndarray]:
    """Every stored channel of a run, whole (the engine's input), read in one query."""
    return {
        name: _assemble(blocks, 0, None)
        for name, blocks in runs_repo.run_blocks(session, run_id).items()
    }


def _first_index_at_or_after(session: Session, run_id: int, t0: float, n: int) -> int:
    """First sample with t >= t0 (t strictly increasing: block vmin/vmax are its ends)."""
    for start, count, _lo, hi in runs_repo.channel_block_index(session, run_id, "t"):
        if hi >= t0:
            t = read_channel(session, run_id, "t", i0=start, i1=start + count)
            return start + int(np.searchsorted(t, t0, side="left"))
    return n


def _end_index_at(session: Session, run_id: int, t1: float) -> int:
    """One past the last sample with t <= t1."""
    end = 0
    for start, count, lo, _hi in runs_repo.channel_block_index(session, run_id, "t"):
        if lo > t1:
            break
        t = read_channel(session, run_id, "t", i0=start, i1=start + count)
        end = start + int(np.searchsorted(t, t1, side="right"))
    return end


def _bucket_extremes(
    session: Session, run_id: int, name: str, i0: int, i1: int, size: int
) -> tuple[np.ndarray, np.ndarray]:
    """Indices and values of each bucket's min and max over samples [i0, i1), in time order.

    Buckets are ``size`` samples from ``i0`` (the last may be shorter), as in
    :func:`envelope_indices`; the channel is decoded one block at a time, so memory holds one
    block however long the run is.
    """
    best: dict[int, list[float]] = {}  # bucket -> [vmin, imin, vmax, imax]

    def merge(bucket: int, vmin: float, imin: int, vmax: float, imax: int) -> None:
        cur = best.get(bucket)
        if cur is None:
            best[bucket] = [vmin, imin, vmax, imax]
            return
        if vmin < cur[0]:
            cur[0], cur[1] = vmin, imin
        if vmax > cur[2]:
            cur[2], cur[3] = vmax, imax

    for start, count, _lo, _hi in runs_repo.channel_block_index(session, run_id, name):
        a, b = max(start, i0), min(start + count, i1)
        if a >= b:
            continue
        y = read_channel(session, run_id, name, i0=a, i1=b)
        pos = a
        while pos < b:
            bucket = (pos - i0) // size
            edge = min(b, i0 + (bucket + 1) * size)
            if edge - pos == size and b - pos >= 2 * size:
                # a run of whole buckets inside this block: one reshape
                whole = (b - pos) // size
                grid = y[pos - a : pos - a + whole * size].reshape(whole, size)
                kmin, kmax = grid.argmin(axis=1), grid.argmax(axis=1)
                rows = np.arange(whole)
                vmins, vmaxs = grid[rows, kmin], grid[rows, kmax]
                for j in range(whole):
                    first = pos + j * size
                    merge(
                        bucket + j,
                        float(vmins[j]),
                        first + int(kmin[j]),
                        float(vmaxs[j]),
                        first + int(kmax[j]),
                    )
                pos += whole * size
                continue
            seg = y[pos - a : edge - a]
            kmn, kmx = int(seg.argmin()), int(seg.argmax())
            merge(bucket, float(seg[kmn]), pos + kmn, float(seg[kmx]), pos + kmx)
            pos = edge
    idx: list[int] = []
    values: list[float] = []
    for bucket in sorted(best):
        vmin, imin, vmax, imax = best[bucket]
        pair = sorted(((int(imin), vmin), (int(imax), vmax)))
        idx.extend(i for i, _ in pair)
        values.extend(v for _, v in pair)
    return np.asarray(idx, dtype=np.int64), np.asarray(values, dtype=np.float64)


def _values_at(session: Session, run_id: int, name: str, idx: np.ndarray) -> np.ndarray:
    """Values of a channel at sorted sample indices, decoding only the blocks they fall in."""
    out = np.empty(len(idx), dtype=np.float64)
    for start, count, _lo, _hi in runs_repo.channel_block_index(session, run_id, name):
        lo, hi = np.searchsorted(idx, [start, start + count])
        if lo == hi:
            continue
        block = read_channel(session, run_id, name, i0=start, i1=start + count)
        out[lo:hi] = block[idx[lo:hi] - start]
    return out


def run_data(
    *,
    session: Session,
    run_id: int,
    channels: list[str] | None = None,
    max_points: int = 2000,
    t0: float | None = None,
    t1: float | None = None,
) -> RunData:
    """Channels of a run for plotting, decimated to a min/max envelope of ``max_points``.

    ``t0``/``t1`` [s] select a window (zoom) on ``t``; runs without ``t`` are windowed by
    sample index instead. Within the window at most ``max_points`` points per channel are
    returned; when the window holds no more samples than that, the values are exact.
    """
    run = get_run(session=session, run_id=run_id)
    if not 2 <= max_points <= MAX_POINTS_LIMIT:
        raise InvalidInput(
            f"max_points must be within [2, {MAX_POINTS_LIMIT}], got {max_points}",
            field="max_points",
        )
    stored = {c.name: c for c in runs_repo.channels_of(session, run.id)}
    wanted = channels or [c for c in stored if c != "t"]
    for name in wanted:
        if name not in stored:
            raise InvalidInput(
                f"run {run.id} has no channel {name!r}; it has {', '.join(stored)}",
                field="channels",
            )
    n = run.n_samples
    has_t = "t" in stored
    if t0 is not None and t1 is not None and t1 <= t0:
        raise InvalidInput(f"t1 ({t1}) must be greater than t0 ({t0})", field="t1")
    if has_t:
        i0 = 0 if t0 is None else _first_index_at_or_after(session, run.id, t0, n)
        i1 = n if t1 is None else _end_index_at(session, run.id, t1)
    else:
        i0 = 0 if t0 is None else max(0, int(np.ceil(t0)))
        i1 = n if t1 is None else min(n, int(np.floor(t1)) + 1)
    i0, i1 = min(i0, n), max(min(i1, n), min(i0, n))
    series: dict[str, Series] = {}
    decimated = (i1 - i0) > max_points
    size = -(-(i1 - i0) // max(1, max_points // 2)) if decimated else 1
    for name in wanted:
        if decimated:
            idx, y = _bucket_extremes(session, run.id, name, i0, i1, size)
        else:
            idx = np.arange(i0, i1)
            y = read_channel(session, run.id, name, i0=i0, i1=i1)
        x = _values_at(session, run.id, "t", idx) if has_t else idx.astype(np.float64)
        series[name] = Series(unit=stored[name].unit, x=x.tolist(), y=y.tolist())
    return RunData(
        run_id=run.id,
        n_samples=n,
        i0=i0,
        i1=i1,
        x_channel="t" if has_t else "index",
        x_unit="s" if has_t else "-",
        decimated=decimated,
        max_points=max_points,
        series=series,
    )
