"""The overlapping estimator's fused sum against an exactly rounded sum (NIST SP 1065 (14)).

The kernel adds each block's squared second differences in SIMD lanes and the blocks with
Neumaier's compensation; the reference here is ``math.fsum`` of the same terms (exactly
rounded). The kernel's error bound is about (block / lanes) * eps, 1024 / 8 * 2.2e-16 ~ 3e-14
relative for a block; the compensation adds none, so 1e-13 relative holds for any length.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyroqual.analysis import _allan_kernel as kernel


@pytest.mark.parametrize("n", [5, 1023, 1024, 1025, 100_003])
def test_fused_sum_matches_an_exactly_rounded_sum(n: int) -> None:
    rng = np.random.default_rng(n)
    y = 0.15 * rng.standard_normal(n) + 0.1 + 1e-4 * np.cumsum(rng.standard_normal(n))
    x = kernel.integrate_rate(y, float(np.mean(y)))
    ms = np.unique(np.r_[1, 2, 3, 7, 64, 1000, (n - 1) // 3, n // 2].clip(1, n // 2))
    sums, counts = kernel.allan_sums(x, ms.astype(np.int64), True)
    for m, s, c in zip(ms, sums, counts, strict=True):
        d = x[2 * m :] - 2.0 * x[m:-m] + x[: x.size - 2 * m]  # the terms, as the kernel forms them
        assert c == d.size == x.size - 2 * m
        exact = math.fsum((d * d).tolist())
        assert s == pytest.approx(exact, rel=1e-13, abs=0.0), (m, s, exact)
