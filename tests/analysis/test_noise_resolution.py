"""Noise readings that know their limits (IEC 62047-20 5.4.5.2, 5.4.5.3; IEEE 952 C.4).

A record too short for a noise term gives that reading ``inconclusive`` with the reason and
the record length that would resolve it (estimated from the fitted IEEE 952 model); a long
enough record of the same simulated gyro recovers the truth. The truth is the simulator's
known N, B, K (``gyroqual.simulate.model`` generators); the lengths are checked against the
hand calculations in each test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gyroqual.analysis import noise
from gyroqual.analysis.results import Result
from gyroqual.simulate.model import flicker_noise, random_walk_noise, white_noise

HOUR_S = 3600.0


def _get(results: tuple[Result, ...], key: str, qualifier: str | None = None) -> Result:
    (hit,) = [r for r in results if r.key == key and r.qualifier == qualifier]
    return hit


def _record(
    seconds: float, fs_hz: float, n_deg_sqrt_h: float, b_deg_h: float, k: float, seed: int
) -> np.ndarray:
    rng = np.random.default_rng(seed)
    dt, n = 1.0 / fs_hz, round(seconds * fs_hz)
    return (
        white_noise(n, dt, n_deg_sqrt_h / 60.0, rng)
        + flicker_noise(n, dt, b_deg_h / 3600.0, rng)
        + random_walk_noise(n, dt, k / 216000.0, rng)
    )


# N = 0.15 deg/sqrt(h), B = 0.5 deg/h at 10 Hz: the white noise N^2/tau falls to the flicker
# floor (2 ln2/pi) B^2 only at tau = N^2 / (0.4413 B^2) = 6.25e-6 / 8.51e-9 = 734 s.
FS_HZ, N_T, B_T = 10.0, 0.15, 0.5


@pytest.fixture(scope="module", params=[101, 104])
def day_record(request: pytest.FixtureRequest) -> np.ndarray:
    return _record(24 * HOUR_S, FS_HZ, N_T, B_T, 0.0, request.param)


def test_two_hours_do_not_resolve_the_minimum_and_say_how_long_would(
    day_record: np.ndarray,
) -> None:
    """2 h of that gyro: the 5.4.5.3 minimum is not resolved, with a sensible length.

    Hand calculation of the least length: at the longest tau with EDF >= 10 (EDF about 11,
    relative interval half-width h = 1/sqrt(22) = 0.21) the model must be within (1 + h) of
    its floor: N^2/tau <= ((1 + h)^2 - 1) 0.4413 B^2, tau >= 6.25e-6 / (0.471 * 8.51e-9) =
    1560 s; that tau is record / 11 here, so at least 1560 * 11 s = 4.8 h. The 24 h record
    below resolves it (next test), so the estimate must lie between 4.8 h and 30 h (10 seeds
    of this set-up gave 6.7 to 16 h).
    """
    a = noise.analyze_noise(day_record[: round(2 * HOUR_S * FS_HZ)], dt_s=1.0 / FS_HZ)
    for key, qual in [
        ("bias_instability", None),
        ("bias_instability_allan_minimum", "raw_minimum"),
        ("bias_instability", "model_fit"),
    ]:
        r = _get(a.results, key, qual)
        assert r.status == "inconclusive", (key, qual)
        assert r.reason is not None and r.reason.startswith("minimum not resolved")
        assert r.reason.endswith("h needed, 2 h recorded")
        assert r.inputs["resolved_by_record"] is False
        assert r.inputs["record_needed_is_lower_bound"] is False
        assert 4.8 * HOUR_S <= r.inputs["record_needed_s"] <= 30 * HOUR_S
    # the white noise region is resolved: ARW stays ok and right (N within 2 %)
    arw = _get(a.results, "arw")
    assert arw.status == "ok" and arw.inputs["resolved_by_record"] is True
    assert arw.value == pytest.approx(N_T, rel=0.02)


def test_a_day_resolves_the_minimum_and_recovers_b(day_record: np.ndarray) -> None:
    """24 h of the same gyro: the minimum is resolved, B and N come back.

    Fitted B (IEEE 952 model): 0.405 to 0.531 deg/h over 10 seeds (truth 0.5): 25 % allowed.
    5.4.5.3 reading: truth = minimum of the model deviation up to record/10 = 8640 s,
    sqrt(6.25e-6/8640 + 8.51e-9) = 9.61e-5 deg/s = 0.346 deg/h, / 0.664 = 0.521 deg/h; the
    lowest point of a scattered curve reads low (0.34 to 0.54 over 10 seeds): 0.6..1.15 of it.
    """
    a = noise.analyze_noise(day_record, dt_s=1.0 / FS_HZ)
    fit_b = _get(a.results, "bias_instability", "model_fit")
    assert fit_b.status == "ok" and fit_b.inputs["resolved_by_record"] is True
    assert fit_b.value == pytest.approx(B_T, rel=0.25)
    bi = _get(a.results, "bias_instability")
    assert bi.status == "ok" and "record_needed_s" not in bi.inputs
    truth = math.sqrt((N_T / 60.0) ** 2 / 8640.0 + noise.FLICKER_FACTOR**2 * (B_T / 3600.0) ** 2)
    truth_bi = truth * 3600.0 / noise.FLICKER_FACTOR
    assert truth_bi == pytest.approx(0.521, rel=2e-3)
    assert 0.6 * truth_bi < bi.value < 1.15 * truth_bi  # type: ignore[operator]
    assert _get(a.results, "arw").value == pytest.approx(N_T, rel=0.01)
    # no random walk was simulated: K stays inconclusive, its needed length a lower bound
    k = _get(a.results, "rate_random_walk")
    assert k.status == "inconclusive" and "+1/2 region" in (k.reason or "")


def test_rate_random_walk_needs_its_plus_half_region() -> None:
    """4 h at 50 Hz of N = 0.15 deg/sqrt(h), B = 6 deg/h, K = 2 deg/h/sqrt(h): no +1/2 region.

    Hand calculation: K = 2/216000 = 9.26e-6 (deg/s)/sqrt(s); the +1/2 line has slope >= 0.35
    once K^2 tau / 3 >= 2.33 * 0.4413 B^2 (B = 1.67e-3 deg/s): tau >= 1e5 s; the region
    (a factor 2) ends at 2e5 s, the longest tau of a record of 3 * 2e5 s = 166 h. The fit
    sees no K in 4 h, so the length given is a lower bound: between the 4 h recorded and 166 h.
    """
    y = _record(4 * HOUR_S, 50.0, 0.15, 6.0, 2.0, 3)
    a = noise.analyze_noise(y, dt_s=0.02)
    for qual in (None, "tangent"):
        k = _get(a.results, "rate_random_walk", qual)
        assert k.status == "inconclusive" and "+1/2 region" in (k.reason or "")
        assert k.inputs["resolved_by_record"] is False
        assert k.inputs["record_needed_is_lower_bound"] is True
        assert 4 * HOUR_S < k.inputs["record_needed_s"] <= 166 * HOUR_S
        assert "more than about" in (k.reason or "") and "4 h recorded" in (k.reason or "")
    # the flicker floor of B = 6 deg/h is reached within minutes: 5.4.5.3 is resolved
    assert _get(a.results, "bias_instability").status == "ok"


def test_arw_without_a_minus_half_region_is_inconclusive() -> None:
    """An exact curve of quantisation (slope -1) straight into a flicker floor has no -1/2
    region: ARW is inconclusive, and no longer record would resolve it."""
    tau = np.logspace(-2, 3, 60)
    q, b = 1e-3, 1e-3  # deg, deg/s: 3 Q^2/tau^2 = 0.4413 B^2 at tau = sqrt(3/0.4413) Q/B = 2.6 s
    adev = np.sqrt(3.0 * q**2 / tau**2 + noise.FLICKER_FACTOR**2 * b**2)
    e = np.full(tau.size, 1e4)
    lo, hi = noise.chi2_interval(adev, e)
    curve = noise.AllanCurve(
        tau_s=tau,
        adev=adev,
        n_terms=np.full(tau.size, 10**6),
        edf=e,
        lower=lo,
        upper=hi,
        m=np.arange(1, tau.size + 1),
        alpha=np.zeros(tau.size, dtype=np.int64),
        overlapping=True,
        confidence=noise.ONE_SIGMA,
        dt_s=0.01,
        n_samples=10**6,
    )
    fit = noise.fit_noise_model(curve)
    res = noise.arw_resolution(curve, fit)
    assert res.resolved is False and "-1/2 region" in (res.reason or "")
    assert res.needed_s is None
