"""Overlapping Allan deviation: gyroqual against allantools.oadev (``make bench``).

Same data for both: a simulated 1 kHz rate record (white rate noise plus a rate random walk),
3.6e6 and 3.6e7 samples, octave and 10-per-decade taus (m = 1 .. (N - 1) // 3). Same
convention: mean removed, phase with a leading zero (allantools' ``frequency2phase``).

Printed per case: our time for the deviation alone (integration + one fused pass per tau)
and for the full :func:`gyroqual.analysis.noise.overlapping_adev` (plus noise
identification, EDF and intervals); allantools' time; the ratio; the largest relative
difference of the deviations; the peak memory of our call and of allantools' beyond the
input (peak RSS in a fresh process, after the input is built); and the memory-bandwidth
floor, one ``a.sum()`` over the input per tau, timed in the same run.

allantools is in the ``bench`` extra only (``pip install allantools``), never a runtime
dependency; without it the allantools columns are skipped.
"""

from __future__ import annotations

import multiprocessing as mp
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from gyroqual.analysis import _allan_kernel as kernel
from gyroqual.analysis import noise

FS_HZ = 1000.0
SIZES = (3_600_000, 36_000_000)
GRIDS: tuple[noise.TauGrid, ...] = ("octave", "decade")


def _record(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y = rng.standard_normal(n)
    y *= 0.005 * np.sqrt(FS_HZ)  # N = 0.3 deg/sqrt(h) as (deg/s)/sqrt(Hz), two-sided
    rw = rng.standard_normal(n)
    rw *= 1e-5 / np.sqrt(FS_HZ)
    np.cumsum(rw, out=rw)
    y += rw
    del rw
    y += 0.1  # a bias: the mean is removed by both
    return y


def _best(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _ours_deviation(y: np.ndarray, ms: np.ndarray) -> np.ndarray:
    x = kernel.integrate_rate(y, float(np.mean(y)))
    sums, counts = kernel.allan_sums(x, ms, True)
    msf = ms.astype(np.float64)
    return np.asarray(np.sqrt(sums / (2.0 * msf * msf * counts)) * 1.0)


def _rss_kib(field: str) -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return -1


def _peak_worker(which: str, n: int, grid: str, q: Any) -> None:
    # fresh process: build the input, reset the peak RSS, run, report the peak beyond the input
    y = _record(n)
    ms = noise.averaging_factors(n, grid)  # type: ignore[arg-type]
    if which == "ours":
        noise.overlapping_adev(y[:1000], 1.0 / FS_HZ, "octave")  # load the compiled kernels
    else:
        import allantools

        allantools.oadev(y[:1000], rate=FS_HZ, data_type="freq", taus=[1.0 / FS_HZ])
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")  # reset VmHWM to the current RSS
    except OSError:
        q.put(float("nan"))
        return
    base = _rss_kib("VmRSS")
    if which == "ours":
        noise.overlapping_adev(y, 1.0 / FS_HZ, ms / FS_HZ)
    else:
        import allantools

        allantools.oadev(y, rate=FS_HZ, data_type="freq", taus=ms / FS_HZ)
    q.put((_rss_kib("VmHWM") - base) * 1024.0)


def _peak_bytes(which: str, n: int, grid: str) -> float:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_peak_worker, args=(which, n, grid, q))
    p.start()
    try:
        value = q.get(timeout=900)
    finally:
        p.join()
    return float(value)


def main() -> None:
    try:
        import allantools
    except ImportError:  # bench extra not installed
        allantools = None
    # compile / load the kernels outside the timings
    noise.overlapping_adev(_record(10_000), 1.0 / FS_HZ, "decade")
    print(
        f"{'N':>10} {'grid':>6} {'taus':>4} | {'ours dev s':>10} {'ours full s':>11} "
        f"{'allantools s':>12} {'ratio':>6} | {'max rel diff':>12} | {'our peak':>9} "
        f"{'at peak':>9} {'input':>9} | {'floor s':>8}",
        flush=True,
    )
    for n in SIZES:
        y = _record(n)
        for grid in GRIDS:
            ms = noise.averaging_factors(n, grid)
            taus = ms / FS_HZ
            repeat = 3 if n <= 4_000_000 else 2
            t_dev, dev = _best(lambda: _ours_deviation(y, ms), repeat)  # noqa: B023
            t_full, curve = _best(lambda: noise.overlapping_adev(y, 1.0 / FS_HZ, taus), repeat)  # noqa: B023
            assert np.array_equal(curve.adev, dev)
            t_floor, _ = _best(lambda: [y.sum() for _ in range(ms.size)], 1)  # noqa: B023
            peak = _peak_bytes("ours", n, grid)
            if allantools is not None:
                t_at, at_out = _best(
                    lambda: allantools.oadev(y, rate=FS_HZ, data_type="freq", taus=taus),  # noqa: B023
                    1,
                )
                at_taus, at_dev = np.asarray(at_out[0]), np.asarray(at_out[1])
                sel = np.isin(np.rint(taus * FS_HZ), np.rint(at_taus * FS_HZ))
                rel = float(np.max(np.abs(curve.adev[sel] / at_dev - 1.0)))
                at_peak = _peak_bytes("allantools", n, grid)
                ratio = t_at / t_full
                at_cols = f"{t_at:12.3f} {ratio:6.1f} | {rel:12.2e} |"
            else:
                at_peak = float("nan")
                at_cols = f"{'-':>12} {'-':>6} | {'-':>12} |"
            mib = 2.0**20
            print(
                f"{n:10d} {grid:>6} {ms.size:4d} | {t_dev:10.3f} {t_full:11.3f} {at_cols} "
                f"{peak / mib:7.0f}Mi {at_peak / mib:7.0f}Mi {y.nbytes / mib:7.0f}Mi | "
                f"{t_floor:8.3f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
