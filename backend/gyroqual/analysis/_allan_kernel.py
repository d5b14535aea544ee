"""Compiled kernels of the Allan variance (IEEE 952 C, NIST SP 1065 5.2.2 and 5.2.4).

Private to :mod:`gyroqual.analysis.noise`. Each kernel is a numba ``@njit`` function compiled
once and cached on disk (``cache=True``), with ``fastmath=False`` so that no operation is
reordered, except the block sum of the overlapping estimator
(:func:`_squared_second_difference_block`), whose additions may be regrouped into SIMD lanes
(reassociation only): every sum is deterministic and its rounding is the one stated here.

The phase (integrated rate) is kept in the rate's own unit times samples (``sum (y - mean)``
without the factor ``dt``): the factor cancels in every ratio, so leaving it out saves one
multiplication per sample and changes nothing but the last bit of a few terms.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Terms summed naively (in interleaved accumulators) before a block sum is added to
#: the running total with Neumaier's compensated summation. The rounding error of a block is
#: then at most about (_BLOCK / 4) * eps relative, and the total adds no error of its own.
_BLOCK = 1024


@njit(cache=True, fastmath=False, nogil=True)
def integrate_rate(y: np.ndarray, mean: float) -> np.ndarray:  # pragma: no cover - compiled
    """Phase x[0] = 0, x[k] = sum_{i<k} (y[i] - mean): N + 1 points, one pass, one buffer.

    The same sequence of additions as ``np.cumsum(y - mean)`` (sequential), so the phase is
    the one that allantools' ``frequency2phase`` builds, up to its factor ``dt``.
    """
    n = y.size
    x = np.empty(n + 1, dtype=np.float64)
    x[0] = 0.0
    acc = 0.0
    for i in range(n):
        acc += y[i] - mean
        x[i + 1] = acc
    return x


@njit(cache=True, fastmath=False, nogil=True)
def _second_difference_sum(x: np.ndarray, m: int, stride: int) -> tuple[float, int]:
    """Sum of (x[j+2m] - 2 x[j+m] + x[j])^2 over j = 0, stride, 2 stride, ... (fused pass)."""
    p = x.size
    if p <= 2 * m:
        return 0.0, 0
    n_terms = (p - 1 - 2 * m) // stride + 1
    total = 0.0
    comp = 0.0
    start = 0
    while start < n_terms:
        end = min(start + _BLOCK, n_terms)
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        s3 = 0.0
        k = start
        while k + 4 <= end:
            j = k * stride
            d0 = x[j + 2 * m] - 2.0 * x[j + m] + x[j]
            j += stride
            d1 = x[j + 2 * m] - 2.0 * x[j + m] + x[j]
            j += stride
            d2 = x[j + 2 * m] - 2.0 * x[j + m] + x[j]
            j += stride
            d3 = x[j + 2 * m] - 2.0 * x[j + m] + x[j]
            s0 += d0 * d0
            s1 += d1 * d1
            s2 += d2 * d2
            s3 += d3 * d3
            k += 4
        while k < end:
            j = k * stride
            d0 = x[j + 2 * m] - 2.0 * x[j + m] + x[j]
            s0 += d0 * d0
            k += 1
        block = (s0 + s1) + (s2 + s3)
        t = total + block
        if abs(total) >= abs(block):
            comp += (total - t) + block
        else:
            comp += (block - t) + total
        total = t
        start = end
    return total + comp, n_terms


@njit(cache=True, fastmath={"reassoc"}, nogil=True)
def _squared_second_difference_block(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, size: int
) -> float:  # pragma: no cover - compiled
    """Sum of (a[q] - 2 b[q] + c[q])^2 for q < size (a, b, c: the phase from j + 2m, j + m, j).

    The only kernel compiled with reassociation allowed (``fastmath={"reassoc"}``, none of
    the other fast-math flags: no contraction into FMA, NaN and infinities kept): each term
    is computed exactly as written, and only the order in which the ``size`` terms of this
    block are added is left to the compiler, which sums them in SIMD lanes. The block's
    rounding error stays of the order of (size / lanes) * eps relative, as for interleaved
    accumulators; the sum is deterministic for one compiled kernel.
    """
    # views and an index from 0 (not x[j + m] from an offset): numba then knows no index is
    # negative and emits no wrap-around select, so the loop vectorises
    s = 0.0
    for q in range(size):
        d = a[q] - 2.0 * b[q] + c[q]
        s += d * d
    return s


@njit(cache=True, fastmath=False, nogil=True)
def _second_difference_sum_contiguous(x: np.ndarray, m: int) -> tuple[float, int]:
    """As :func:`_second_difference_sum` with stride 1 (the overlapping estimator).

    One fused pass: per block of ``_BLOCK`` terms the squared second differences are summed
    in SIMD lanes (:func:`_squared_second_difference_block`), then the block sum joins the
    total with Neumaier's compensation. About one ``x.sum()`` per tau on this kind of
    machine (the memory-bandwidth floor); the deviations agree with an interleaved scalar
    sum to within a few eps relative.
    """
    p = x.size
    if p <= 2 * m:
        return 0.0, 0
    n_terms = p - 2 * m
    total = 0.0
    comp = 0.0
    start = 0
    while start < n_terms:
        size = min(_BLOCK, n_terms - start)
        block = _squared_second_difference_block(
            x[start + 2 * m :], x[start + m :], x[start:], size
        )
        t = total + block
        if abs(total) >= abs(block):
            comp += (total - t) + block
        else:
            comp += (block - t) + total
        total = t
        start += size
    return total + comp, n_terms


@njit(cache=True, fastmath=False, nogil=True)
def allan_sums(
    x: np.ndarray, ms: np.ndarray, overlapping: bool
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """For each averaging factor m: the sum of squared second differences and their count.

    Overlapping (stride 1, NIST SP 1065 (14)) or non-overlapping (stride m, (7)). One fused
    pass over the phase per m: no temporary array.
    """
    sums = np.empty(ms.size, dtype=np.float64)
    counts = np.empty(ms.size, dtype=np.int64)
    for i in range(ms.size):
        m = ms[i]
        if overlapping:
            s, n = _second_difference_sum_contiguous(x, m)
        else:
            s, n = _second_difference_sum(x, m, m)
        sums[i] = s
        counts[i] = n
    return sums, counts


@njit(cache=True, fastmath=False, nogil=True)
def _diff_value(x: np.ndarray, k: int, m: int, order: int) -> float:
    # order-th forward difference of the decimated phase u[k] = x[k m], at k
    if order == 1:
        return x[(k + 1) * m] - x[k * m]
    if order == 2:
        return x[(k + 2) * m] - 2.0 * x[(k + 1) * m] + x[k * m]
    return x[(k + 3) * m] - 3.0 * x[(k + 2) * m] + 3.0 * x[(k + 1) * m] - x[k * m]


@njit(cache=True, fastmath=False, nogil=True)
def lag1_autocorrelation(x: np.ndarray, m: int, order: int) -> float:  # pragma: no cover
    """Lag-1 autocorrelation of the order-th difference of the phase decimated by m.

    ``order = 1`` is the series of m-sample rate averages (times m), ``order = 2`` and ``3``
    its first and second differences (Riley and Greenhall's lag-1 noise identification).
    Computed on the fly: two passes, no temporary array. NaN when fewer than 3 values.
    """
    n_dec = (x.size - 1) // m + 1  # decimated phase points
    n = n_dec - order
    if n < 3:
        return np.nan
    s = 0.0
    for k in range(n):
        s += _diff_value(x, k, m, order)
    mean = s / n
    num = 0.0
    den = 0.0
    prev = _diff_value(x, 0, m, order) - mean
    den += prev * prev
    for k in range(1, n):
        cur = _diff_value(x, k, m, order) - mean
        num += prev * cur
        den += cur * cur
        prev = cur
    if den == 0.0:
        return np.nan
    return num / den


@njit(cache=True, fastmath=False, nogil=True)
def lag1_autocorrelation_detrended(x: np.ndarray, m: int) -> float:  # pragma: no cover
    """Lag-1 autocorrelation of the m-sample rate averages after a least-squares line is removed.

    The averages (times m) are ``z[k] = x[(k+1) m] - x[k m]``; the line ``a + b k`` fitted to
    them is removed before the autocorrelation (Riley and Greenhall remove the frequency drift
    before identifying the noise). Three passes over the decimated phase, no temporary array.
    NaN when fewer than 3 averages.
    """
    n = (x.size - 1) // m
    if n < 3:
        return np.nan
    sz = 0.0
    skz = 0.0
    for k in range(n):
        z = x[(k + 1) * m] - x[k * m]
        sz += z
        skz += k * z
    kbar = (n - 1) / 2.0
    zbar = sz / n
    skk = n * (n * n - 1.0) / 12.0  # sum (k - kbar)^2
    b = (skz - kbar * sz) / skk
    num = 0.0
    den = 0.0
    prev = (x[m] - x[0]) - zbar - b * (0.0 - kbar)
    den += prev * prev
    for k in range(1, n):
        cur = (x[(k + 1) * m] - x[k * m]) - zbar - b * (k - kbar)
        num += prev * cur
        den += cur * cur
        prev = cur
    if den == 0.0:
        return np.nan
    return num / den


@njit(cache=True, fastmath=False, nogil=True)
def lag1_autocorrelation_fused(
    x: np.ndarray, m: int, order: int, detrend: bool
) -> float:  # pragma: no cover
    """Lag-1 autocorrelation as :func:`lag1_autocorrelation` (``detrend`` False) or
    :func:`lag1_autocorrelation_detrended` (``order`` 1, ``detrend`` True), in ONE pass.

    The series ``z`` (the order-th difference of the phase decimated by m) is streamed once
    and its raw moments accumulated; the residual sums follow from the least-squares
    identities ``sum r^2 = sum z^2 - c sum z - b sum k z`` (line ``c + b k``; ``b = 0`` for a
    mean only) and the matching expansion of ``sum r_k r_{k+1}``. The phase has its mean
    rate removed, so the moments are small and the identities lose no significant digit for
    noise identification. NaN when fewer than 3 values.
    """
    n = (x.size - 1) // m + 1 - order
    if n < 3:
        return np.nan
    s = 0.0  # sum z
    t = 0.0  # sum k z
    q = 0.0  # sum z^2
    p = 0.0  # sum z_k z_{k+1}
    z0 = 0.0
    prev = 0.0
    for k in range(n):
        if order == 1:
            z = x[(k + 1) * m] - x[k * m]
        elif order == 2:
            z = x[(k + 2) * m] - 2.0 * x[(k + 1) * m] + x[k * m]
        else:
            z = x[(k + 3) * m] - 3.0 * x[(k + 2) * m] + 3.0 * x[(k + 1) * m] - x[k * m]
        if k == 0:
            z0 = z
        else:
            p += prev * z
        s += z
        t += k * z
        q += z * z
        prev = z
    zl = prev  # z_{n-1}
    nf = float(n)
    if detrend:
        kbar = (nf - 1.0) / 2.0
        skk = nf * (nf * nf - 1.0) / 12.0
        b = (t - kbar * s) / skk
        c = s / nf - b * kbar
    else:
        b = 0.0
        c = s / nf
    ssr = q - c * s - b * t
    # sum_{k<n-1} r_k r_{k+1} with r_k = z_k - c - b k
    s_lo = s - zl  # sum_{k<n-1} z_k
    s_hi = s - z0  # sum_{k<n-1} z_{k+1}
    t_hi = t - s + z0  # sum_{k<n-1} k z_{k+1}
    t_lo = (t - (nf - 1.0) * zl) + s_lo  # sum_{k<n-1} (k+1) z_k
    lines = (
        (nf - 1.0) * c * c + c * b * (nf - 1.0) ** 2 + b * b * (nf - 2.0) * (nf - 1.0) * nf / 3.0
    )
    num = p - c * (s_lo + s_hi) - b * (t_hi + t_lo) + lines
    if ssr <= 0.0:
        return np.nan
    return num / ssr
