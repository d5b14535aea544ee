"""Seed study of the stated uncertainties ("where the method allows, an uncertainty").

Over K seeds of the simulator the normalised errors ``z = (estimate - truth) / u`` of a
result must have an rms in [0.5, 2]. Why the band: with an honest standard uncertainty z
has unit variance, and for K = 12 independent Gaussian z the rms lies in [0.43, 1.66] with
probability 0.998 (``sqrt(chi2_12 / 12)``, 0.1 % and 99.9 % quantiles); below 0.5 u is
overstated about twice, above 2 understated twice, which is what the batch-means
uncertainties were (nominal bias errors 3.8x to 16x u, thermal ~5x, ARW ~3x), and the bias
temperature coefficient's fit residual error (z rms about 0.05). K = 12 keeps
the study under 20 s on this machine (short records: a static run is 600 s warm-up + 600 s
at 50 Hz); the seeds are fixed, so the outcome is reproducible. Truths are the simulator's
(noise-free means, model N and B).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from gyroqual.analysis.procedures import analyze_run
from gyroqual.runfiles.meta import RunMeta
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

K_SEEDS = 12
BAND = (0.5, 2.0)
#: A gyro where rate random walk (60 deg/h/sqrt(h)) and quantisation (1e-4 deg) show: the
#: worst case for the batch means of a bias window (16x) and for the ARW line reading.
HARD = GyroParams(quantization_noise_deg=1e-4, rate_random_walk_deg_per_h_per_sqrt_h=60.0)


def _z(kind: str, params: GyroParams, keys: list[str], **options: Any) -> dict[str, np.ndarray]:
    """key[:qualifier] -> the K normalised errors of that result (NaN if no value or no u)."""
    z: dict[str, list[float]] = {k: [] for k in keys}
    for seed in range(500, 500 + K_SEEDS):
        run = simulate(kind, seed=seed, params=params, **options)
        meta = RunMeta.model_validate(run.meta)
        analysis = analyze_run(
            kind, run.channels, conditions=meta.conditions, device=meta.to_device()
        )
        for k in keys:
            key, _, qual = k.partition(":")
            r = next(r for r in analysis.results if r.key == key and (r.qualifier or "") == qual)
            truth = run.truth[key]["value"]
            if isinstance(truth, dict):
                truth = truth[qual]
            ok = r.value is not None and r.uncertainty is not None and r.uncertainty > 0
            z[k].append((r.value - truth) / r.uncertainty if ok else math.nan)  # type: ignore[operator]
    return {k: np.array(v) for k, v in z.items()}


def _check(z: dict[str, np.ndarray]) -> None:
    for k, v in z.items():
        assert np.all(np.isfinite(v)), f"{k}: a seed gave no value or no uncertainty: {v}"
        rms = float(np.sqrt(np.mean(v**2)))
        assert BAND[0] <= rms <= BAND[1], f"{k}: rms z = {rms:.2f} over {K_SEEDS} seeds, z = {v}"


@pytest.mark.parametrize("params", [GyroParams(), HARD], ids=["default", "rrw60"])
def test_static_bias_and_noise_uncertainties(params: GyroParams) -> None:
    keys = ["nominal_bias", "arw", "arw:model_fit"]
    if params is HARD:
        keys.append("bias_instability:model_fit")
    _check(_z("static", params, keys, warmup_s=600.0, data_length_s=600.0, sample_rate_hz=50.0))


def test_thermal_supply_and_power_cycle_uncertainties() -> None:
    thermal = ["bias_temp_sensitivity_min", "bias_temp_sensitivity_max", "bias_hysteresis"]
    # the coefficient's u was the fit's residual error, ~21x the seed spread (the residuals
    # are the bias curve's hysteresis and curvature, the same every time)
    thermal.append("bias_temp_coefficient")
    _check(_z("thermal", GyroParams(), thermal))
    _check(_z("thermal", HARD, ["bias_temp_coefficient"]))  # with rate random walk: wander
    _check(_z("supply_steps", GyroParams(), ["bias_ratiometric_error"]))
    _check(_z("power_cycles", GyroParams(), ["bias_repeatability_min", "bias_repeatability_max"]))
