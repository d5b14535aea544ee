"""Uncertainty of a window mean in the bias family (IEC 62047-20 5.3.3.1; IEEE 952 C)."""

from __future__ import annotations

import math

import numpy as np
from numpy.testing import assert_allclose

from gyroqual.analysis.bias import _mean_u, _octave_avar


def test_octave_allan_variance_hand_case() -> None:
    # y = +1, -1, ... (8 samples): phase x = 0, 1, 0, 1, ...; second differences at m = 1 are
    # +/-2, so avar = 4 / 2 = 2; at m = 2 they vanish (x[k+4] - 2 x[k+2] + x[k] = 0).
    y = np.tile([1.0, -1.0], 4)
    ms, avar, edf = _octave_avar(y)
    assert_allclose(ms, [1.0, 2.0])
    assert_allclose(avar, [2.0, 0.0], atol=1e-15)
    assert_allclose(edf, [6.0, 2.0])  # n/m - 2


def test_white_noise_mean_uncertainty_is_std_over_sqrt_n() -> None:
    # White noise of unit std, 8192 samples: sigma_A(T) = 1/sqrt(n) = 0.01105 exactly in the
    # model; the fit's estimate lies within 25 % of it (8 octaves, EDF >= 30 at the longest).
    rng = np.random.default_rng(7)
    y = rng.standard_normal(8192)
    _, u, method = _mean_u(y)
    assert method.startswith("Allan deviation")
    assert u is not None
    assert abs(u * math.sqrt(y.size) - 1.0) < 0.25


def test_random_walk_mean_uncertainty_follows_k_sqrt_t_over_3() -> None:
    # Rate random walk of K per sqrt(sample): the spread of an n-sample mean about the start
    # is K sqrt(n/3) (Allan variance K^2 tau/3); with a lead of n samples since power-on,
    # K sqrt(n/3 + n) = 2 K sqrt(n/3). Ratios within a factor 2 (one record, few EDF at long tau).
    rng = np.random.default_rng(3)
    n = 8192
    y = np.cumsum(rng.standard_normal(n))
    _, u0, _ = _mean_u(y)
    _, u1, _ = _mean_u(y, lead=n)
    assert u0 is not None and u1 is not None
    assert 0.5 < u0 / math.sqrt(n / 3.0) < 2.0
    assert_allclose(u1 / u0, 2.0, rtol=0.2)
